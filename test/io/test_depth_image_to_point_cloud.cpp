/*
 * pcl_dss: tests of pcl/dss/io/depth_image_to_point_cloud.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/io/depth_image_to_point_cloud.h>

#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

using namespace pcl::dss;

namespace {

RGBDFrame
randomFrame (std::mt19937& rng, int w, int h, int cw, int ch)
{
  std::uniform_real_distribution<float> U (0.f, 1.f);
  RGBDFrame f;
  f.camera = CameraModel (300.f + 300.f * U (rng), 300.f + 300.f * U (rng), w * (0.4f + 0.2f * U (rng)),
                          h * (0.4f + 0.2f * U (rng)), w, h, (rng () % 2) ? 1.f : 0.f);
  f.camera.Rtilt
      = Eigen::AngleAxisf (0.4f * U (rng), Eigen::Vector3f (U (rng), U (rng), 0.2f).normalized ()).toRotationMatrix ();
  f.depth.resize (static_cast<std::size_t> (w) * h);
  for (float& d : f.depth) {
    const unsigned k = rng () % 10;
    d = k == 0   ? 0.f
        : k == 1 ? 9.f + U (rng)
        : k == 2 ? std::numeric_limits<float>::quiet_NaN ()
                 : 0.3f + 7.f * U (rng);
  }
  f.color_width = cw;
  f.color_height = ch;
  f.rgb.resize (static_cast<std::size_t> (cw) * ch * 3);
  for (int v = 0; v < ch; ++v)
    for (int u = 0; u < cw; ++u) { // each colour pixel encodes its coordinates
      std::uint8_t* c = &f.rgb[(static_cast<std::size_t> (v) * cw + u) * 3];
      c[0] = static_cast<std::uint8_t> (u);
      c[1] = static_cast<std::uint8_t> (v);
      c[2] = static_cast<std::uint8_t> ((u + v) & 0xFF);
    }
  return f;
}

/** float64 reference of one pixel. */
Eigen::Vector3d
reference (const RGBDFrame& f, int u, int v, PointFrame frame)
{
  const CameraModel& c = f.camera;
  const double z = f.depthAt (u, v);
  const Eigen::Vector3d p ((u + double (c.pixel_offset) - c.cx) * z / c.fx,
                           (v + double (c.pixel_offset) - c.cy) * z / c.fy, z);
  if (frame == PointFrame::CAMERA)
    return p;
  return c.Rtilt.cast<double> () * Eigen::Vector3d (p.x (), p.z (), -p.y ());
}

} // namespace

TEST (DepthImageToPointCloud, MatchesFloat64ReferenceInBothFrames)
{
  std::mt19937 rng (test::testSeed ());
  for (int rep = 0; rep < 4; ++rep) {
    const int w = 40 + rep * 7, h = 30 + rep * 3;
    const RGBDFrame f = randomFrame (rng, w, h, w, h);
    for (PointFrame pf : {PointFrame::CAMERA, PointFrame::UPRIGHT}) {
      DepthImageToPointCloud<pcl::PointXYZRGB> d2c;
      d2c.setInputFrame (f);
      d2c.setOutputFrame (pf);
      pcl::PointCloud<pcl::PointXYZRGB> cloud;
      const std::size_t valid = d2c.compute (cloud);
      ASSERT_EQ (cloud.width, static_cast<std::uint32_t> (w));
      ASSERT_EQ (cloud.height, static_cast<std::uint32_t> (h));
      EXPECT_FALSE (cloud.is_dense);
      std::size_t count = 0;
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          const auto& p = cloud.at (u, v);
          const float d = f.depthAt (u, v);
          if (!(d > 0.f) || d > 8.f) {
            ASSERT_TRUE (std::isnan (p.x) && std::isnan (p.y) && std::isnan (p.z)) << u << "," << v;
            continue;
          }
          ++count;
          const Eigen::Vector3d r = reference (f, u, v, pf);
          ASSERT_LE ((p.getVector3fMap ().cast<double> () - r).norm (), 1e-5 * (1.0 + r.norm ())) << u << "," << v;
          ASSERT_EQ (p.r, u);
          ASSERT_EQ (p.g, v);
        }
      EXPECT_EQ (valid, count);
      // the one-pass loop gives the PCL-free core's floats exactly (NaN where it has NaN)
      std::vector<float> xyz (3 * f.depth.size ());
      EXPECT_EQ (depthToPoints (f.depth.data (), f.camera, pf, xyz.data ()), valid);
      for (std::size_t i = 0; i < f.depth.size (); ++i)
        for (int k = 0; k < 3; ++k) {
          const float a = cloud[i].data[k], b = xyz[3 * i + k];
          ASSERT_TRUE (a == b || (std::isnan (a) && std::isnan (b))) << "pixel " << i << ": " << a << " vs " << b;
        }
      // a second compute into the same cloud (no reallocation) gives the same cloud
      const auto first = cloud.points;
      d2c.compute (cloud);
      for (std::size_t i = 0; i < first.size (); ++i)
        ASSERT_TRUE (cloud[i].x == first[i].x || (std::isnan (cloud[i].x) && std::isnan (first[i].x)));
    }
  }
}

