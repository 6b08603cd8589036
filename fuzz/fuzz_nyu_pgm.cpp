// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for the NYU raw-depth PGM reader.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/rgbd_pairs.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string buf (reinterpret_cast<const char*> (data), size);
  try {
    const pcl::dss::DepthImage d = pcl::dss::parseNYUDepthPGM (buf, "depth.pgm");
    if (d.width <= 0 || d.height <= 0 || d.data.size () != static_cast<std::size_t> (d.width) * d.height)
      std::abort ();
    for (float v : d.data)
      if (!(v >= 0.f && v <= 10.f))
        std::abort ();
  } catch (const pcl::dss::IOError&) {
  }
  return 0;
}
