/*
 * pcl_dss: tests of pcl/dss/common/anchor_occupancy.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchor_occupancy.h>
#include <pcl/dss/common/error.h>

#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {

/** Five of the paper's types (both levels, a 90-degree twin pair) on a small grid: brute force stays cheap. */
AnchorSet
smallSet ()
{
  const auto p = paperAnchorTypes ();
  return AnchorSet ({p[0], p[2], p[3], p[4], p[13]}, Eigen::Vector3f (-0.6f, 0.8f, -0.4f), 0.1f,
                    Eigen::Vector3i (12, 10, 7));
}

/** Room-frame points that keep at least 2 mm from every counted-region end of the paper's anchors: those ends lie
 * on multiples of 1.25 cm from the grid's first centre, the points at (k + 0.5) * 1.25 cm +- 4 mm. Rotating them
 * to the upright frame and back then cannot move one across an end. Blobs make some anchors dense, most empty. */
std::vector<Eigen::Vector3f>
latticeCloud (std::mt19937& rng, const AnchorSet& s, int n, float room_yaw)
{
  const Eigen::Vector3f lo = s.firstCenter () - Eigen::Vector3f::Constant (0.8f);
  const Eigen::Vector3f span
      = s.stride () * (s.positions () - Eigen::Vector3i::Ones ()).cast<float> () + Eigen::Vector3f::Constant (1.6f);
  std::uniform_real_distribution<float> u01 (0.f, 1.f), jit (-0.004f, 0.004f);
  std::normal_distribution<float> blob (0.f, 0.12f);
  std::vector<Eigen::Vector3f> centres;
  for (int b = 0; b < 6; ++b)
    centres.push_back (lo + span.cwiseProduct (Eigen::Vector3f (u01 (rng), u01 (rng), u01 (rng))));
  const Eigen::Matrix3f r = yawRotation (room_yaw);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f p
        = (i % 4 == 0)
              ? Eigen::Vector3f (lo + span.cwiseProduct (Eigen::Vector3f (u01 (rng), u01 (rng), u01 (rng))))
              : Eigen::Vector3f (centres[i % centres.size ()] + Eigen::Vector3f (blob (rng), blob (rng), blob (rng)));
    for (int a = 0; a < 3; ++a) {
      const float k = std::floor ((p[a] - s.firstCenter ()[a]) / 0.0125f);
      p[a] = s.firstCenter ()[a] + 0.0125f * (k + 0.5f) + jit (rng);
    }
    pts.push_back (r * p);
  }
  return pts;
}

/** Brute force: points of \a room_pts in [c - f h, c + f h) per axis, the bounds computed from the anchor's
 * centre and size. */
std::uint32_t
bruteCount (const AnchorSet& s, int t, int ix, int iy, int iz, const std::vector<Eigen::Vector3f>& room_pts,
            float f = 0.5f)
{
  const Eigen::Vector3f c = s.center (ix, iy, iz), q = f * 0.5f * s.types ()[t].size;
  std::uint32_t n = 0;
  for (const auto& p : room_pts)
    n += (p.array () >= (c - q).array ()).all () && (p.array () < (c + q).array ()).all ();
  return n;
}

} // namespace

TEST (PointsInRoomFrame, RotatesAndDropsNonFinite)
{
  const float yaw = 0.7f;
  const float xyz[] = {1.f, 2.f, 3.f, 9.f, NAN, 0.f, 0.f, 9.f, -1.f, 0.5f, -2.f, 9.f};
  const auto r = pointsInRoomFrame (xyz, 3, 4, yaw); // PointXYZ-like stride of 4 floats
  ASSERT_EQ (r.size (), 2u);
  const Eigen::Vector3f p (1.f, 2.f, 3.f);
  // rotating the room-frame point by the room yaw gives the upright point back
  EXPECT_TRUE ((yawRotation (yaw) * r[0]).isApprox (p, 1e-6f));
  EXPECT_NEAR (r[0].norm (), p.norm (), 1e-5f);
  EXPECT_NEAR (r[0].x (), std::cos (yaw) * 1.f + std::sin (yaw) * 2.f, 1e-6f);
  EXPECT_TRUE ((yawRotation (yaw) * r[1]).isApprox (Eigen::Vector3f (-1.f, 0.5f, -2.f), 1e-6f));
  EXPECT_THROW (pointsInRoomFrame (xyz, 3, 2, yaw), InvalidInput);
  EXPECT_THROW (pointsInRoomFrame (nullptr, 3, 3, yaw), InvalidInput);
  EXPECT_THROW (pointsInRoomFrame (xyz, 1, 3, NAN), InvalidInput);
  EXPECT_TRUE (pointsInRoomFrame (nullptr, 0, 3, yaw).empty ());
}

