/*
 * pcl_dss: tests of pcl/dss/io/rgbd_pairs.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/io/rgbd_pairs.h>
#include <pcl/dss/io/writers.h>

#include "dss_test_utils.h"
#include "io_test_helpers.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>

#include <random>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {
fs::path
pairs ()
{
  return test::dataDir () / "rgbd_pairs";
}

/** A P5 PGM with little-endian 16-bit samples and an optional comment in the header. */
std::string
makePGM (int w, int h, const std::vector<std::uint16_t>& v, const std::string& comment = "")
{
  std::string s = "P5\n" + (comment.empty () ? "" : "# " + comment + "\n") + std::to_string (w) + " "
                  + std::to_string (h) + "\n65535\n";
  for (std::uint16_t x : v) {
    s.push_back (static_cast<char> (x & 0xFF));
    s.push_back (static_cast<char> (x >> 8));
  }
  return s;
}

double
nyuDepth (std::uint16_t d)
{
  if (d == 0 || d >= 2047)
    return 0.0;
  const double m = 351.3 / (1092.5 - d);
  return (m > 0.0 && m <= 10.0) ? m : 0.0;
}
} // namespace

TEST (RGBDPairs, PGMParserMatchesTheFormula)
{
  std::mt19937 rng (test::testSeed ());
  const int w = 23, h = 11;
  std::vector<std::uint16_t> v (w * h);
  for (auto& x : v)
    x = static_cast<std::uint16_t> (rng () % 2100);
  v[0] = 2047;
  v[1] = 0;
  v[2] = 1092; // 702 m: beyond 10 m -> missing
  v[3] = 1100; // negative depth -> missing
  const DepthImage d = parseNYUDepthPGM (makePGM (w, h, v, "a comment"));
  ASSERT_EQ (d.width, w);
  ASSERT_EQ (d.height, h);
  for (int i = 0; i < w * h; ++i)
    ASSERT_NEAR (d.data[i], nyuDepth (v[i]), 1e-5) << "d = " << v[i];
  EXPECT_EQ (d.data[0], 0.f);
  EXPECT_EQ (d.data[2], 0.f);
  EXPECT_EQ (d.data[3], 0.f);
}

TEST (RGBDPairs, PGMErrors)
{
  const std::vector<std::uint16_t> v (6, 900);
  const std::string good = makePGM (3, 2, v);
  test::expectIOError ([] { parseNYUDepthPGM ("", "e.pgm"); }, "e.pgm", "empty file");
  test::expectIOError ([] { parseNYUDepthPGM ("P6\n3 2\n65535\n", "m.pgm"); }, "m.pgm", "magic number P5");
  test::expectIOError ([&] { parseNYUDepthPGM (good.substr (0, good.size () - 1), "t.pgm"); }, "t.pgm",
                       "truncated PGM data");
  test::expectIOError ([] { parseNYUDepthPGM ("P5\n3 2\n255\n123456", "8.pgm"); }, "8.pgm", "8-bit PGM");
  test::expectIOError ([] { parseNYUDepthPGM ("P5\n3", "h.pgm"); }, "h.pgm", "truncated PGM header");
  test::expectIOError ([] { parseNYUDepthPGM ("P5\nx 2\n65535\n", "x.pgm"); }, "x.pgm", "width is not a number");
  test::expectIOError ([] { parseNYUDepthPGM ("P5\n0 2\n65535\n", "z.pgm"); }, "z.pgm", "is empty");
  test::expectIOError ([] { parseNYUDepthPGM ("P5\n99999 99999\n65535\n", "l.pgm"); }, "l.pgm", "too large");
  test::expectIOError ([] { parseNYUDepthPGM ("P5\n3 2\n70000\n", "v.pgm"); }, "v.pgm", "maxval");
  test::expectIOError ([] { loadNYUDepthPGM ("/nonexistent/d.pgm"); }, "/nonexistent/d.pgm", "file not found");
}

