/*
 * pcl_dss: tests of pcl/dss/io/image.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/io/image.h>

#include "dss_test_utils.h"
#include "io_test_helpers.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {
// independent reference of SUN's rotation: a 32-bit trick instead of two shifts and an or
std::uint16_t
rotr3 (std::uint16_t D)
{
  const std::uint32_t twice = std::uint32_t (D) | (std::uint32_t (D) << 16);
  return static_cast<std::uint16_t> ((twice >> 3) & 0xFFFFu);
}
} // namespace

TEST (Image, SUNDepthDecodingAllValues)
{
  for (std::uint32_t D = 0; D < 65536; ++D) {
    const std::uint16_t mm = rotr3 (static_cast<std::uint16_t> (D));
    const float expect = (mm == 0 || mm / 1000.0 > 8.0) ? 0.f : static_cast<float> (mm) / 1000.f;
    ASSERT_EQ (decodeSUNRGBDDepth (static_cast<std::uint16_t> (D)), expect) << "D = " << D;
    // encoding inverts decoding for every mm value the decoder keeps
    if (expect > 0.f) {
      ASSERT_EQ (encodeSUNRGBDDepth (expect), D) << "D = " << D;
    }
  }
  EXPECT_EQ (decodeSUNRGBDDepth (static_cast<std::uint16_t> (9000u << 3 | 9000u >> 13), 10.f), 9.f);
  EXPECT_EQ (encodeSUNRGBDDepth (0.f), 0);
  EXPECT_EQ (encodeSUNRGBDDepth (-1.f), 0);
  EXPECT_EQ (encodeSUNRGBDDepth (std::numeric_limits<float>::quiet_NaN ()), 0);
  EXPECT_EQ (encodeSUNRGBDDepth (70.f), 0);
}

TEST (Image, DepthPNGScaleAndMissing)
{
  const fs::path dir = test::tempDir ("image");
  std::mt19937 rng (test::testSeed ());
  cv::Mat raw (37, 53, CV_16UC1);
  for (int v = 0; v < raw.rows; ++v)
    for (int u = 0; u < raw.cols; ++u)
      raw.at<std::uint16_t> (v, u) = (rng () % 5 == 0) ? 0 : static_cast<std::uint16_t> (rng () % 65536);
  ASSERT_TRUE (cv::imwrite ((dir / "d.png").string (), raw));
  const DepthImage d = loadDepthPNG ((dir / "d.png").string (), 5000.f, 10.f);
  ASSERT_EQ (d.width, 53);
  ASSERT_EQ (d.height, 37);
  for (int v = 0; v < raw.rows; ++v)
    for (int u = 0; u < raw.cols; ++u) {
      const double m = raw.at<std::uint16_t> (v, u) / 5000.0;
      const float expect = (m == 0.0 || m > 10.0) ? 0.f : static_cast<float> (m);
      ASSERT_NEAR (d.at (u, v), expect, 1e-6) << u << "," << v;
    }
  EXPECT_THROW (loadDepthPNG ((dir / "d.png").string (), 0.f), InvalidInput);
  fs::remove_all (dir);
}

TEST (Image, SUNDepthPNGRoundTripIsBitExact)
{
  const fs::path dir = test::tempDir ("image");
  std::mt19937 rng (test::testSeed ());
  DepthImage d;
  d.width = 64;
  d.height = 48;
  for (int i = 0; i < d.width * d.height; ++i)
    d.data.push_back ((rng () % 4 == 0) ? 0.f : static_cast<float> (rng () % 8001) / 1000.f);
  saveSUNRGBDDepthPNG (d, (dir / "d.png").string ());
  // the file holds the rotated millimetres
  const cv::Mat raw = cv::imread ((dir / "d.png").string (), cv::IMREAD_UNCHANGED);
  ASSERT_EQ (raw.type (), CV_16UC1);
  for (int i = 0; i < d.width * d.height; ++i)
    ASSERT_EQ (rotr3 (raw.at<std::uint16_t> (i / d.width, i % d.width)),
               static_cast<std::uint16_t> (std::lround (d.data[i] * 1000.0)));
  const DepthImage r = loadSUNRGBDDepthPNG ((dir / "d.png").string ());
  ASSERT_EQ (r.data.size (), d.data.size ());
  for (std::size_t i = 0; i < d.data.size (); ++i)
    ASSERT_EQ (std::lround (r.data[i] * 1000.0), std::lround (d.data[i] * 1000.0));
  d.data.pop_back ();
  EXPECT_THROW (saveSUNRGBDDepthPNG (d, (dir / "bad.png").string ()), InvalidInput);
  EXPECT_FALSE (fs::exists (dir / "bad.png"));
  fs::remove_all (dir);
}

TEST (Image, RealSUNDepthPairIgnoresBeyond8m)
{
  const fs::path p = test::dataDir () / "rgbd_pairs" / "SUN_depth.png";
  if (!fs::exists (p))
    GTEST_SKIP () << "no test data at " << p;
  const cv::Mat raw = cv::imread (p.string (), cv::IMREAD_UNCHANGED);
  const DepthImage d = loadSUNRGBDDepthPNG (p.string ());
  const DepthImage far = loadSUNRGBDDepthPNG (p.string (), 100.f);
  ASSERT_EQ (d.width, 640);
  ASSERT_EQ (d.height, 480);
  int beyond = 0;
  for (int i = 0; i < d.width * d.height; ++i) {
    const std::uint16_t mm = rotr3 (raw.at<std::uint16_t> (i / d.width, i % d.width));
    ASSERT_FLOAT_EQ (far.data[i], mm / 1000.f);
    if (mm > 8000) {
      ++beyond;
      ASSERT_EQ (d.data[i], 0.f);
    } else
      ASSERT_FLOAT_EQ (d.data[i], mm / 1000.f);
  }
  EXPECT_GT (beyond, 0) << "the sample is documented to reach 9.9 m";
}

TEST (Image, ColorRoundTripAndGrey)
{
  const fs::path dir = test::tempDir ("image");
  std::mt19937 rng (test::testSeed ());
  ColorImage c;
  c.width = 31;
  c.height = 17;
  for (int i = 0; i < 31 * 17 * 3; ++i)
    c.rgb.push_back (static_cast<std::uint8_t> (rng ()));
  saveColorImage (c, (dir / "c.png").string ());
  const ColorImage r = loadColorImage ((dir / "c.png").string ());
  EXPECT_EQ (r.width, 31);
  EXPECT_EQ (r.height, 17);
  EXPECT_EQ (r.rgb, c.rgb);
  // channel order: OpenCV's BGR file is RGB in memory
  const cv::Mat bgr = cv::imread ((dir / "c.png").string (), cv::IMREAD_COLOR);
  EXPECT_EQ (bgr.at<cv::Vec3b> (0, 0)[2], c.rgb[0]);
  EXPECT_EQ (bgr.at<cv::Vec3b> (0, 0)[0], c.rgb[2]);
  // grey -> RGB
  cv::Mat g (5, 6, CV_8UC1, cv::Scalar (77));
  cv::imwrite ((dir / "g.png").string (), g);
  const ColorImage gr = loadColorImage ((dir / "g.png").string ());
  ASSERT_EQ (gr.rgb.size (), 5u * 6u * 3u);
  for (std::uint8_t v : gr.rgb)
    ASSERT_EQ (v, 77);
  c.rgb.resize (10);
  EXPECT_THROW (saveColorImage (c, (dir / "x.png").string ()), InvalidInput);
  fs::remove_all (dir);
}

TEST (Image, BadFilesGiveClearErrors)
{
  const fs::path dir = test::tempDir ("image");
  // missing
  test::expectIOError ([&] { loadDepthPNG ((dir / "missing.png").string (), 1000.f); }, "missing.png",
                       "file not found");
  test::expectIOError ([&] { loadColorImage ((dir / "missing.jpg").string ()); }, "missing.jpg", "file not found");
  // empty
  test::writeBytes (dir / "empty.png", "");
  test::expectIOError ([&] { loadSUNRGBDDepthPNG ((dir / "empty.png").string ()); }, "empty.png", "empty file");
  // garbage
  test::writeBytes (dir / "garbage.png", std::string (1000, 'z'));
  test::expectIOError ([&] { loadSUNRGBDDepthPNG ((dir / "garbage.png").string ()); }, "garbage.png", "cannot decode");
  // truncated PNG (half of a real 16-bit PNG)
  cv::Mat raw (40, 40, CV_16UC1);
  cv::randu (raw, 0, 65535);
  std::vector<uchar> png;
  cv::imencode (".png", raw, png);
  test::writeBytes (dir / "trunc.png", std::string (png.begin (), png.begin () + png.size () / 2));
  test::expectIOError ([&] { loadSUNRGBDDepthPNG ((dir / "trunc.png").string ()); }, "trunc.png", "truncated PNG");
  // a PNG with a damaged IDAT but an intact IEND: libpng's CRC check catches it
  std::string damaged (png.begin (), png.end ());
  damaged[damaged.size () / 2] = static_cast<char> (damaged[damaged.size () / 2] ^ 0x5A);
  test::writeBytes (dir / "damaged.png", damaged);
  test::expectIOError ([&] { loadSUNRGBDDepthPNG ((dir / "damaged.png").string ()); }, "damaged.png", "cannot decode");
  // truncated JPEG
  cv::Mat col (64, 64, CV_8UC3);
  cv::randu (col, 0, 255);
  std::vector<uchar> jpg;
  cv::imencode (".jpg", col, jpg);
  test::writeBytes (dir / "trunc.jpg", std::string (jpg.begin (), jpg.begin () + jpg.size () * 2 / 3));
  test::expectIOError ([&] { loadColorImage ((dir / "trunc.jpg").string ()); }, "trunc.jpg", "truncated JPEG");
  // 8-bit image as depth
  cv::imwrite ((dir / "eight.png").string (), cv::Mat (4, 4, CV_8UC1, cv::Scalar (3)));
  test::expectIOError ([&] { loadDepthPNG ((dir / "eight.png").string (), 1000.f); }, "eight.png",
                       "not a 16-bit single-channel");
  fs::remove_all (dir);
}

TEST (Image, BufferDecodersMatchTheFileLoaders)
{
  const fs::path dir = test::tempDir ("image");
  std::mt19937 rng (test::testSeed () + 3);
  cv::Mat raw (23, 31, CV_16UC1);
  for (int v = 0; v < raw.rows; ++v)
    for (int u = 0; u < raw.cols; ++u)
      raw.at<std::uint16_t> (v, u) = static_cast<std::uint16_t> (rng () % 65536);
  ASSERT_TRUE (cv::imwrite ((dir / "d.png").string (), raw));
  const std::string buf = test::readBytes (dir / "d.png");
  const DepthImage a = decodeSUNRGBDDepthPNG (buf, "d.png", 8.f), b = loadSUNRGBDDepthPNG ((dir / "d.png").string ());
  EXPECT_EQ (a.width, b.width);
  EXPECT_EQ (a.height, b.height);
  EXPECT_EQ (a.data, b.data);
  for (int i = 0; i < raw.rows * raw.cols; ++i)
    ASSERT_EQ (a.data[i], decodeSUNRGBDDepth (raw.at<std::uint16_t> (i / raw.cols, i % raw.cols)));
  EXPECT_EQ (decodeDepthPNG (buf, "d.png", 1000.f).data, loadDepthPNG ((dir / "d.png").string (), 1000.f).data);
  cv::Mat col (9, 7, CV_8UC3);
  cv::randu (col, 0, 255);
  ASSERT_TRUE (cv::imwrite ((dir / "c.png").string (), col));
  const ColorImage c = decodeColorImage (test::readBytes (dir / "c.png"), "c.png");
  EXPECT_EQ (c.rgb, loadColorImage ((dir / "c.png").string ()).rgb);
  for (int i = 0; i < 7 * 9; ++i) // BGR in OpenCV, RGB here
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ (c.rgb[3 * i + k], col.at<cv::Vec3b> (i / 7, i % 7)[2 - k]);
  fs::remove_all (dir);
}

TEST (Image, OversizedEmptyAndUnsupportedImagesAreRejectedBeforeDecoding)
{
  // a valid 16-bit PNG whose IHDR is then patched (the size check reads the header before libpng does)
  std::vector<uchar> png;
  cv::imencode (".png", cv::Mat (4, 4, CV_16UC1, cv::Scalar (1000)), png);
  const std::string good (png.begin (), png.end ());
  ASSERT_EQ (good.substr (12, 4), "IHDR");
  auto withSize = [&] (std::uint32_t w, std::uint32_t h) {
    std::string s = good;
    for (int k = 0; k < 4; ++k) {
      s[16 + k] = static_cast<char> ((w >> (24 - 8 * k)) & 0xFF);
      s[20 + k] = static_cast<char> ((h >> (24 - 8 * k)) & 0xFF);
    }
    return s;
  };
  EXPECT_NO_THROW (decodeSUNRGBDDepthPNG (withSize (4, 4), "ok.png"));
  test::expectIOError ([&] { decodeSUNRGBDDepthPNG (withSize (100000, 100000), "big.png"); }, "big.png",
                       "100000x100000 pixels is too large");
  test::expectIOError ([&] { decodeDepthPNG (withSize (0, 4), "zero.png", 1000.f); }, "zero.png", "empty image");
  // the header says one size, the data holds another: libpng fails or the sizes disagree; either way an IOError
  EXPECT_THROW (decodeSUNRGBDDepthPNG (withSize (5, 4), "lie.png"), IOError);
  // JPEG: the SOF0 segment's height and width
  std::vector<uchar> jpg;
  cv::imencode (".jpg", cv::Mat (8, 8, CV_8UC3, cv::Scalar (10, 20, 30)), jpg);
  std::string j (jpg.begin (), jpg.end ());
  const std::size_t sof = j.find ("\xFF\xC0");
  ASSERT_NE (sof, std::string::npos);
  EXPECT_EQ (decodeColorImage (j, "ok.jpg").width, 8);
  j[sof + 5] = j[sof + 6] = j[sof + 7] = j[sof + 8] = static_cast<char> (0xFF);
  test::expectIOError ([&] { decodeColorImage (j, "big.jpg"); }, "big.jpg", "65535x65535 pixels is too large");
  // PNM
  test::expectIOError ([&] { decodeColorImage ("P6\n2000000 2000000\n255\n" + std::string (12, 'x'), "big.ppm"); },
                       "big.ppm", "too large");
  test::expectIOError ([&] { decodeColorImage ("P6\n# no size\n", "nosize.ppm"); }, "nosize.ppm",
                       "malformed image header");
  // formats the datasets do not use are not handed to OpenCV
  std::vector<uchar> bmp;
  cv::imencode (".bmp", cv::Mat (4, 4, CV_8UC3, cv::Scalar (1, 2, 3)), bmp);
  test::expectIOError ([&] { decodeColorImage (std::string (bmp.begin (), bmp.end ()), "c.bmp"); }, "c.bmp",
                       "not a PNG, JPEG or PNM file");
  test::expectIOError ([&] { decodeColorImage ("", "e.png"); }, "e.png", "empty file");
}

TEST (Image, CorruptJPEGDataIsAnErrorNotGarbageColours)
{
  const fs::path dir = test::tempDir ("image_corrupt");
  cv::Mat col (96, 128, CV_8UC3);
  cv::randu (col, 0, 255);
  cv::GaussianBlur (col, col, cv::Size (9, 9), 3.0);
  std::vector<uchar> jpg;
  cv::imencode (".jpg", col, jpg);
  const std::string good (jpg.begin (), jpg.end ());
  EXPECT_EQ (decodeColorImage (good, "good.jpg").width, 128);
  // garbage in the middle of the scan data, the end-of-image marker intact: OpenCV alone decodes it, with the
  // damaged blocks' colours changed; libjpeg warns, and that is an error here
  std::string bad = good;
  const std::string junk = "\xff\xd4garbage-garbage-garbage-garbage-garbage-garbag";
  bad.replace (bad.size () / 2, junk.size (), junk);
  test::writeBytes (dir / "bad.jpg", bad);
  test::expectIOError ([&] { loadColorImage ((dir / "bad.jpg").string ()); }, "bad.jpg", "corrupt JPEG (libjpeg: ");
  // an image file larger than the readers' limit is refused before it is read (a sparse file)
  test::writeBytes (dir / "huge.png", "");
  fs::resize_file (dir / "huge.png", (1ull << 30) + 1);
  test::expectIOError ([&] { loadColorImage ((dir / "huge.png").string ()); }, "huge.png",
                       "larger than this reader's limit of 1073741824 bytes");
  fs::remove_all (dir);
}
