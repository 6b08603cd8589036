/*
 * pcl_dss: tests of pcl/dss/common/camera.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/camera.h>

#include "dss_test_utils.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {

Eigen::Matrix3f
randomRotation (std::mt19937& rng)
{
  std::normal_distribution<float> n;
  Eigen::Quaternionf q (n (rng), n (rng), n (rng), n (rng));
  q.normalize ();
  return q.toRotationMatrix ();
}

/** A tilt-only rotation as Rtilt is: pitch about x and roll about y (no yaw). */
Eigen::Matrix3f
randomTilt (std::mt19937& rng)
{
  std::uniform_real_distribution<float> a (-0.4f, 0.4f);
  return (Eigen::AngleAxisf (a (rng), Eigen::Vector3f::UnitX ()) * Eigen::AngleAxisf (a (rng), Eigen::Vector3f::UnitY ()))
      .toRotationMatrix ();
}

/** Reads \a rows x \a cols numbers of a SUN RGB-D text matrix. */
bool
readMatrix (const std::filesystem::path& f, int rows, int cols, Eigen::MatrixXf& m)
{
  std::ifstream is (f);
  m.resize (rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (!(is >> m (r, c)))
        return false;
  return true;
}

} // namespace

TEST (CameraModel, ProjectBackProjectRoundTrip)
{
  std::mt19937 rng (pcl::dss::test::testSeed (61));
  std::uniform_real_distribution<float> uu (0.f, 639.f), uv (0.f, 479.f), uz (0.3f, 8.f);
  for (float offset : {0.f, 1.f}) {
    const CameraModel cam (525.f, 520.f, 319.5f, 239.5f, 640, 480, offset);
    ASSERT_TRUE (cam.isValid ());
    for (int k = 0; k < 1000; ++k) {
      const float u = uu (rng), v = uv (rng), z = uz (rng);
      const Eigen::Vector3f p = cam.backProject (u, v, z);
      EXPECT_FLOAT_EQ (p.z (), z);
      const Eigen::Vector2f uv2 = cam.project (p);
      EXPECT_NEAR (uv2.x (), u, 1e-3f);
      EXPECT_NEAR (uv2.y (), v, 1e-3f);
      // the same through the upright frame
      Eigen::Vector2f q;
      float depth = 0.f;
      ASSERT_TRUE (cam.projectUpright (cam.toUpright (p), q, depth));
      EXPECT_NEAR (depth, z, 1e-4f);
      EXPECT_NEAR (q.x (), u, 2e-3f);
      EXPECT_NEAR (q.y (), v, 2e-3f);
    }
    Eigen::Vector2f q;
    float depth;
    EXPECT_FALSE (cam.projectUpright (cam.toUpright (Eigen::Vector3f (0, 0, -1)), q, depth)); // behind
  }
}

// SUN RGB-D back-projects 1-based pixel coordinates: with pixel_offset 1 the 0-based pixel (cx - 1, cy - 1) lies
// on the optical axis; with offset 0, pixel (cx, cy) does.
TEST (CameraModel, SunRgbdOneBasedConvention)
{
  const CameraModel sun (520.f, 520.f, 278.f, 215.f, 561, 427, 1.f), zero (520.f, 520.f, 278.f, 215.f, 561, 427, 0.f);
  EXPECT_TRUE (sun.backProject (277.f, 214.f, 2.f).head<2> ().isZero ());
  EXPECT_TRUE (zero.backProject (278.f, 215.f, 2.f).head<2> ().isZero ());
  EXPECT_NEAR (sun.backProject (0.f, 0.f, 1.f).x (), (1.f - 278.f) / 520.f, 1e-7f);
  EXPECT_NEAR (zero.backProject (0.f, 0.f, 1.f).x (), (0.f - 278.f) / 520.f, 1e-7f);
  // default is the SUN RGB-D convention
  EXPECT_EQ (CameraModel ().pixel_offset, 1.f);
}