TEST (RGBDPairs, RealNYUPair)
{
  if (!fs::exists (pairs () / "NYU_depth.pgm"))
    GTEST_SKIP () << "no test data";
  const RGBDFrame f = loadNYUFrame ((pairs () / "NYU_depth.pgm").string (), (pairs () / "NYU_color.ppm").string ());
  EXPECT_EQ (f.camera.width, 640);
  EXPECT_EQ (f.camera.height, 480);
  EXPECT_TRUE (f.camera.isValid ());
  EXPECT_EQ (f.camera.pixel_offset, 0.f);
  EXPECT_EQ (f.color_width, 640);
  ASSERT_EQ (f.rgb.size (), 640u * 480u * 3u);
  // independent reference: read the raw samples little-endian here, apply the formula in double
  const std::string raw = test::readBytes (pairs () / "NYU_depth.pgm");
  const std::size_t off = raw.size () - 640 * 480 * 2;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < 640 * 480; ++i) {
    const auto d = static_cast<std::uint16_t> (static_cast<unsigned char> (raw[off + 2 * i])
                                               | static_cast<unsigned char> (raw[off + 2 * i + 1]) << 8);
    ASSERT_NEAR (f.depth[i], nyuDepth (d), 1e-5);
    valid += f.depth[i] > 0.f;
  }
  EXPECT_GT (valid, 640u * 480u / 2);
  // big-endian reading would give nonsense: most samples would be >= 2047
  // colour: the PPM read by OpenCV directly
  const cv::Mat bgr = cv::imread ((pairs () / "NYU_color.ppm").string ());
  EXPECT_EQ (f.rgb[0], bgr.at<cv::Vec3b> (0, 0)[2]);
  EXPECT_EQ (f.rgb[3 * 1000 + 1], bgr.at<cv::Vec3b> (1, 360)[1]);
}

TEST (RGBDPairs, RealTUMPair)
{
  if (!fs::exists (pairs () / "TUM_depth.png"))
    GTEST_SKIP () << "no test data";
  const RGBDFrame f = loadTUMFrame ((pairs () / "TUM_depth.png").string (), (pairs () / "TUM_color.png").string ());
  EXPECT_EQ (f.camera.fx, 525.f);
  EXPECT_EQ (f.camera.cx, 319.5f);
  EXPECT_EQ (f.camera.width, 640);
  const cv::Mat raw = cv::imread ((pairs () / "TUM_depth.png").string (), cv::IMREAD_UNCHANGED);
  ASSERT_EQ (raw.type (), CV_16UC1);
  for (int v = 0; v < 480; v += 7)
    for (int u = 0; u < 640; u += 5)
      ASSERT_NEAR (f.depthAt (u, v), raw.at<std::uint16_t> (v, u) / 5000.0, 1e-6);
  CameraModel c (500.f, 501.f, 320.f, 240.f, 0, 0, 0.f);
  const RGBDFrame g = loadTUMFrame ((pairs () / "TUM_depth.png").string (), (pairs () / "TUM_color.png").string (), c);
  EXPECT_EQ (g.camera.fy, 501.f);
  EXPECT_EQ (g.camera.width, 640);
}

TEST (RGBDPairs, DepthAndColourOfDifferentSizesAreAnError)
{
  if (!fs::exists (pairs () / "NYU_depth.pgm"))
    GTEST_SKIP () << "no test data";
  const fs::path dir = test::tempDir ("pairs");
  cv::imwrite ((dir / "small.png").string (), cv::Mat (240, 320, CV_8UC3, cv::Scalar (1, 2, 3)));
  test::expectIOError ([&] { loadNYUFrame ((pairs () / "NYU_depth.pgm").string (), (dir / "small.png").string ()); },
                       "small.png", "the pair must have one size");
  test::expectIOError ([&] { loadTUMFrame ((pairs () / "TUM_depth.png").string (), (dir / "small.png").string ()); },
                       "small.png", "the pair must have one size");
  test::expectIOError ([&] { loadTUMFrame ((dir / "none.png").string (), (dir / "small.png").string ()); }, "none.png",
                       "file not found");
  fs::remove_all (dir);
}

TEST (RGBDPairs, RealOrganisedPCD)
{
  const fs::path p = test::dataDir () / "pcd" / "table_scene_mug_stereo_textured.pcd";
  if (!fs::exists (p))
    GTEST_SKIP () << "no test data";
  const auto cloud = loadPCD (p.string ());
  EXPECT_EQ (cloud->width, 640u);
  EXPECT_EQ (cloud->height, 480u);
  EXPECT_TRUE (cloud->isOrganized ());
  // reference: PCL's own typed reader
  pcl::PointCloud<pcl::PointXYZRGBA> ref;
  ASSERT_EQ (pcl::io::loadPCDFile (p.string (), ref), 0);
  ASSERT_EQ (ref.size (), cloud->size ());
  std::size_t coloured = 0;
  for (std::size_t i = 0; i < ref.size (); i += 97) {
    const auto& a = ref[i];
    const auto& b = (*cloud)[i];
    if (std::isfinite (a.x)) {
      ASSERT_EQ (a.x, b.x);
      ASSERT_EQ (a.z, b.z);
      ASSERT_EQ (a.r, b.r);
      ASSERT_EQ (a.b, b.b);
      coloured += (b.r != 255 || b.g != 255 || b.b != 255);
    } else
      ASSERT_FALSE (std::isfinite (b.x));
  }
  EXPECT_GT (coloured, 100u);
}