// Counts from the table equal a point-by-point test against the table's own interval ends, for uniformly random
// points (no lattice): the rectilinear cells make the count exact, including points on the ends.
TEST (AnchorCountTable, EqualsBruteForceOnItsOwnBounds)
{
  const AnchorSet s = smallSet ();
  std::mt19937 rng (pcl::dss::test::testSeed (7));
  std::uniform_real_distribution<float> ux (-1.6f, 1.6f), uy (0.f, 2.6f), uz (-1.2f, 0.9f);
  std::vector<Eigen::Vector3f> pts (4000);
  for (auto& p : pts)
    p = Eigen::Vector3f (ux (rng), uy (rng), uz (rng));
  for (int t = 0; t < s.numTypes (); ++t) {
    AnchorCountTable table (s, t);
    // a few points exactly on interval ends: on a lower end counted, on an upper end not
    std::vector<Eigen::Vector3f> with_ends = pts;
    with_ends.emplace_back (table.lower (0, 3), table.lower (1, 4), table.lower (2, 2));
    with_ends.emplace_back (table.upper (0, 3), table.lower (1, 4), table.lower (2, 2));
    table.build (with_ends);
    for (int ix = 0; ix < s.positions ().x (); ++ix)
      for (int iy = 0; iy < s.positions ().y (); ++iy)
        for (int iz = 0; iz < s.positions ().z (); ++iz) {
          std::uint32_t n = 0;
          for (const auto& p : with_ends) {
            bool in = true;
            for (int a = 0; a < 3; ++a) {
              const int i = a == 0 ? ix : (a == 1 ? iy : iz);
              in = in && p[a] >= table.lower (a, i) && p[a] < table.upper (a, i);
            }
            n += in;
          }
          ASSERT_EQ (table.count (ix, iy, iz), n) << "type " << t << " at " << ix << " " << iy << " " << iz;
        }
    // the ends are the central half of each extent around the anchor centre
    const Eigen::Vector3f c = s.center (3, 4, 2), h = 0.5f * s.types ()[t].size;
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR (table.lower (a, a == 0 ? 3 : (a == 1 ? 4 : 2)), c[a] - 0.5f * h[a], 1e-6f);
      EXPECT_NEAR (table.upper (a, a == 0 ? 3 : (a == 1 ? 4 : 2)), c[a] + 0.5f * h[a], 1e-6f);
    }
    EXPECT_NEAR (table.countedVolume (), s.types ()[t].size.cast<double> ().prod () / 8.0, 1e-9);
  }
  EXPECT_THROW (AnchorCountTable (s, 5), InvalidInput);
  EXPECT_THROW (AnchorCountTable (s, -1), InvalidInput);
  EXPECT_THROW (AnchorCountTable (s, 0, 0.f), InvalidInput);
  EXPECT_THROW (AnchorCountTable (s, 0, 1.5f), InvalidInput);
}

// Every anchor's count equals a brute-force count over the room-frame points (independent bounds from the
// anchor's centre and size), with the room turned, for several fractions.
TEST (CountPointsInAnchors, EqualsBruteForceWithRoomYaw)
{
  const AnchorSet s = smallSet ();
  std::mt19937 rng (pcl::dss::test::testSeed (11));
  for (float yaw : {0.f, 0.43f, -2.1f}) {
    const auto upright = latticeCloud (rng, s, 3000, yaw);
    std::vector<Eigen::Vector3f> room;
    const Eigen::Matrix3f rt = yawRotation (yaw).transpose ();
    for (const auto& p : upright)
      room.push_back (rt * p);
    for (float f : {0.5f, 1.f}) {
      EmptyAnchorOptions o;
      o.counted_fraction = f;
      const auto counts = countPointsInAnchors (s, upright, yaw, o);
      ASSERT_EQ (counts.size (), s.numAnchors ());
      EmptyAnchorOptions one = o;
      one.threads = 1;
      EXPECT_EQ (countPointsInAnchors (s, upright, yaw, one), counts);
      std::size_t nonzero = 0;
      for (int t = 0; t < s.numTypes (); ++t)
        for (int ix = 0; ix < s.positions ().x (); ++ix)
          for (int iy = 0; iy < s.positions ().y (); ++iy)
            for (int iz = 0; iz < s.positions ().z (); ++iz) {
              const std::uint32_t c = counts[s.index (t, ix, iy, iz)];
              ASSERT_EQ (c, bruteCount (s, t, ix, iy, iz, room, f))
                  << "yaw " << yaw << " fraction " << f << " type " << t << " at " << ix << " " << iy << " " << iz;
              nonzero += c > 0;
            }
      EXPECT_GT (nonzero, s.numAnchors () / 10); // the test is not vacuous
    }
  }
}

