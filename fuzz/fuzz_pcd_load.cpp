// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for the whole PCD loader (loadPCD: our header validation, then PCL's PCDReader and the
 * conversion to XYZRGB). The input goes through a file because PCL reads files. Any input must load into a
 * consistent cloud or throw IOError.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/rgbd_pairs.h>

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  static const std::string path = "/tmp/fuzz_pcd_load." + std::to_string (::getpid ()) + ".pcd";
  std::FILE* f = std::fopen (path.c_str (), "wb");
  if (!f)
    std::abort ();
  if (size > 0 && std::fwrite (data, 1, size, f) != size)
    std::abort ();
  std::fclose (f);
  try {
    const auto cloud = pcl::dss::loadPCD (path);
    if (!cloud || cloud->size () != static_cast<std::size_t> (cloud->width) * cloud->height || cloud->empty ())
      std::abort ();
  } catch (const pcl::dss::IOError&) {
  }
  std::remove (path.c_str ());
  return 0;
}