TEST (DepthImageToPointCloud, ColourOfAnotherResolutionIsRegistered)
{
  std::mt19937 rng (test::testSeed () + 1);
  const int w = 32, h = 24;
  const RGBDFrame f = randomFrame (rng, w, h, 2 * w, 2 * h);
  DepthImageToPointCloud<pcl::PointXYZRGBA> d2c;
  d2c.setInputFrame (f);
  pcl::PointCloud<pcl::PointXYZRGBA> cloud;
  d2c.compute (cloud);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      // pixel centre (u + 0.5) scaled by 2 lands in colour pixel 2u + 1
      ASSERT_EQ (cloud.at (u, v).r, 2 * u + 1);
      ASSERT_EQ (cloud.at (u, v).g, 2 * v + 1);
      ASSERT_EQ (cloud.at (u, v).b, (2 * u + 1 + 2 * v + 1) & 0xFF);
      ASSERT_EQ (cloud.at (u, v).a, 255);
    }
  // a smaller colour image: (u + 0.5) * 0.5 -> u / 2
  const RGBDFrame g = randomFrame (rng, w, h, w / 2, h / 2);
  d2c.setInputFrame (g);
  d2c.compute (cloud);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      ASSERT_EQ (cloud.at (u, v).r, u / 2);
      ASSERT_EQ (cloud.at (u, v).g, v / 2);
    }
}

TEST (DepthImageToPointCloud, RawArraysMaxDepthAndXYZ)
{
  std::mt19937 rng (test::testSeed () + 2);
  const RGBDFrame f = randomFrame (rng, 20, 10, 20, 10);
  DepthImageToPointCloud<pcl::PointXYZ> d2c;
  d2c.setDepthImage (f.depth.data (), 20, 10);
  d2c.setCameraModel (f.camera);
  d2c.setMaxDepth (20.f);
  EXPECT_EQ (d2c.getMaxDepth (), 20.f);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  d2c.compute (cloud);
  for (int v = 0; v < 10; ++v)
    for (int u = 0; u < 20; ++u) {
      const float d = f.depthAt (u, v);
      EXPECT_EQ (std::isfinite (cloud.at (u, v).z), d > 0.f && d <= 20.f);
      if (d > 0.f) {
        EXPECT_FLOAT_EQ (cloud.at (u, v).z, d);
      }
    }
  // no colour: the default colour
  DepthImageToPointCloud<pcl::PointXYZRGB> c2;
  c2.setDepthImage (f.depth.data (), 20, 10);
  c2.setCameraModel (f.camera);
  c2.setDefaultColor (1, 2, 3);
  pcl::PointCloud<pcl::PointXYZRGB> cc;
  c2.compute (cc);
  for (const auto& p : cc) {
    ASSERT_EQ (p.r, 1);
    ASSERT_EQ (p.g, 2);
    ASSERT_EQ (p.b, 3);
    ASSERT_EQ (p.a, 255);
  }
}

TEST (DepthImageToPointCloud, FrameToCloudAndPointsAgree)
{
  std::mt19937 rng (test::testSeed () + 3);
  const RGBDFrame f = randomFrame (rng, 30, 20, 30, 20);
  const auto cloud = frameToCloud (f, PointFrame::UPRIGHT);
  const auto pts = frameToPoints (f, PointFrame::UPRIGHT);
  std::size_t k = 0;
  for (const auto& p : cloud->points)
    if (std::isfinite (p.x)) {
      ASSERT_LT (k, pts.size ());
      ASSERT_EQ (p.getVector3fMap (), pts[k]);
      ++k;
    }
  EXPECT_EQ (k, pts.size ());
}

TEST (DepthImageToPointCloud, BadInputThrows)
{
  DepthImageToPointCloud<pcl::PointXYZ> d2c;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  EXPECT_THROW (d2c.compute (cloud), InvalidInput); // nothing set
  std::vector<float> depth (12, 1.f);
  d2c.setDepthImage (depth.data (), 4, 3);
  EXPECT_THROW (d2c.compute (cloud), InvalidInput); // no camera
  d2c.setCameraModel (CameraModel (100.f, 100.f, 2.f, 1.5f, 4, 3));
  EXPECT_NO_THROW (d2c.compute (cloud));
  d2c.setColorImage (nullptr, 4, 3);
  EXPECT_THROW (d2c.compute (cloud), InvalidInput);
  RGBDFrame f;
  f.camera = CameraModel (100.f, 100.f, 2.f, 1.5f, 4, 3);
  f.depth.assign (11, 1.f); // one short
  d2c.setInputFrame (f);
  EXPECT_THROW (d2c.compute (cloud), InvalidInput);
  EXPECT_THROW (frameToPoints (f), InvalidInput);
  f.depth.assign (12, 1.f);
  f.rgb.assign (5, 0);
  f.color_width = 4;
  f.color_height = 3;
  EXPECT_THROW (frameToCloud (f), InvalidInput);
}
