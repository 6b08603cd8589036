/*
 * pcl_dss: tests of pcl/dss/common/box.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/box.h>

#include "common_test_utils.h"
#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {

double
cross2 (const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& p)
{
  return (static_cast<double> (b.x ()) - a.x ()) * (static_cast<double> (p.y ()) - a.y ()) -
         (static_cast<double> (b.y ()) - a.y ()) * (static_cast<double> (p.x ()) - a.x ());
}

/** Inside test from the corners alone: between the bottom and top face heights and left of every bottom edge
 * (the bottom face is counter-clockwise seen from above). \a eps grows (> 0) or shrinks (< 0) the box. */
bool
insideByCorners (const std::array<Eigen::Vector3f, 8>& c, const Eigen::Vector3f& p, double eps)
{
  if (p.z () < c[0].z () - eps || p.z () > c[4].z () + eps)
    return false;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3f &a = c[i], &b = c[(i + 1) % 4];
    const double len = std::hypot (b.x () - a.x (), b.y () - a.y ());
    if (cross2 (a, b, p) < -eps * len)
      return false;
  }
  return true;
}

/** A box with a left-handed horizontal basis (second axis flipped), as some annotations give. */
OrientedBox3D
leftHanded (OrientedBox3D b)
{
  b.basis.row (1) *= -1.f;
  return b;
}

} // namespace

TEST (OrientedBox3D, FromYawAndYaw)
{
  for (float yaw : {0.f, 0.5f, -1.2f, 3.f, -3.f, 1.5707964f}) {
    const OrientedBox3D b = OrientedBox3D::fromYaw ({1, 2, 3}, yaw, {0.5f, 0.25f, 1.f}, 7, 0.5f);
    EXPECT_NEAR (b.yaw (), yaw, 1e-6f);
    EXPECT_TRUE ((b.basis * b.basis.transpose ()).isIdentity (1e-6f));
    EXPECT_NEAR (b.basis.determinant (), 1.f, 1e-6f);
    EXPECT_EQ (b.basis.row (2), Eigen::RowVector3f (0, 0, 1));
    EXPECT_NEAR (b.basis (0, 0), std::cos (yaw), 1e-6f); // first axis at angle yaw from +x
    EXPECT_NEAR (b.basis (0, 1), std::sin (yaw), 1e-6f);
    EXPECT_EQ (b.label, 7);
    EXPECT_EQ (b.score, 0.5f);
    EXPECT_EQ (b.size (), Eigen::Vector3f (1.f, 0.5f, 2.f));
    EXPECT_TRUE (b.isGravityAligned ());
    EXPECT_TRUE (b.isValid ());
  }
}

TEST (OrientedBox3D, CornersAgreeWithContainment)
{
  std::mt19937 rng (pcl::dss::test::testSeed (51));
  std::uniform_real_distribution<float> u (-1.f, 1.f);
  for (int t = 0; t < 200; ++t) {
    OrientedBox3D b = pcl::dss::test::randomBox (rng, 2.f, 1.f, 0.1f, 1.f);
    if (t % 3 == 0)
      b = leftHanded (b);
    const auto c = b.corners ();
    // every corner is on the boundary: contained (within rounding), and outside when pushed outwards
    for (const auto& p : c) {
      EXPECT_TRUE (b.contains (p, 1e-5f));
      EXPECT_FALSE (b.contains (b.centroid + 1.001f * (p - b.centroid)));
    }
    // bottom face counter-clockwise seen from above, top face straight above it
    double area = 0.0;
    for (int i = 0; i < 4; ++i)
      area += 0.5 * cross2 (c[0], c[i], c[(i + 1) % 4]);
    EXPECT_NEAR (area, 4.0 * b.half_size.x () * b.half_size.y (), 1e-4);
    for (int i = 0; i < 4; ++i) {
      EXPECT_TRUE (c[i + 4].head<2> ().isApprox (c[i].head<2> (), 1e-5f));
      EXPECT_NEAR (c[i + 4].z () - c[i].z (), 2.f * b.half_size.z (), 1e-5f);
    }
    // random points: contains() agrees with the corner-based test away from the boundary
    const Eigen::Vector3f ext = b.half_size * 1.5f + Eigen::Vector3f::Constant (0.1f);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3f p = b.centroid + Eigen::Vector3f (u (rng) * ext.norm (), u (rng) * ext.norm (), u (rng) * ext.z ());
      const bool in_strict = insideByCorners (c, p, -1e-4), in_loose = insideByCorners (c, p, 1e-4);
      if (in_strict == in_loose) {
        EXPECT_EQ (b.contains (p), in_strict) << t << " " << k;
      }
    }
    // the footprint is the bottom face in the xy-plane
    const auto f = b.footprint ();
    for (int i = 0; i < 4; ++i)
      EXPECT_TRUE (f[i].isApprox (c[i].head<2> (), 1e-5f));
  }
}

