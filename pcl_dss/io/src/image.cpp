/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/atomic_file.h>
#include <pcl/dss/io/image.h>
#include "image_codec.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>

namespace pcl {
namespace dss {

namespace detail {

namespace {
bool
isPNG (const std::string& b)
{
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size () >= 8 && std::memcmp (b.data (), sig, 8) == 0;
}
bool
isJPEG (const std::string& b)
{
  return b.size () >= 3 && static_cast<unsigned char> (b[0]) == 0xFF && static_cast<unsigned char> (b[1]) == 0xD8 &&
         static_cast<unsigned char> (b[2]) == 0xFF;
}
} // namespace

cv::Mat
decodeImage (const std::string& buffer, const std::string& source, int flags)
{
  if (buffer.empty ())
    throw IOError (source, "empty file");
  // libpng and libjpeg are lenient with truncated files (libjpeg fills the rest with grey): check the end markers
  if (isPNG (buffer)) {
    static const unsigned char iend[8] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
    if (buffer.size () < 8 + 25 + 12 || std::memcmp (buffer.data () + buffer.size () - 8, iend, 8) != 0)
      throw IOError (source, "truncated PNG (no IEND chunk at the end)");
  }
  else if (isJPEG (buffer)) {
    // EOI marker FF D9, possibly followed by a few padding bytes
    bool eoi = false;
    const std::size_t n = buffer.size ();
    for (std::size_t i = n > 66 ? n - 66 : 0; i + 1 < n && !eoi; ++i)
      eoi = static_cast<unsigned char> (buffer[i]) == 0xFF && static_cast<unsigned char> (buffer[i + 1]) == 0xD9;
    if (!eoi)
      throw IOError (source, "truncated JPEG (no end-of-image marker)");
  }
  cv::Mat img;
  try {
    const cv::Mat raw (1, static_cast<int> (buffer.size ()), CV_8UC1,
                       const_cast<char*> (buffer.data ())); // NOLINT: imdecode does not write
    img = cv::imdecode (raw, flags);
  }
  catch (const cv::Exception& e) {
    throw IOError (source, "cannot decode image: " + oneLine (e.err));
  }
  if (img.empty ())
    throw IOError (source, "cannot decode image (not an image, corrupt or unsupported format)");
  return img;
}

void
encodeImageFile (const std::string& path, const cv::Mat& image)
{
  if (image.empty ())
    throw InvalidInput ("[pcl::dss::writePNG] " + path + ": empty image");
  atomicWrite (path, [&] (const std::string& tmp) {
    bool ok = false;
    try {
      ok = cv::imwrite (tmp, image);
    }
    catch (const cv::Exception& e) {
      throw IOError (path, "cannot encode image: " + oneLine (e.err));
    }
    if (!ok)
      throw IOError (path, "cannot write image (unsupported extension or folder not writable)");
  });
}

} // namespace detail

float
decodeSUNRGBDDepth (std::uint16_t stored, float max_depth)
{
  const std::uint16_t d = static_cast<std::uint16_t> ((stored >> 3) | (stored << 13));
  if (d == 0)
    return 0.f;
  const float m = static_cast<float> (d) / 1000.f;
  return m > max_depth ? 0.f : m;
}

std::uint16_t
encodeSUNRGBDDepth (float metres)
{
  if (!(metres > 0.f) || !(metres * 1000.f < 65535.5f))
    return 0;
  const auto mm = static_cast<std::uint16_t> (std::lround (metres * 1000.f));
  return static_cast<std::uint16_t> ((mm << 3) | (mm >> 13));
}

namespace {
cv::Mat
readDepth16 (const std::string& path)
{
  const std::string buf = readFileToString (path);
  cv::Mat img = detail::decodeImage (buf, path, cv::IMREAD_UNCHANGED);
  if (img.type () != CV_16UC1)
    throw IOError (path, "not a 16-bit single-channel depth image (OpenCV type " + std::to_string (img.type ()) +
                             ", " + std::to_string (img.channels ()) + " channel(s))");
  return img;
}
} // namespace

DepthImage
loadDepthPNG (const std::string& path, float scale, float max_depth)
{
  if (!(scale > 0.f) || !std::isfinite (scale))
    throw InvalidInput ("[pcl::dss::loadDepthPNG] " + path + ": scale must be positive");
  const cv::Mat img = readDepth16 (path);
  DepthImage out;
  out.width = img.cols;
  out.height = img.rows;
  out.data.resize (static_cast<std::size_t> (img.cols) * img.rows);
  const float inv = 1.f / scale;
  for (int v = 0; v < img.rows; ++v) {
    const auto* row = img.ptr<std::uint16_t> (v);
    float* o = out.data.data () + static_cast<std::size_t> (v) * img.cols;
    for (int u = 0; u < img.cols; ++u) {
      const float m = static_cast<float> (row[u]) * inv;
      o[u] = (row[u] == 0 || m > max_depth) ? 0.f : m;
    }
  }
  return out;
}

DepthImage
loadSUNRGBDDepthPNG (const std::string& path, float max_depth)
{
  const cv::Mat img = readDepth16 (path);
  DepthImage out;
  out.width = img.cols;
  out.height = img.rows;
  out.data.resize (static_cast<std::size_t> (img.cols) * img.rows);
  for (int v = 0; v < img.rows; ++v) {
    const auto* row = img.ptr<std::uint16_t> (v);
    float* o = out.data.data () + static_cast<std::size_t> (v) * img.cols;
    for (int u = 0; u < img.cols; ++u)
      o[u] = decodeSUNRGBDDepth (row[u], max_depth);
  }
  return out;
}

void
saveSUNRGBDDepthPNG (const DepthImage& depth, const std::string& path)
{
  if (depth.width <= 0 || depth.height <= 0 ||
      depth.data.size () != static_cast<std::size_t> (depth.width) * depth.height)
    throw InvalidInput ("[pcl::dss::saveSUNRGBDDepthPNG] " + path + ": depth size " + std::to_string (depth.width) +
                        "x" + std::to_string (depth.height) + " does not match its " +
                        std::to_string (depth.data.size ()) + " values");
  cv::Mat img (depth.height, depth.width, CV_16UC1);
  for (int v = 0; v < depth.height; ++v) {
    auto* row = img.ptr<std::uint16_t> (v);
    const float* d = depth.data.data () + static_cast<std::size_t> (v) * depth.width;
    for (int u = 0; u < depth.width; ++u)
      row[u] = encodeSUNRGBDDepth (d[u]);
  }
  detail::encodeImageFile (path, img);
}

ColorImage
loadColorImage (const std::string& path)
{
  const std::string buf = readFileToString (path);
  const cv::Mat bgr = detail::decodeImage (buf, path, cv::IMREAD_COLOR);
  ColorImage out;
  out.width = bgr.cols;
  out.height = bgr.rows;
  out.rgb.resize (static_cast<std::size_t> (bgr.cols) * bgr.rows * 3);
  cv::Mat rgb (bgr.rows, bgr.cols, CV_8UC3, out.rgb.data ());
  cv::cvtColor (bgr, rgb, cv::COLOR_BGR2RGB);
  return out;
}

void
saveColorImage (const ColorImage& image, const std::string& path)
{
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size () != static_cast<std::size_t> (image.width) * image.height * 3)
    throw InvalidInput ("[pcl::dss::saveColorImage] " + path + ": colour size " + std::to_string (image.width) +
                        "x" + std::to_string (image.height) + " does not match its " +
                        std::to_string (image.rgb.size ()) + " bytes");
  const cv::Mat rgb (image.height, image.width, CV_8UC3, const_cast<std::uint8_t*> (image.rgb.data ()));
  cv::Mat bgr;
  cv::cvtColor (rgb, bgr, cv::COLOR_RGB2BGR);
  detail::encodeImageFile (path, bgr);
}

} // namespace dss
} // namespace pcl
