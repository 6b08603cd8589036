// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for the depth PNG decoders (decodeSUNRGBDDepthPNG, decodeDepthPNG): what our code does
 * with what OpenCV's PNG decoder returns. Any input must decode into a consistent depth image or throw IOError.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/image.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace {
void
check (const pcl::dss::DepthImage& d, float max_depth)
{
  if (d.width <= 0 || d.height <= 0 || static_cast<long long> (d.width) * d.height > pcl::dss::kMaxImagePixels
      || d.data.size () != static_cast<std::size_t> (d.width) * d.height)
    std::abort ();
  for (float v : d.data)
    if (!(v >= 0.f && v <= max_depth)) // finite, 0 = missing, never beyond the limit
      std::abort ();
}
} // namespace

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string buf (reinterpret_cast<const char*> (data), size);
  try {
    const pcl::dss::DepthImage d = pcl::dss::decodeSUNRGBDDepthPNG (buf, "depth.png", 8.f);
    check (d, 8.f);
    // the same pixels as plain millimetres: the SUN decoding of each stored value is what decodeSUNRGBDDepth gives
    const pcl::dss::DepthImage t = pcl::dss::decodeDepthPNG (buf, "depth.png", 1000.f, 70.f);
    check (t, 70.f);
    if (t.width != d.width || t.height != d.height)
      std::abort ();
    for (std::size_t i = 0; i < d.data.size (); ++i) {
      const long raw = std::lround (t.data[i] * 1000.f);
      if (raw < 0 || raw > 65535 || d.data[i] != pcl::dss::decodeSUNRGBDDepth (static_cast<std::uint16_t> (raw), 8.f))
        std::abort ();
    }
  } catch (const pcl::dss::IOError&) {
  }
  return 0;
}
