/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "image_codec.h"
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/image.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <vector>

#ifdef DSS_HAVE_LIBJPEG
#include <csetjmp>
#include <cstdio> // jpeglib.h needs FILE
#include <jpeglib.h>
#endif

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
  return b.size () >= 3 && static_cast<unsigned char> (b[0]) == 0xFF && static_cast<unsigned char> (b[1]) == 0xD8
         && static_cast<unsigned char> (b[2]) == 0xFF;
}
bool
isPNM (const std::string& b)
{
  return b.size () >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6';
}

unsigned
byteAt (const std::string& b, std::size_t i)
{
  return static_cast<unsigned char> (b[i]);
}

/** Width and height from a PNG's IHDR chunk (the first chunk); false if there is none. */
bool
pngSize (const std::string& b, long long& w, long long& h)
{
  if (b.size () < 24 || std::memcmp (b.data () + 12, "IHDR", 4) != 0)
    return false;
  auto be32 = [&] (std::size_t i) {
    return (static_cast<long long> (byteAt (b, i)) << 24) | (byteAt (b, i + 1) << 16) | (byteAt (b, i + 2) << 8)
           | byteAt (b, i + 3);
  };
  w = be32 (16);
  h = be32 (20);
  return true;
}

/** Width and height from a JPEG's first SOFn segment; false if none is found before the scan data. */
bool
jpegSize (const std::string& b, long long& w, long long& h)
{
  std::size_t i = 2;
  while (i + 4 <= b.size ()) {
    if (byteAt (b, i) != 0xFF)
      return false;
    const unsigned m = byteAt (b, i + 1);
    if (m == 0xFF) { // fill byte
      ++i;
      continue;
    }
    if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) { // markers without a length
      i += 2;
      continue;
    }
    const std::size_t len = (byteAt (b, i + 2) << 8) | byteAt (b, i + 3);
    if (len < 2)
      return false;
    const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (sof) {
      if (i + 9 > b.size ())
        return false;
      h = (byteAt (b, i + 5) << 8) | byteAt (b, i + 6);
      w = (byteAt (b, i + 7) << 8) | byteAt (b, i + 8);
      return true;
    }
    if (m == 0xDA || m == 0xD9) // start of scan / end of image before any frame header
      return false;
    i += 2 + len;
  }
  return false;
}

/** Width and height from a PNM header (P1..P6: magic, width, height, '#' comments); false if malformed. */
bool
pnmSize (const std::string& b, long long& w, long long& h)
{
  std::size_t pos = 2;
  long long v[2] = {0, 0};
  for (long long& x : v) {
    detail::skipPNMSpace (b, pos);
    if (pos >= b.size () || !std::isdigit (byteAt (b, pos)))
      return false;
    while (pos < b.size () && std::isdigit (byteAt (b, pos))) {
      x = x * 10 + (b[pos] - '0');
      if (x > (1LL << 31))
        return false;
      ++pos;
    }
  }
  w = v[0];
  h = v[1];
  return true;
}
#ifdef DSS_HAVE_LIBJPEG
struct JpegErrors
{
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char error[JMSG_LENGTH_MAX] = {0};
  char first_warning[JMSG_LENGTH_MAX] = {0};
};

void
jpegErrorExit (j_common_ptr c)
{
  JpegErrors* e = reinterpret_cast<JpegErrors*> (c->err);
  (*c->err->format_message) (c, e->error);
  std::longjmp (e->jump, 1);
}

void
jpegEmitMessage (j_common_ptr c, int level)
{
  if (level >= 0) // trace messages
    return;
  JpegErrors* e = reinterpret_cast<JpegErrors*> (c->err);
  if (c->err->num_warnings++ == 0)
    (*c->err->format_message) (c, e->first_warning);
}

/** libjpeg's first warning or error decoding \a b ("Corrupt JPEG data: bad Huffman code"), "" if none. OpenCV
 * decodes through such warnings and fills the damaged blocks with garbage; this pass sees them (at 1/8 scale: the
 * entropy decoding, where corruption shows, is complete, the inverse DCT cheap). */