// The empty mask equals brute force (count < 5000 / m^3 of the counted central half) and the share removed is
// the share of zeros; both kinds occur.
TEST (FindEmptyAnchors, MaskEqualsBruteForce)
{
  const AnchorSet s = smallSet ();
  std::mt19937 rng (pcl::dss::test::testSeed (13));
  const float yaw = 1.1f;
  const auto upright = latticeCloud (rng, s, 60000, yaw);
  std::vector<Eigen::Vector3f> room;
  for (const auto& p : upright)
    room.push_back (yawRotation (yaw).transpose () * p);
  const EmptyAnchors e = findEmptyAnchors (s, upright, yaw);
  ASSERT_EQ (e.non_empty.size (), s.numAnchors ());
  std::size_t kept = 0;
  for (int t = 0; t < s.numTypes (); ++t) {
    const Eigen::Vector3f sz = s.types ()[t].size;
    const double need = 5000.0 * (0.5 * sz.x ()) * (0.5 * sz.y ()) * (0.5 * sz.z ());
    for (int ix = 0; ix < s.positions ().x (); ++ix)
      for (int iy = 0; iy < s.positions ().y (); ++iy)
        for (int iz = 0; iz < s.positions ().z (); ++iz) {
          const bool full = bruteCount (s, t, ix, iy, iz, room) >= need;
          ASSERT_EQ (e.non_empty[s.index (t, ix, iy, iz)], full ? 1 : 0) << "type " << t;
          kept += full;
        }
  }
  EXPECT_EQ (e.num_non_empty, kept);
  EXPECT_DOUBLE_EQ (e.removed_share, 1.0 - static_cast<double> (kept) / s.numAnchors ());
  EXPECT_GT (e.removed_share, 0.05);
  EXPECT_LT (e.removed_share, 0.95);
  // no points: everything removed; a zero density keeps everything
  EXPECT_DOUBLE_EQ (findEmptyAnchors (s, {}, yaw).removed_share, 1.0);
  EmptyAnchorOptions keep_all;
  keep_all.min_density = 0.0;
  EXPECT_DOUBLE_EQ (findEmptyAnchors (s, {}, yaw, keep_all).removed_share, 0.0);
  EmptyAnchorOptions bad;
  bad.min_density = -1.0;
  EXPECT_THROW (findEmptyAnchors (s, upright, yaw, bad), InvalidInput);
  bad = EmptyAnchorOptions ();
  bad.counted_fraction = 0.f;
  EXPECT_THROW (findEmptyAnchors (s, upright, yaw, bad), InvalidInput);
}

// The paper's full grid (19 types, 53 x 53 x 26): counts of sampled anchors equal brute force, non-finite points
// are ignored.
TEST (CountPointsInAnchors, PaperGridSampled)
{
  const AnchorSet s;
  std::mt19937 rng (pcl::dss::test::testSeed (17));
  const float yaw = -0.35f;
  auto upright = latticeCloud (rng, s, 30000, yaw);
  std::vector<Eigen::Vector3f> room;
  for (const auto& p : upright)
    room.push_back (yawRotation (yaw).transpose () * p);
  upright.emplace_back (NAN, 1.f, 0.f);
  upright.emplace_back (std::numeric_limits<float>::infinity (), 1.f, 0.f);
  const auto counts = countPointsInAnchors (s, upright, yaw);
  ASSERT_EQ (counts.size (), 1387646u);
  std::uniform_int_distribution<int> ut (0, 18), ux (0, 52), uz (0, 25);
  int nonzero = 0;
  for (int k = 0; k < 1500; ++k) {
    const int t = ut (rng), x = ux (rng), y = ux (rng), z = uz (rng);
    ASSERT_EQ (counts[s.index (t, x, y, z)], bruteCount (s, t, x, y, z, room)) << t << " " << x << " " << y << " " << z;
    nonzero += counts[s.index (t, x, y, z)] > 0;
  }
  EXPECT_GT (nonzero, 20);
}