TEST (RGBDPairs, PCDRoundTripAndErrors)
{
  const fs::path dir = test::tempDir ("pcd");
  std::mt19937 rng (test::testSeed ());
  std::uniform_real_distribution<float> U (-5.f, 5.f);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (int i = 0; i < 500; ++i)
    xyz.push_back (pcl::PointXYZ (U (rng), U (rng), U (rng)));
  writeCloudPCD ((dir / "xyz.pcd").string (), xyz);
  const auto r = loadPCD ((dir / "xyz.pcd").string ());
  ASSERT_EQ (r->size (), xyz.size ());
  EXPECT_EQ (r->height, 1u);
  for (std::size_t i = 0; i < xyz.size (); ++i) {
    ASSERT_EQ ((*r)[i].x, xyz[i].x);
    ASSERT_EQ ((*r)[i].y, xyz[i].y);
    ASSERT_EQ ((*r)[i].z, xyz[i].z);
    ASSERT_EQ ((*r)[i].r, 255); // no colour in the file: white
  }
  // ascii PCD, unorganised, written by PCL
  pcl::io::savePCDFileASCII ((dir / "ascii.pcd").string (), xyz);
  EXPECT_EQ (loadPCD ((dir / "ascii.pcd").string ())->size (), 500u);
  test::expectIOError ([&] { loadPCD ((dir / "none.pcd").string ()); }, "none.pcd", "file not found");
  test::writeBytes (dir / "empty.pcd", "");
  test::expectIOError ([&] { loadPCD ((dir / "empty.pcd").string ()); }, "empty.pcd", "empty file");
  test::writeBytes (dir / "garbage.pcd", "hello world\nthis is not a point cloud\n");
  test::expectIOError ([&] { loadPCD ((dir / "garbage.pcd").string ()); }, "garbage.pcd", "malformed PCD");
  const std::string bin = test::readBytes (dir / "xyz.pcd");
  test::writeBytes (dir / "trunc.pcd", bin.substr (0, bin.size () - 100));
  test::expectIOError ([&] { loadPCD ((dir / "trunc.pcd").string ()); }, "trunc.pcd", "truncated PCD binary data");
  test::writeBytes (dir / "noxyz.pcd", "VERSION .7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\n"
                                       "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n");
  test::expectIOError ([&] { loadPCD ((dir / "noxyz.pcd").string ()); }, "noxyz.pcd", "no x, y, z fields");
  // a header line of blanks (found by fuzz_pcd_load: PCL 1.13's reader segfaults on it) and a short ascii body
  const std::string ascii = test::readBytes (dir / "ascii.pcd");
  for (const char* blank : {" \n", "\t\n", "\r\n"}) {
    test::writeBytes (dir / "blank.pcd", blank + ascii);
    test::expectIOError ([&] { loadPCD ((dir / "blank.pcd").string ()); }, "blank.pcd", "line 1 holds only blanks");
  }
  test::writeBytes (dir / "blank.pcd", "\n\n" + ascii); // empty lines are fine
  EXPECT_EQ (loadPCD ((dir / "blank.pcd").string ())->size (), 500u);
  test::writeBytes (dir / "short.pcd", ascii.substr (0, ascii.rfind ('\n', ascii.size () * 3 / 4) + 1));
  test::expectIOError ([&] { loadPCD ((dir / "short.pcd").string ()); }, "short.pcd", "truncated PCD ascii data");
  // ascii data PCL would read wrongly (non-numbers as 0) or crash on (a header key after DATA, found by fuzzing)
  const std::string head = "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                           "POINTS 2\nDATA ascii\n";
  const std::pair<const char*, const char*> bad[]
      = {{"1 2 3\n4 x 6\n", "data line 2 value 'x' is not a number"},
         {"1 2 3\n4 5\n", "data line 2 has 2 values, the fields need 3"},
         {"1 2 3\n", "truncated PCD ascii data (1 of 2 points)"},
         {"1 2 3\n4 5 6\n7 8 9\n", "more than POINTS (2) data lines"},
         {"FIELDS\n1 2 3\n4 5 6\n", "the data starts with the header key FIELDS"},
         {"\n  \n1 2 3\n4 5 6\n", "a line of blanks after the DATA line"}};
  for (const auto& [body, problem] : bad) {
    test::writeBytes (dir / "body.pcd", head + body);
    test::expectIOError ([&] { loadPCD ((dir / "body.pcd").string ()); }, "body.pcd", problem);
  }
  test::writeBytes (dir / "body.pcd", head + "\n1 2 3\n\nnan nan nan\n");
  const auto two = loadPCD ((dir / "body.pcd").string ());
  ASSERT_EQ (two->size (), 2u);
  EXPECT_EQ ((*two)[0].z, 3.f);
  EXPECT_TRUE (std::isnan ((*two)[1].x));
  fs::remove_all (dir);
}