TEST (OrientedBox3D, ContainsWithMargin)
{
  const OrientedBox3D b = OrientedBox3D::fromYaw ({0, 0, 0}, 0.4f, {0.5f, 0.3f, 0.2f});
  const Eigen::Vector3f out = b.basis.row (0).transpose () * 0.55f; // 5 cm beyond the first face
  EXPECT_FALSE (b.contains (out));
  EXPECT_FALSE (b.contains (out, 0.04f));
  EXPECT_TRUE (b.contains (out, 0.06f));
  EXPECT_TRUE (b.contains (b.centroid));
  EXPECT_FALSE (b.contains (Eigen::Vector3f (0, 0, 0.25f)));
}

TEST (OrientedBox3D, VolumeFromCorners)
{
  std::mt19937 rng (pcl::dss::test::testSeed (52));
  for (int t = 0; t < 100; ++t) {
    const OrientedBox3D b = pcl::dss::test::randomBox (rng);
    const auto c = b.corners ();
    const double v = (c[1] - c[0]).cast<double> ().norm () * (c[3] - c[0]).cast<double> ().norm () *
                     (c[4] - c[0]).cast<double> ().norm ();
    EXPECT_NEAR (b.volume (), v, 1e-5 * std::max (1.0, v));
    EXPECT_NEAR (b.volume (), b.size ().prod (), 1e-6);
  }
  EXPECT_EQ (OrientedBox3D ().volume (), 0.f);
}

TEST (OrientedBox3D, TransformRoundTrip)
{
  std::mt19937 rng (pcl::dss::test::testSeed (53));
  std::uniform_real_distribution<float> u (-3.f, 3.f);
  for (int t = 0; t < 100; ++t) {
    const OrientedBox3D b = pcl::dss::test::randomBox (rng);
    Eigen::Affine3f tr = Eigen::Translation3f (u (rng), u (rng), u (rng)) *
                         Eigen::AngleAxisf (u (rng), Eigen::Vector3f::UnitZ ());
    const OrientedBox3D m = b.transformed (tr);
    EXPECT_TRUE (m.isGravityAligned ());
    EXPECT_NEAR (m.volume (), b.volume (), 1e-6f);
    const OrientedBox3D back = m.transformed (tr.inverse ());
    EXPECT_TRUE (back.centroid.isApprox (b.centroid, 1e-5f) || (back.centroid - b.centroid).norm () < 1e-5f);
    EXPECT_TRUE (back.basis.isApprox (b.basis, 1e-5f));
    EXPECT_EQ (back.half_size, b.half_size);
    // a point is inside the box exactly when its image is inside the image of the box
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3f p = b.centroid + 0.5f * Eigen::Vector3f (u (rng), u (rng), u (rng));
      const Eigen::Vector3f l = b.toLocal (p).cwiseAbs () - b.half_size;
      if (l.cwiseAbs ().minCoeff () < 1e-4f)
        continue; // too close to a face for float rounding
      EXPECT_EQ (m.contains (tr * p), b.contains (p));
    }
    // corners map to corners
    const auto cb = b.corners (), cm = m.corners ();
    for (int i = 0; i < 8; ++i)
      EXPECT_LT ((tr * cb[i] - cm[i]).norm (), 1e-4f);
  }
  // a rotation about x tilts the box: accepted, but no longer gravity-aligned
  const OrientedBox3D b = OrientedBox3D::fromYaw ({0, 0, 0}, 0.3f, {1, 1, 1});
  const OrientedBox3D tilted = b.transformed (Eigen::Affine3f (Eigen::AngleAxisf (0.2f, Eigen::Vector3f::UnitX ())));
  EXPECT_FALSE (tilted.isGravityAligned ());
  EXPECT_TRUE (tilted.isValid ());
}

TEST (OrientedBox3D, ValidityAndBounds)
{
  OrientedBox3D b = OrientedBox3D::fromYaw ({0.5f, -1, 2}, 0.7f, {0.5f, 0.3f, 0.2f});
  EXPECT_TRUE (b.isValid ());
  EXPECT_TRUE (leftHanded (b).isGravityAligned ());
  const auto [lo, hi] = b.aabb ();
  const auto c = b.corners ();
  for (int a = 0; a < 3; ++a) {
    float mn = HUGE_VALF, mx = -HUGE_VALF;
    for (const auto& p : c) {
      mn = std::min (mn, p[a]);
      mx = std::max (mx, p[a]);
    }
    EXPECT_NEAR (lo[a], mn, 1e-5f); // tight: attained by a corner
    EXPECT_NEAR (hi[a], mx, 1e-5f);
  }
  OrientedBox3D n = b;
  n.centroid.y () = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_FALSE (n.isValid ());
  n = b;
  n.half_size.x () = -0.1f;
  EXPECT_FALSE (n.isValid ());
  n = b;
  n.basis (0, 0) *= 1.1f;
  EXPECT_FALSE (n.isValid ());
  EXPECT_FALSE (n.isGravityAligned ());
  n = b;
  n.score = std::numeric_limits<float>::infinity ();
  EXPECT_FALSE (n.isValid ());
  n = b;
  n.basis.row (2) *= -1.f; // upside down
  EXPECT_FALSE (n.isGravityAligned ());
}