TEST (CameraModel, FramesAndK)
{
  CameraModel cam (500.f, 510.f, 320.f, 240.f, 640, 480);
  // Rtilt = I: camera x right, y down, z forward -> upright x right, y forward, z up
  EXPECT_TRUE (cam.toUpright (Eigen::Vector3f (1, 0, 0)).isApprox (Eigen::Vector3f (1, 0, 0)));
  EXPECT_TRUE (cam.toUpright (Eigen::Vector3f (0, 0, 1)).isApprox (Eigen::Vector3f (0, 1, 0)));
  EXPECT_TRUE (cam.toUpright (Eigen::Vector3f (0, 1, 0)).isApprox (Eigen::Vector3f (0, 0, -1)));
  std::mt19937 rng (pcl::dss::test::testSeed (62));
  for (int k = 0; k < 50; ++k) {
    cam.Rtilt = randomTilt (rng);
    const Eigen::Vector3f p = Eigen::Vector3f::Random ();
    EXPECT_TRUE (cam.toCamera (cam.toUpright (p)).isApprox (p, 1e-5f));
    // p_up = Rtilt * (x, z, -y)
    EXPECT_TRUE (cam.toUpright (p).isApprox (cam.Rtilt * Eigen::Vector3f (p.x (), p.z (), -p.y ()), 1e-5f));
  }
  Eigen::Matrix3f K;
  K << 500, 0, 320, 0, 510, 240, 0, 0, 1;
  EXPECT_EQ (CameraModel::fromK (K, 640, 480).K (), K);
  EXPECT_EQ (cam.K (), K);
  EXPECT_FALSE (CameraModel ().isValid ());
  EXPECT_FALSE (CameraModel (0.f, 1.f, 1.f, 1.f, 10, 10).isValid ());
  EXPECT_FALSE (CameraModel (std::nanf (""), 1.f, 1.f, 1.f, 10, 10).isValid ());
  EXPECT_FALSE (CameraModel (1.f, 1.f, 1.f, 1.f, 0, 10).isValid ());
}

TEST (CameraModel, RtiltExtrinsicsRoundTrip)
{
  std::mt19937 rng (pcl::dss::test::testSeed (63));
  Eigen::Matrix3f a, b;
  a << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  b << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Matrix3f E = randomRotation (rng);
    const Eigen::Matrix3f R = CameraModel::rtiltFromExtrinsics (E);
    EXPECT_TRUE (R.isApprox (a * E * b, 1e-6f)); // DESIGN.md's formula
    EXPECT_TRUE ((R * R.transpose ()).isIdentity (1e-5f));
    EXPECT_TRUE (CameraModel::extrinsicsFromRtilt (R).isApprox (E, 1e-5f));
    EXPECT_TRUE (CameraModel::rtiltFromExtrinsics (CameraModel::extrinsicsFromRtilt (E)).isApprox (E, 1e-5f));
  }
  EXPECT_TRUE (CameraModel::rtiltFromExtrinsics (Eigen::Matrix3f::Identity ()).isIdentity ());
}