std::string
jpegProblem (const std::string& b)
{
  jpeg_decompress_struct cinfo;
  JpegErrors err;
  cinfo.err = jpeg_std_error (&err.mgr);
  err.mgr.error_exit = jpegErrorExit;
  err.mgr.emit_message = jpegEmitMessage;
  std::vector<JSAMPLE> row;
  if (setjmp (err.jump)) {
    jpeg_destroy_decompress (&cinfo);
    return err.error;
  }
  jpeg_create_decompress (&cinfo);
  jpeg_mem_src (&cinfo, reinterpret_cast<unsigned char*> (const_cast<char*> (b.data ())),
                static_cast<unsigned long> (b.size ()));
  jpeg_read_header (&cinfo, TRUE);
  cinfo.scale_num = 1;
  cinfo.scale_denom = 8;
  cinfo.dct_method = JDCT_IFAST;
  cinfo.do_fancy_upsampling = FALSE;
  jpeg_start_decompress (&cinfo);
  row.resize (static_cast<std::size_t> (cinfo.output_width) * cinfo.output_components);
  while (cinfo.output_scanline < cinfo.output_height && err.mgr.num_warnings == 0) {
    JSAMPROW r = row.data ();
    jpeg_read_scanlines (&cinfo, &r, 1);
  }
  if (err.mgr.num_warnings == 0)
    jpeg_finish_decompress (&cinfo);
  jpeg_destroy_decompress (&cinfo);
  return err.first_warning;
}
#endif

} // namespace

cv::Mat
decodeImage (const std::string& buffer, const std::string& source, int flags)
{
  if (buffer.empty ())
    throw IOError (source, "empty file");
  // only the formats the datasets use (PNG, JPEG, PNM): OpenCV's other decoders are more attack surface than use
  const bool png = isPNG (buffer), jpeg = !png && isJPEG (buffer), pnm = !png && !jpeg && isPNM (buffer);
  if (!png && !jpeg && !pnm)
    throw IOError (source, "cannot decode image (not a PNG, JPEG or PNM file)");
  // libpng and libjpeg are lenient with truncated files (libjpeg fills the rest with grey): check the end markers
  if (png) {
    static const unsigned char iend[8] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
    if (buffer.size () < 8 + 25 + 12 || std::memcmp (buffer.data () + buffer.size () - 8, iend, 8) != 0)
      throw IOError (source, "truncated PNG (no IEND chunk at the end)");
  } else if (jpeg) {
    // EOI marker FF D9, possibly followed by a few padding bytes
    bool eoi = false;
    const std::size_t n = buffer.size ();
    for (std::size_t i = n > 66 ? n - 66 : 0; i + 1 < n && !eoi; ++i)
      eoi = static_cast<unsigned char> (buffer[i]) == 0xFF && static_cast<unsigned char> (buffer[i + 1]) == 0xD9;
    if (!eoi)
      throw IOError (source, "truncated JPEG (no end-of-image marker)");
  }
  // the size from the header, before OpenCV allocates anything
  long long w = -1, h = -1;
  const bool sized = png ? pngSize (buffer, w, h) : jpeg ? jpegSize (buffer, w, h) : pnmSize (buffer, w, h);
  if (!sized)
    throw IOError (source, "cannot decode image (malformed image header)");
  if (w <= 0 || h <= 0)
    throw IOError (source, "empty image (" + std::to_string (w) + "x" + std::to_string (h) + " pixels)");
  // compare each side first: a PNG header holds 31-bit sides, whose product overflows a long long
  if (w > kMaxImagePixels || h > kMaxImagePixels || w * h > kMaxImagePixels)
    throw IOError (source, "image of " + std::to_string (w) + "x" + std::to_string (h) + " pixels is too large (limit "
                               + std::to_string (kMaxImagePixels) + " pixels)");
#ifdef DSS_HAVE_LIBJPEG
  if (jpeg) {
    const std::string problem = jpegProblem (buffer);
    if (!problem.empty ())
      throw IOError (source, "corrupt JPEG (libjpeg: " + oneLine (problem) + ")");
  }
#endif
  cv::Mat img;
  try {
    const cv::Mat raw (1, static_cast<int> (buffer.size ()), CV_8UC1,
                       const_cast<char*> (buffer.data ())); // NOLINT: imdecode does not write
    img = cv::imdecode (raw, flags);
  } catch (const cv::Exception& e) {
    throw IOError (source, "cannot decode image: " + oneLine (e.err));
  }
  if (img.empty ())
    throw IOError (source, "cannot decode image (not an image, corrupt or unsupported format)");
  if ((img.cols != w || img.rows != h) && (img.cols != h || img.rows != w)) // (EXIF orientation may transpose)
    throw IOError (source, "cannot decode image (decoded " + std::to_string (img.cols) + "x" + std::to_string (img.rows)
                               + " pixels, header says " + std::to_string (w) + "x" + std::to_string (h) + ")");
  return img;
}

