/*
 * pcl_dss: tests of pcl/dss/filters/manhattan.h (PCL-free core).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/manhattan.h>

#include <dss_test_utils.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace pcl::dss;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double
angleDeg (const Eigen::Vector3f& a, const Eigen::Vector3f& b)
{
  const Eigen::Vector3d x = a.cast<double> ().normalized (), y = b.cast<double> ().normalized ();
  return std::atan2 (x.cross (y).norm (), x.dot (y)) / kDeg;
}

Eigen::Vector3f
randomUnit (std::mt19937& rng)
{
  std::normal_distribution<float> g;
  Eigen::Vector3f v (g (rng), g (rng), g (rng));
  return v.normalized ();
}

/** a direction within max_deg of z */
Eigen::Vector3f
randomTiltedUp (std::mt19937& rng, float max_deg)
{
  std::uniform_real_distribution<float> th (0.f, max_deg * static_cast<float> (kDeg)),
      ph (0.f, 2.f * static_cast<float> (kPi));
  const float t = th (rng), p = ph (rng);
  return {std::sin (t) * std::cos (p), std::sin (t) * std::sin (p), std::cos (t)};
}

/** perturb a unit vector by a Gaussian angle of sigma_deg */
Eigen::Vector3f
jitter (const Eigen::Vector3f& n, float sigma_deg, std::mt19937& rng)
{
  std::normal_distribution<float> g (0.f, sigma_deg * static_cast<float> (kDeg));
  const Eigen::Vector3f a = n.unitOrthogonal (), b = n.cross (a);
  return (n + g (rng) * a + g (rng) * b).normalized ();
}

/** Normals of a Manhattan scene with the given up and wall yaw (room axes u0, u1 perpendicular to up). */
std::vector<Eigen::Vector3f>
manhattanNormals (const Eigen::Vector3f& up, float yaw, int n_floor, int n_wall0, int n_wall1, int n_clutter,
                  float sigma_deg, std::mt19937& rng)
{
  const Eigen::Matrix3f R = Eigen::Quaternionf::FromTwoVectors (Eigen::Vector3f::UnitZ (), up).toRotationMatrix ();
  const Eigen::Vector3f w0 = R * Eigen::Vector3f (std::cos (yaw), std::sin (yaw), 0.f);
  const Eigen::Vector3f w1 = R * Eigen::Vector3f (-std::sin (yaw), std::cos (yaw), 0.f);
  std::vector<Eigen::Vector3f> n;
  std::bernoulli_distribution coin;
  for (int i = 0; i < n_floor; ++i)
    n.push_back (jitter (coin (rng) ? up : -up, sigma_deg, rng));
  for (int i = 0; i < n_wall0; ++i)
    n.push_back (jitter (coin (rng) ? w0 : -w0, sigma_deg, rng));
  for (int i = 0; i < n_wall1; ++i)
    n.push_back (jitter (coin (rng) ? w1 : -w1, sigma_deg, rng));
  for (int i = 0; i < n_clutter; ++i)
    n.push_back (randomUnit (rng));
  std::shuffle (n.begin (), n.end (), rng);
  return n;
}

} // namespace

TEST (Manhattan, TiltRotationIsMinimalAndTakesUpToZ)
{
  std::mt19937 rng (pcl::dss::test::testSeed ());
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3f up = randomTiltedUp (rng, 80.f);
    const Eigen::Matrix3f R = tiltRotationFromUp (up);
    EXPECT_LT ((R * up - Eigen::Vector3f::UnitZ ()).norm (), 1e-5f);
    EXPECT_NEAR (R.determinant (), 1.f, 1e-5f);
    // independent reference: Rodrigues about the axis up x z by the angle between them (float64)
    const Eigen::Vector3d ud = up.cast<double> ().normalized ();
    const Eigen::Vector3d axis = ud.cross (Eigen::Vector3d::UnitZ ());
    const double ang = std::atan2 (axis.norm (), ud.z ());
    Eigen::Matrix3d ref = Eigen::Matrix3d::Identity ();
    if (axis.norm () > 1e-12)
      ref = Eigen::AngleAxisd (ang, axis.normalized ()).toRotationMatrix ();
    EXPECT_LT ((R.cast<double> () - ref).cwiseAbs ().maxCoeff (), 1e-5);
    // no yaw: the upper 2x2 block is symmetric (rotation axis in the xy-plane), like SUN RGB-D's Rtilt
    EXPECT_NEAR (R (0, 1), R (1, 0), 1e-5f);
    EXPECT_LT ((upFromRtilt (R) - up).norm (), 1e-5f);
  }
  EXPECT_TRUE (tiltRotationFromUp (Eigen::Vector3f::UnitZ ()).isApprox (Eigen::Matrix3f::Identity ()));
  EXPECT_TRUE (tiltRotationFromUp (Eigen::Vector3f::Zero ()).isApprox (Eigen::Matrix3f::Identity ()));
}