TEST (DepthToPoints, MatchesPerPixelBackProject)
{
  std::mt19937 rng (pcl::dss::test::testSeed (64));
  std::uniform_real_distribution<float> uz (0.2f, 9.f), pick (0.f, 1.f);
  CameraModel cam (300.f, 310.f, 40.f, 30.f, 80, 60);
  cam.Rtilt = randomTilt (rng);
  std::vector<float> depth (80 * 60);
  std::size_t expect_valid = 0;
  for (auto& d : depth) {
    const float r = pick (rng);
    d = r < 0.1f ? 0.f : r < 0.15f ? std::numeric_limits<float>::quiet_NaN () : r < 0.2f ? -1.f : uz (rng);
    expect_valid += d > 0.f && d <= 8.f;
  }
  for (PointFrame frame : {PointFrame::CAMERA, PointFrame::UPRIGHT}) {
    std::vector<float> xyz (depth.size () * 3, 123.f);
    EXPECT_EQ (depthToPoints (depth.data (), cam, frame, xyz.data ()), expect_valid);
    for (int v = 0; v < 60; ++v)
      for (int u = 0; u < 80; ++u) {
        const std::size_t i = static_cast<std::size_t> (v) * 80 + u;
        const float d = depth[i];
        const Eigen::Vector3f got (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        if (!(d > 0.f && d <= 8.f)) {
          EXPECT_TRUE (std::isnan (got.x ()) && std::isnan (got.y ()) && std::isnan (got.z ()));
          continue;
        }
        Eigen::Vector3f p = cam.backProject (static_cast<float> (u), static_cast<float> (v), d);
        if (frame == PointFrame::UPRIGHT)
          p = cam.toUpright (p);
        EXPECT_LT ((got - p).norm (), 1e-5f * d) << u << " " << v;
      }
  }
  // a different max depth
  std::vector<float> xyz (depth.size () * 3);
  std::size_t n3 = 0;
  for (float d : depth)
    n3 += d > 0.f && d <= 3.f;
  EXPECT_EQ (depthToPoints (depth.data (), cam, PointFrame::CAMERA, xyz.data (), 3.f), n3);
}

// Real SUN RGB-D calibration: the toolbox's read3dPoints (meshgrid over 1-based pixels, x3 = (x - cx) z / fx,
// y3 = (y - cy) z / fy, points = Rtilt * [x3 z3 -y3]) written out here, against depthToPoints in the upright frame.
TEST (DepthToPoints, SunRgbdToolboxFormulaOnRealCalibration)
{
  const auto dir = pcl::dss::test::dataDir () / "sunrgbd" / "b3do_img_0063";
  if (!std::filesystem::exists (dir / "intrinsics.txt"))
    GTEST_SKIP () << "no " << dir;
  Eigen::MatrixXf K, E;
  ASSERT_TRUE (readMatrix (dir / "intrinsics.txt", 3, 3, K));
  std::filesystem::path ext;
  for (const auto& e : std::filesystem::directory_iterator (dir / "extrinsics"))
    ext = e.path ();
  ASSERT_TRUE (readMatrix (ext, 3, 4, E));
  CameraModel cam = CameraModel::fromK (K, 561, 427);
  const Eigen::Matrix3f E3 = E.block<3, 3> (0, 0);
  cam.Rtilt = CameraModel::rtiltFromExtrinsics (E3);
  EXPECT_TRUE ((cam.Rtilt * cam.Rtilt.transpose ()).isIdentity (1e-4f));
  EXPECT_NEAR (cam.Rtilt.determinant (), 1.f, 1e-4f);
  // the camera looks forward (+y up-right frame) and is pitched down a little, as a Kinect on a tripod is
  const Eigen::Vector3f axis = cam.toUpright (Eigen::Vector3f (0, 0, 1));
  EXPECT_GT (axis.y (), 0.9f);
  EXPECT_LT (axis.z (), 0.f);
  std::mt19937 rng (pcl::dss::test::testSeed (65));
  std::uniform_real_distribution<float> uz (0.5f, 6.f);
  std::vector<float> depth (561 * 427);
  for (auto& d : depth)
    d = uz (rng);
  std::vector<float> xyz (depth.size () * 3);
  ASSERT_EQ (depthToPoints (depth.data (), cam, PointFrame::UPRIGHT, xyz.data ()), depth.size ());
  const double fx = K (0, 0), fy = K (1, 1), cx = K (0, 2), cy = K (1, 2);
  const Eigen::Matrix3d Rt = cam.Rtilt.cast<double> ();
  double max_err = 0.0;
  for (int y = 1; y <= 427; y += 7)
    for (int x = 1; x <= 561; x += 5) {
      const std::size_t i = static_cast<std::size_t> (y - 1) * 561 + (x - 1);
      const double z3 = depth[i], x3 = (x - cx) * z3 / fx, y3 = (y - cy) * z3 / fy;
      const Eigen::Vector3d p = Rt * Eigen::Vector3d (x3, z3, -y3);
      max_err = std::max (max_err, (p - Eigen::Vector3d (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2])).norm ());
    }
  EXPECT_LT (max_err, 1e-5 * 6.0);
}
