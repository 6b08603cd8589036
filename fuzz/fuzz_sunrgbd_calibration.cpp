// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for the SUN RGB-D intrinsics.txt and extrinsics (extrinsics/<time>.txt) parsers.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/sunrgbd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string text (reinterpret_cast<const char*> (data), size);
  try {
    const Eigen::Matrix3f K = pcl::dss::parseSUNRGBDIntrinsics (text, "intrinsics.txt");
    if (!K.allFinite () || !(K (0, 0) > 0.f) || !(K (1, 1) > 0.f))
      std::abort (); // the parser promised a valid K
  } catch (const pcl::dss::IOError&) {
  }
  try {
    const Eigen::Matrix3f E = pcl::dss::parseSUNRGBDExtrinsics (text, "extrinsics.txt");
    if (!E.allFinite ())
      std::abort ();
  } catch (const pcl::dss::IOError&) {
  }
  return 0;
}