TEST (Manhattan, AnglesBetweenRotations)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 1);
  std::uniform_real_distribution<float> yawd (-1.f, 1.f);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3f a = randomTiltedUp (rng, 40.f), b = randomTiltedUp (rng, 40.f);
    const Eigen::Matrix3f Ra = tiltRotationFromUp (a), Rb = tiltRotationFromUp (b);
    EXPECT_NEAR (tiltAngleBetween (Ra, Rb) / kDeg, angleDeg (a, b), 1e-3);
    // a pure yaw on top of a tilt changes the rotation angle, not the tilt angle
    const float y = yawd (rng);
    const Eigen::Matrix3f Ry = Eigen::AngleAxisf (y, Eigen::Vector3f::UnitZ ()).toRotationMatrix () * Ra;
    EXPECT_NEAR (tiltAngleBetween (Ry, Ra), 0.f, 1e-5f);
    EXPECT_NEAR (rotationAngleBetween (Ry, Ra), std::abs (y), 1e-4f);
    const double ref = Eigen::AngleAxisd ((Ra * Rb.transpose ()).cast<double> ()).angle ();
    EXPECT_NEAR (rotationAngleBetween (Ra, Rb), ref, 1e-4);
  }
}

TEST (Manhattan, YawWrapping)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 2);
  std::uniform_real_distribution<float> any (-20.f, 20.f);
  for (int k = 0; k < 1000; ++k) {
    const float a = any (rng), b = any (rng);
    const float w = wrapYawQuarter (a);
    EXPECT_GE (w, -static_cast<float> (kPi / 4));
    EXPECT_LT (w, static_cast<float> (kPi / 4));
    // brute force: the representative of a + k pi/2 in the interval
    double best = 1e9;
    for (int j = -40; j <= 40; ++j) {
      const double c = a + j * kPi / 2;
      if (c >= -kPi / 4 - 1e-6 && c < kPi / 4 + 1e-6)
        best = c;
    }
    EXPECT_NEAR (w, best, 2e-5);
    double dref = 1e9;
    for (int j = -40; j <= 40; ++j)
      dref = std::min (dref, std::abs (static_cast<double> (a) - b + j * kPi / 2));
    EXPECT_NEAR (yawDifferenceMod90 (a, b), dref, 2e-5);
  }
  EXPECT_NEAR (yawDifferenceMod90 (0.01f, static_cast<float> (kPi / 2) - 0.01f), 0.02f, 1e-5f);
}

TEST (Manhattan, UpFromFloorAndWalls)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 3);
  std::uniform_real_distribution<float> yawd (0.f, 1.5f);
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector3f up = randomTiltedUp (rng, 35.f);
    const auto n = manhattanNormals (up, yawd (rng), 800, 1200, 600, 800, 2.f, rng);
    const UpEstimate e = estimateUpDirection (n, Eigen::Vector3f::UnitZ ());
    EXPECT_LT (angleDeg (e.up, up), 0.3) << "scene " << k;
    EXPECT_TRUE (e.constrained);
    EXPECT_EQ (e.num_normals, static_cast<int> (n.size ()));
    EXPECT_GT (e.support (), 0.4f);
    EXPECT_GT (e.up.dot (Eigen::Vector3f::UnitZ ()), 0.f);
  }
}

TEST (Manhattan, UpFromTwoWallsWithoutFloor)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 4);
  std::uniform_real_distribution<float> yawd (0.2f, 1.3f);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3f up = randomTiltedUp (rng, 30.f);
    const auto n = manhattanNormals (up, yawd (rng), 0, 1500, 900, 500, 2.f, rng);
    const UpEstimate e = estimateUpDirection (n, Eigen::Vector3f::UnitZ ());
    EXPECT_LT (angleDeg (e.up, up), 0.5) << "scene " << k;
    EXPECT_TRUE (e.constrained);
    EXPECT_EQ (e.horizontal_support < 50, true);
  }
}

TEST (Manhattan, SingleWallIsFlaggedAndClosestToPrior)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 5);
  // one wall, normal w: up is only known to be perpendicular to w
  const Eigen::Vector3f w = Eigen::Vector3f (0.1f, 0.95f, -0.3f).normalized ();
  std::vector<Eigen::Vector3f> n;
  for (int i = 0; i < 2000; ++i)
    n.push_back (jitter (w, 1.f, rng));
  const Eigen::Vector3f prior = Eigen::Vector3f::UnitZ ();
  const UpEstimate e = estimateUpDirection (n, prior);
  EXPECT_FALSE (e.constrained);
  const Eigen::Vector3f ref = (prior - prior.dot (w) * w).normalized ();
  EXPECT_LT (angleDeg (e.up, ref), 0.5);
  EXPECT_LT (std::abs (e.up.dot (w)), 0.01f);
}

