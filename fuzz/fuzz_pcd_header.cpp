// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for the PCD header validator that guards PCL's PCD reader.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/rgbd_pairs.h>

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string buf (reinterpret_cast<const char*> (data), size);
  try {
    const pcl::dss::PCDHeaderInfo h = pcl::dss::parsePCDHeader (buf, "cloud.pcd");
    if (h.fields.empty () || h.fields.size () != h.sizes.size () || h.width * h.height != h.points
        || h.header_bytes > buf.size ())
      std::abort ();
    if (h.data == "binary" && buf.size () - h.header_bytes < h.points * h.point_bytes)
      std::abort ();
  } catch (const pcl::dss::IOError&) {
  }
  return 0;
}
