// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for the colour image decoder (decodeColorImage: PNG, JPEG, PNM through OpenCV, the
 * truncation and size checks around it). Any input must decode into a consistent RGB image or throw IOError.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/image.h>

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string buf (reinterpret_cast<const char*> (data), size);
  try {
    const pcl::dss::ColorImage c = pcl::dss::decodeColorImage (buf, "image.jpg");
    if (c.width <= 0 || c.height <= 0 || static_cast<long long> (c.width) * c.height > pcl::dss::kMaxImagePixels
        || c.rgb.size () != static_cast<std::size_t> (c.width) * c.height * 3)
      std::abort ();
  } catch (const pcl::dss::IOError&) {
  }
  return 0;
}
