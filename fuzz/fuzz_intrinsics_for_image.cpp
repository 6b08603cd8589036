// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for the input loader's camera: a K file (intrinsics.txt, --intrinsics) parsed and
 * checked against an image size (checkIntrinsicsForImage), as FrameSource does for depth PNGs and frame folders.
 * Input: 2 bytes width, 2 bytes height (little endian, 1..4096), then the K text.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/sunrgbd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  if (size < 4)
    return 0;
  const int w = 1 + (data[0] | (data[1] << 8)) % 4096, h = 1 + (data[2] | (data[3] << 8)) % 4096;
  const std::string text (reinterpret_cast<const char*> (data + 4), size - 4);
  Eigen::Matrix3f K;
  try {
    K = pcl::dss::parseSUNRGBDIntrinsics (text, "intrinsics.txt");
  } catch (const pcl::dss::IOError&) {
    return 0;
  }
  if (!K.allFinite () || K (0, 1) != 0.f || !(K (0, 0) > 0.f) || !(K (1, 1) > 0.f))
    std::abort (); // the parser promised a K without skew
  for (const float offset : {0.f, 1.f}) {
    const pcl::dss::CameraModel cam = pcl::dss::CameraModel::fromK (K, w, h, offset);
    try {
      pcl::dss::checkIntrinsicsForImage (cam, "intrinsics.txt");
    } catch (const pcl::dss::InvalidInput&) {
      continue;
    }
    // accepted: sane focal lengths and a principal point inside the image
    const float side = static_cast<float> (std::max (w, h));
    if (!(cam.fx >= 0.09f * side && cam.fx <= 10.1f * side && cam.fy >= 0.09f * side && cam.fy <= 10.1f * side))
      std::abort ();
    if (!(cam.cx - offset >= -1.f && cam.cx - offset <= w + 1.f && cam.cy - offset >= -1.f
          && cam.cy - offset <= h + 1.f))
      std::abort ();
  }
  return 0;
}