TEST (Manhattan, DegenerateNormals)
{
  // nothing usable: the prior comes back, with no support
  std::vector<Eigen::Vector3f> bad
      = {Eigen::Vector3f::Zero (), Eigen::Vector3f (std::nanf (""), 0.f, 1.f), Eigen::Vector3f (INFINITY, 0.f, 0.f)};
  const Eigen::Vector3f prior = Eigen::Vector3f (0.f, 0.2f, 1.f);
  UpEstimate e = estimateUpDirection (bad, prior);
  EXPECT_EQ (e.num_normals, 0);
  EXPECT_LT (angleDeg (e.up, prior), 1e-4);
  EXPECT_EQ (e.support (), 0.f);
  e = estimateUpDirection ({}, Eigen::Vector3f (std::nanf (""), 0.f, 0.f));
  EXPECT_TRUE (e.up.isApprox (Eigen::Vector3f::UnitZ ()));
  // isotropic normals: little Manhattan support
  std::mt19937 rng (pcl::dss::test::testSeed () + 6);
  std::vector<Eigen::Vector3f> iso;
  for (int i = 0; i < 4000; ++i)
    iso.push_back (randomUnit (rng));
  e = estimateUpDirection (iso, Eigen::Vector3f::UnitZ ());
  EXPECT_LT (e.support (), 0.15f);
  EXPECT_LE (angleDeg (e.up, Eigen::Vector3f::UnitZ ()), 51.0);
}

TEST (Manhattan, RoomYawFromWallNormals)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 7);
  std::uniform_real_distribution<float> yawd (-3.f, 3.f);
  for (int k = 0; k < 40; ++k) {
    const float yaw = yawd (rng);
    const auto n = manhattanNormals (Eigen::Vector3f::UnitZ (), yaw, 1000, 900, 400, 1000, 3.f, rng);
    const YawEstimate e = estimateRoomYaw (n);
    ASSERT_TRUE (e.valid);
    EXPECT_LT (yawDifferenceMod90 (e.yaw, yaw) / kDeg, 0.5) << "yaw " << yaw;
    EXPECT_GE (e.yaw, -static_cast<float> (kPi / 4));
    EXPECT_LT (e.yaw, static_cast<float> (kPi / 4));
    EXPECT_GT (e.confidence, 0.5f);
  }
  // near the wrap-around at 0 / 90 degrees
  const auto n = manhattanNormals (Eigen::Vector3f::UnitZ (), static_cast<float> (kPi / 4 - 0.3 * kDeg), 0, 800, 800, 0,
                                   3.f, rng);
  EXPECT_LT (yawDifferenceMod90 (estimateRoomYaw (n).yaw, static_cast<float> (kPi / 4 - 0.3 * kDeg)) / kDeg, 0.3);
}

TEST (Manhattan, RoomYawNeedsWalls)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 8);
  // floor only: no wall normals at all
  const auto n = manhattanNormals (Eigen::Vector3f::UnitZ (), 0.f, 2000, 0, 0, 0, 1.f, rng);
  YawEstimate e = estimateRoomYaw (n);
  EXPECT_FALSE (e.valid);
  EXPECT_EQ (e.num_wall_normals, 0);
  YawEstimationParams p;
  p.min_support = 50;
  const auto few = manhattanNormals (Eigen::Vector3f::UnitZ (), 0.4f, 0, 20, 0, 0, 1.f, rng);
  e = estimateRoomYaw (few, p);
  EXPECT_FALSE (e.valid);
  EXPECT_EQ (e.support, 20);
}

TEST (Manhattan, LowestLevel)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 9);
  std::normal_distribution<float> g (0.f, 0.01f);
  std::uniform_real_distribution<float> scatter (-3.f, 1.f);
  for (int k = 0; k < 20; ++k) {
    const float floor = -1.0f - 0.05f * k, table = floor + 0.75f;
    std::vector<float> h, floor_only;
    for (int i = 0; i < 600; ++i) {
      h.push_back (floor + g (rng));
      floor_only.push_back (h.back ());
    }
    for (int i = 0; i < 900; ++i)
      h.push_back (table + g (rng));
    for (int i = 0; i < 30; ++i) // sparse outliers, some below the floor
      h.push_back (scatter (rng));
    h.push_back (std::nanf (""));
    std::shuffle (h.begin (), h.end (), rng);
    float level = 0.f;
    LevelParams p;
    p.min_count = 150;
    ASSERT_TRUE (findLowestLevel (h, level, p));
    std::sort (floor_only.begin (), floor_only.end ());
    EXPECT_NEAR (level, floor_only[floor_only.size () / 2], 0.01f);
  }
  float level = 0.f;
  EXPECT_FALSE (findLowestLevel ({}, level));
  EXPECT_FALSE (findLowestLevel ({std::nanf (""), INFINITY}, level));
  LevelParams p;
  p.min_count = 100;
  EXPECT_FALSE (findLowestLevel (std::vector<float> (50, -1.f), level, p));
  // huge spread does not blow up the histogram
  std::vector<float> wide (300, -1.2f);
  wide.push_back (-1e30f);
  wide.push_back (1e30f);
  EXPECT_TRUE (findLowestLevel (wide, level, p));
}
