/*
 * pcl_dss: tests of pcl/dss/common/iou.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>

#include "common_test_utils.h"
#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace pcl::dss;
using pcl::dss::test::referenceIoU;

namespace {

constexpr float kPi = 3.14159265358979f;

OrientedBox3D
box (float x, float y, float z, float yaw, float hx, float hy, float hz)
{
  return OrientedBox3D::fromYaw (Eigen::Vector3f (x, y, z), yaw, Eigen::Vector3f (hx, hy, hz));
}

std::vector<Eigen::Vector2d>
regularPolygon (const Eigen::Vector2d& c, double r, int n, double phase)
{
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2.0 * M_PI * i / n;
    p.emplace_back (c.x () + r * std::cos (a), c.y () + r * std::sin (a));
  }
  return p;
}

} // namespace

// The brute-force reference itself: its 1e6-sample grid count against box.h's point containment, sample by sample
// (a coarser grid here, every sample really tested with OrientedBox3D::contains).
TEST (IoU, ReferenceAgreesWithPointContainment)
{
  std::mt19937 rng (pcl::dss::test::testSeed (7));
  for (int t = 0; t < 5; ++t) {
    const OrientedBox3D a = pcl::dss::test::randomBox (rng, 0.2f), b = pcl::dss::test::randomBox (rng, 0.2f, 1.f, 0.3f);
    const Eigen::Vector4d bb = pcl::dss::test::xyBounds ({a, b});
    const int n = 300;
    const double hx = (bb[1] - bb[0]) / n, hy = (bb[3] - bb[2]) / n;
    long long count = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3f p (static_cast<float> (bb[0] + (i + 0.5) * hx), static_cast<float> (bb[2] + (j + 0.5) * hy),
                                 0.f);
        Eigen::Vector3f pa = p, pb = p;
        pa.z () = a.centroid.z ();
        pb.z () = b.centroid.z ();
        count += (a.contains (pa) && b.contains (pb)) ? 1 : 0;
      }
    const pcl::dss::test::HalfPlanes ha = pcl::dss::test::halfPlanesOf (a), hb = pcl::dss::test::halfPlanesOf (b);
    const double area = pcl::dss::test::sampledIntersectionArea ({&ha, &hb}, bb[0], bb[1], bb[2], bb[3], n);
    // float containment vs double half-planes may disagree only on samples within rounding of an edge
    EXPECT_NEAR (area / (hx * hy), static_cast<double> (count), 2.0) << "pair " << t;
    EXPECT_GT (count, 0) << "pair " << t;
  }
}

// Acceptance: exact IoU vs the brute-force reference (1000 x 1000 = 1e6 samples of the footprint per pair, exact z
// overlap per column) within 1e-3 on 1000 random pairs. The reference counts, for every one of the 1e6 regular
// sample columns over the pair's xy bounding box, whether it lies in both footprints (half-plane tests from the
// centroid, basis and half sizes, independent of the clipping code); per row the inside samples form one run, so
// the count is done in O(1) per row and the whole test takes milliseconds even under ASan. The count differs from
// the true area by at most the cells cut by the polygon's boundary, whose errors largely cancel on a regular grid;
// the observed maximum over these pairs is printed.
TEST (IoU, AgreesWithBruteForceOnRandomPairs)
{
  std::mt19937 rng (pcl::dss::test::testSeed ());
  std::uniform_real_distribution<float> off (-1.2f, 1.2f), offz (-0.8f, 0.8f);
  double max_err = 0.0;
  int overlapping = 0;
  for (int t = 0; t < 1000; ++t) {
    const OrientedBox3D a = pcl::dss::test::randomBox (rng, 0.f, 0.f, 0.05f, 1.f);
    OrientedBox3D b = pcl::dss::test::randomBox (rng, 0.f, 0.f, 0.05f, 1.f);
    b.centroid = a.centroid + Eigen::Vector3f (off (rng), off (rng), offz (rng));
    const double ref = referenceIoU (a, b);
    const float got = iou3d (a, b);
    max_err = std::max (max_err, std::abs (ref - got));
    overlapping += ref > 0.0;
    ASSERT_NEAR (got, ref, 1e-3) << "pair " << t << " seed " << pcl::dss::test::testSeed ();
  }
  EXPECT_GT (overlapping, 500); // the offsets make most pairs overlap: the test exercises clipping, not rejection
  std::cout << "[ IoU ] max |exact - brute force| over 1000 pairs: " << max_err << std::endl;
}

TEST (IoU, SymmetricAndInUnitRange)
{
  std::mt19937 rng (pcl::dss::test::testSeed (99));
  for (int t = 0; t < 5000; ++t) {
    const OrientedBox3D a = pcl::dss::test::randomBox (rng, 1.f), b = pcl::dss::test::randomBox (rng, 1.f);
    const float ab = iou3d (a, b), ba = iou3d (b, a);
    EXPECT_EQ (ab, ba);
    EXPECT_GE (ab, 0.f);
    EXPECT_LE (ab, 1.f);
    EXPECT_EQ (intersectionVolume (a, b), intersectionVolume (b, a));
  }
}

TEST (IoU, EdgeCases)
{
  // identical, at any yaw
  for (float yaw : {0.f, 0.3f, kPi / 4, -2.f}) {
    const OrientedBox3D a = box (0.3f, -1.f, 0.2f, yaw, 0.4f, 0.7f, 0.5f);
    EXPECT_FLOAT_EQ (iou3d (a, a), 1.f) << yaw;
    EXPECT_NEAR (intersectionVolume (a, a), a.volume (), 1e-6);
  }
  // disjoint in x, in y, in z only
  const OrientedBox3D u = box (0, 0, 0, 0, 0.5f, 0.5f, 0.5f);
  EXPECT_EQ (iou3d (u, box (3, 0, 0, 0.4f, 0.5f, 0.5f, 0.5f)), 0.f);
  EXPECT_EQ (iou3d (u, box (0, -3, 0, 0.4f, 0.5f, 0.5f, 0.5f)), 0.f);
  EXPECT_EQ (iou3d (u, box (0, 0, 2, 0.4f, 0.5f, 0.5f, 0.5f)), 0.f);
  // nested: small box fully inside a large one -> v_small / v_large
  const OrientedBox3D big = box (0, 0, 0, 0.7f, 2.f, 1.5f, 1.f), small = box (0.2f, 0.1f, 0.1f, -0.4f, 0.3f, 0.2f, 0.4f);
  EXPECT_NEAR (iou3d (big, small), small.volume () / big.volume (), 1e-6);
  EXPECT_NEAR (iou3d (small, big), small.volume () / big.volume (), 1e-6);
  // touching faces (x), touching in z, touching at a corner: no volume in common
  EXPECT_EQ (iou3d (u, box (1, 0, 0, 0, 0.5f, 0.5f, 0.5f)), 0.f);
  EXPECT_EQ (iou3d (u, box (0, 0, 1, 0, 0.5f, 0.5f, 0.5f)), 0.f);
  EXPECT_EQ (iou3d (u, box (1, 1, 0, 0, 0.5f, 0.5f, 0.5f)), 0.f);
  EXPECT_NEAR (iou3d (u, box (1, 0, 0, kPi / 2, 0.5f, 0.5f, 0.5f)), 0.f, 1e-6);
  // rotated by 90 degrees: a square footprint is the same box; a w x d footprint overlaps in min(w,d)^2
  EXPECT_NEAR (iou3d (u, box (0, 0, 0, kPi / 2, 0.5f, 0.5f, 0.5f)), 1.f, 1e-6);
  const OrientedBox3D r0 = box (0, 0, 0, 0, 1.f, 0.25f, 0.5f), r90 = box (0, 0, 0, kPi / 2, 1.f, 0.25f, 0.5f);
  const double inter = 0.5 * 0.5 * 1.0, vol = 2.0 * 0.5 * 1.0;
  EXPECT_NEAR (iou3d (r0, r90), inter / (2 * vol - inter), 1e-6);
  // the same box with w and d exchanged and turned by 90 degrees is the identical box
  EXPECT_NEAR (iou3d (r0, box (0, 0, 0, kPi / 2, 0.25f, 1.f, 0.5f)), 1.f, 1e-6);
  // a square turned by 45 degrees inside its twin: footprint intersection 2 (sqrt2 - 1) of the unit square
  const double oct = 2.0 * (std::sqrt (2.0) - 1.0);
  EXPECT_NEAR (iou3d (u, box (0, 0, 0, kPi / 4, 0.5f, 0.5f, 0.5f)), oct / (2.0 - oct), 1e-6);
  // half shifted: 1/3
  EXPECT_NEAR (iou3d (u, box (0.5f, 0, 0, 0, 0.5f, 0.5f, 0.5f)), 1.0 / 3.0, 1e-6);
  // degenerate: zero height (no volume) -> 0 against anything, and two degenerate boxes (empty union) -> 0
  const OrientedBox3D flat = box (0, 0, 0, 0.2f, 0.5f, 0.5f, 0.f);
  EXPECT_EQ (iou3d (u, flat), 0.f);
  EXPECT_EQ (iou3d (flat, flat), 0.f);
  EXPECT_EQ (iou3d (flat, u), 0.f);
  const OrientedBox3D line = box (0, 0, 0, 0.2f, 0.5f, 0.f, 0.5f); // zero width
  EXPECT_EQ (iou3d (u, line), 0.f);
  EXPECT_EQ (iou3d (OrientedBox3D (), OrientedBox3D ()), 0.f);
}

TEST (IoU, InvalidBoxesThrow)
{
  const OrientedBox3D good = box (0, 0, 0, 0, 0.5f, 0.5f, 0.5f);
  OrientedBox3D nan_box = good;
  nan_box.centroid.x () = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (iou3d (good, nan_box), InvalidInput);
  OrientedBox3D neg = good;
  neg.half_size.y () = -0.1f;
  EXPECT_THROW (iou3d (neg, good), InvalidInput);
  OrientedBox3D tilted = good;
  tilted.basis = Eigen::AngleAxisf (0.3f, Eigen::Vector3f::UnitX ()).toRotationMatrix ();
  EXPECT_THROW (iou3d (good, tilted), InvalidInput);
  EXPECT_THROW (intersectionVolume (good, tilted), InvalidInput);
  EXPECT_THROW (iou3dMatrix ({good, good}, {good, tilted}), InvalidInput);
  try {
    iou3dMatrix ({good}, {good, tilted});
  }
  catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("box 1"), std::string::npos) << e.what ();
    EXPECT_EQ (std::string (e.what ()).find ('\n'), std::string::npos);
  }
}

TEST (IoU, MatrixEqualsPairwise)
{
  std::mt19937 rng (pcl::dss::test::testSeed (3));
  std::vector<OrientedBox3D> a, b;
  // 200 x 100 pairs: enough work for the threaded path (the matrix goes parallel from 16384 pairs)
  for (int i = 0; i < 200; ++i)
    a.push_back (pcl::dss::test::randomBox (rng, 1.5f));
  for (int i = 0; i < 100; ++i) {
    OrientedBox3D x = pcl::dss::test::randomBox (rng, 1.5f);
    if (i % 3 == 0) // axis-aligned ones take the fast path
      x = OrientedBox3D::fromYaw (x.centroid, (i % 4) * kPi / 2, x.half_size);
    b.push_back (x);
  }
  for (int threads : {1, 2, 0}) {
    const Eigen::MatrixXf m = iou3dMatrix (a, b, threads);
    ASSERT_EQ (m.rows (), 200);
    ASSERT_EQ (m.cols (), 100);
    for (int i = 0; i < 200; ++i)
      for (int j = 0; j < 100; ++j)
        ASSERT_EQ (m (i, j), iou3d (a[i], b[j])) << i << " " << j;
  }
  EXPECT_EQ (iou3dMatrix ({}, b).size (), 0);
  EXPECT_EQ (iou3dMatrix (a, {}).rows (), 200);
}

TEST (IoU, AxisAlignedFastPathAgreesWithClipping)
{
  // a box at yaw 0 (fast path) vs the same box at a yaw of 1e-3 rad (clipping): IoUs must be close
  std::mt19937 rng (pcl::dss::test::testSeed (5));
  for (int t = 0; t < 500; ++t) {
    OrientedBox3D a = pcl::dss::test::randomBox (rng, 1.f), b = pcl::dss::test::randomBox (rng, 1.f);
    a = OrientedBox3D::fromYaw (a.centroid, 0.f, a.half_size);
    b = OrientedBox3D::fromYaw (b.centroid, kPi / 2, b.half_size);
    OrientedBox3D bt = OrientedBox3D::fromYaw (b.centroid, kPi / 2 + 1e-4f, b.half_size);
    EXPECT_NEAR (iou3d (a, b), iou3d (a, bt), 2e-3);
    EXPECT_NEAR (iou3d (a, b), referenceIoU (a, b), 1e-3);
  }
}

TEST (ConvexIntersectionArea, AgainstBruteForce)
{
  std::mt19937 rng (pcl::dss::test::testSeed (11));
  std::uniform_real_distribution<double> uc (-0.5, 0.5), ur (0.2, 1.0), ua (0.0, 6.3);
  std::uniform_int_distribution<int> un (3, 9);
  double max_err = 0.0;
  for (int t = 0; t < 300; ++t) {
    const auto p = regularPolygon ({uc (rng), uc (rng)}, ur (rng), un (rng), ua (rng));
    const auto q = regularPolygon ({uc (rng), uc (rng)}, ur (rng), un (rng), ua (rng));
    const pcl::dss::test::HalfPlanes hp = pcl::dss::test::halfPlanesOf (p), hq = pcl::dss::test::halfPlanesOf (q);
    const double ref = pcl::dss::test::sampledIntersectionArea ({&hp, &hq}, -1.5, 1.5, -1.5, 1.5, 1000);
    // 1e6 samples over a 3 x 3 square: a cell is 9e-6
    EXPECT_NEAR (convexIntersectionArea (p, q), ref, 1e-3) << t;
    max_err = std::max (max_err, std::abs (convexIntersectionArea (p, q) - ref));
    EXPECT_NEAR (convexIntersectionArea (p, q), convexIntersectionArea (q, p), 1e-12);
  }
  std::cout << "[ area ] max |clipped - brute force| over 300 polygon pairs: " << max_err << std::endl;
}

TEST (ConvexIntersectionArea, OrientationDegenerateAndInvalid)
{
  const std::vector<Eigen::Vector2d> sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<Eigen::Vector2d> cw (sq.rbegin (), sq.rend ());
  const std::vector<Eigen::Vector2d> shifted = {{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}};
  EXPECT_NEAR (convexIntersectionArea (sq, sq), 1.0, 1e-12);
  EXPECT_NEAR (convexIntersectionArea (sq, shifted), 0.25, 1e-12);
  EXPECT_NEAR (convexIntersectionArea (cw, shifted), 0.25, 1e-12); // clockwise input is accepted
  EXPECT_NEAR (convexIntersectionArea (shifted, cw), 0.25, 1e-12);
  EXPECT_EQ (convexIntersectionArea (sq, {{0, 0}, {1, 1}}), 0.0); // fewer than 3 vertices
  EXPECT_EQ (convexIntersectionArea ({}, sq), 0.0);
  const std::vector<Eigen::Vector2d> far = {{5, 5}, {6, 5}, {6, 6}, {5, 6}};
  EXPECT_EQ (convexIntersectionArea (sq, far), 0.0);
  const std::vector<Eigen::Vector2d> dart = {{0, 0}, {2, 1}, {0, 2}, {1, 1}}; // not convex
  EXPECT_THROW (convexIntersectionArea (dart, sq), InvalidInput);
  EXPECT_THROW (convexIntersectionArea (sq, {{0, 0}, {1, 0}, {0, std::nan ("")}}), InvalidInput);
}