void
encodeImageFile (const std::string& path, const cv::Mat& image)
{
  if (image.empty ())
    throw InvalidInput ("[pcl::dss::writePNG] " + path + ": empty image");
  atomicWrite (path, [&] (const std::string& tmp) {
    bool ok = false;
    errno = 0;
    try {
      ok = cv::imwrite (tmp, image);
    } catch (const cv::Exception& e) {
      throw IOError (path, "cannot encode image: " + oneLine (e.err));
    }
    if (!ok) {
      const std::string why = errno != 0 ? std::strerror (errno) : writeProblem (path); // errno: the failed write
      throw IOError (path,
                     "cannot write image: "
                         + (why.empty () ? std::string ("the encoder failed (extension ")
                                               + (cv::haveImageWriter (path) ? "supported" : "not supported") + ")"
                                         : why));
    }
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
decodeDepth16 (const std::string& buf, const std::string& source)
{
  cv::Mat img = detail::decodeImage (buf, source, cv::IMREAD_UNCHANGED);
  if (img.type () != CV_16UC1)
    throw IOError (source, "not a 16-bit single-channel depth image (OpenCV type " + std::to_string (img.type ()) + ", "
                               + std::to_string (img.channels ()) + " channel(s))");
  return img;
}
} // namespace

DepthImage
decodeDepthPNG (const std::string& buffer, const std::string& source, float scale, float max_depth)
{
  if (!(scale > 0.f) || !std::isfinite (scale))
    throw InvalidInput ("[pcl::dss::decodeDepthPNG] " + source + ": scale must be positive");
  const cv::Mat img = decodeDepth16 (buffer, source);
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
loadDepthPNG (const std::string& path, float scale, float max_depth)
{
  if (!(scale > 0.f) || !std::isfinite (scale))
    throw InvalidInput ("[pcl::dss::loadDepthPNG] " + path + ": scale must be positive");
  return decodeDepthPNG (readFileToString (path, detail::kMaxImageFileBytes), path, scale, max_depth);
}

DepthImage
decodeSUNRGBDDepthPNG (const std::string& buffer, const std::string& source, float max_depth)
{
  const cv::Mat img = decodeDepth16 (buffer, source);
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

DepthImage
loadSUNRGBDDepthPNG (const std::string& path, float max_depth)
{
  return decodeSUNRGBDDepthPNG (readFileToString (path, detail::kMaxImageFileBytes), path, max_depth);
}

void
saveSUNRGBDDepthPNG (const DepthImage& depth, const std::string& path)
{
  if (depth.width <= 0 || depth.height <= 0
      || depth.data.size () != static_cast<std::size_t> (depth.width) * depth.height)
    throw InvalidInput ("[pcl::dss::saveSUNRGBDDepthPNG] " + path + ": depth size " + std::to_string (depth.width) + "x"
                        + std::to_string (depth.height) + " does not match its " + std::to_string (depth.data.size ())
                        + " values");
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
  return decodeColorImage (readFileToString (path, detail::kMaxImageFileBytes), path);
}

ColorImage
decodeColorImage (const std::string& buf, const std::string& source)
{
  const cv::Mat bgr = detail::decodeImage (buf, source, cv::IMREAD_COLOR);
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
  if (image.width <= 0 || image.height <= 0
      || image.rgb.size () != static_cast<std::size_t> (image.width) * image.height * 3)
    throw InvalidInput ("[pcl::dss::saveColorImage] " + path + ": colour size " + std::to_string (image.width) + "x"
                        + std::to_string (image.height) + " does not match its " + std::to_string (image.rgb.size ())
                        + " bytes");
  const cv::Mat rgb (image.height, image.width, CV_8UC3, const_cast<std::uint8_t*> (image.rgb.data ()));
  cv::Mat bgr;
  cv::cvtColor (rgb, bgr, cv::COLOR_RGB2BGR);
  detail::encodeImageFile (path, bgr);
}

} // namespace dss
} // namespace pcl
