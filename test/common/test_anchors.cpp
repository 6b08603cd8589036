/*
 * pcl_dss: tests of pcl/dss/common/anchors.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>

#include "common_test_utils.h"
#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {
constexpr float kHalfPi = 1.57079632679f;
}

// The anchor list of DESIGN.md, in its order (level 1 first); the 90-degree twin of a non-square footprint swaps
// w and d and follows its original.
TEST (AnchorSet, PaperTypes)
{
  const auto t = paperAnchorTypes ();
  ASSERT_EQ (t.size (), 19u);
  const float expect[19][3] = {{0.5f, 0.5f, 0.2f},   {0.3f, 0.3f, 0.5f},   {0.6f, 0.2f, 0.4f},  {0.2f, 0.6f, 0.4f},
                               {0.55f, 0.55f, 0.65f}, {1.25f, 1.25f, 0.75f}, {2.0f, 2.0f, 0.95f}, {0.6f, 0.6f, 1.0f},
                               {0.95f, 0.95f, 0.9f},  {1.6f, 0.8f, 0.75f},  {0.8f, 1.6f, 0.75f}, {1.2f, 0.5f, 0.8f},
                               {0.5f, 1.2f, 0.8f},    {2.0f, 1.5f, 1.0f},   {1.5f, 2.0f, 1.0f},  {0.7f, 0.3f, 1.1f},
                               {0.3f, 0.7f, 1.1f},    {0.5f, 0.25f, 0.7f},  {0.25f, 0.5f, 0.7f}};
  for (int i = 0; i < 19; ++i) {
    EXPECT_EQ (t[i].level, i < 4 ? 1 : 2) << i;
    for (int a = 0; a < 3; ++a)
      EXPECT_FLOAT_EQ (t[i].size[a], expect[i][a]) << "type " << i << " axis " << a;
  }
  // every non-square type has its twin right after it
  for (int i = 0; i < 19; ++i)
    if (t[i].size.x () != t[i].size.y () && (i == 0 || t[i - 1].size.x () != t[i].size.y ())) {
      ASSERT_LT (i + 1, 19);
      EXPECT_EQ (t[i + 1].size, Eigen::Vector3f (t[i].size.y (), t[i].size.x (), t[i].size.z ()));
    }
  const AnchorSet s;
  EXPECT_EQ (s.numTypes (), 19);
  EXPECT_EQ (s.typesOfLevel (1), std::vector<int> ({0, 1, 2, 3}));
  EXPECT_EQ (s.typesOfLevel (2).size (), 15u);
  EXPECT_EQ (s.typesOfLevel (2).front (), 4);
  EXPECT_TRUE (s.typesOfLevel (3).empty ());
}

TEST (AnchorSet, Grid)
{
  const AnchorSet s;
  EXPECT_EQ (s.positions (), Eigen::Vector3i (53, 53, 26));
  EXPECT_EQ (s.numAnchors (), 1387646u);
  EXPECT_EQ (s.numAnchors (), 19u * 53u * 53u * 26u);
  EXPECT_FLOAT_EQ (s.stride (), 0.1f);
  EXPECT_TRUE (s.center (0, 0, 0).isApprox (Eigen::Vector3f (-2.6f, 0.4f, -1.5f)));
  // the last centre is the far corner of the scene volume of DESIGN.md (x to 2.6, y to 5.6, z to 1.0)
  EXPECT_TRUE (s.center (52, 52, 25).isApprox (Eigen::Vector3f (2.6f, 5.6f, 1.0f), 1e-5f));
  // index layout ((type * nx + ix) * ny + iy) * nz + iz, and box(index) == box(type, ix, iy, iz)
  std::mt19937 rng (pcl::dss::test::testSeed (31));
  std::uniform_int_distribution<int> ut (0, 18), ux (0, 52), uz (0, 25);
  for (int k = 0; k < 200; ++k) {
    const int t = ut (rng), x = ux (rng), y = ux (rng), z = uz (rng);
    const std::size_t idx = s.index (t, x, y, z);
    EXPECT_EQ (idx, ((static_cast<std::size_t> (t) * 53 + x) * 53 + y) * 26 + z);
    const OrientedBox3D a = s.box (idx, 0.4f), b = s.box (t, x, y, z, 0.4f);
    EXPECT_EQ (a.centroid, b.centroid);
    EXPECT_EQ (a.half_size, b.half_size);
    EXPECT_EQ (a.basis, b.basis);
    EXPECT_EQ (b.half_size, 0.5f * s.types ()[t].size);
  }
  EXPECT_EQ (s.index (18, 52, 52, 25), s.numAnchors () - 1);
}

TEST (AnchorSet, RoomYawRotation)
{
  const AnchorSet s;
  std::mt19937 rng (pcl::dss::test::testSeed (32));
  std::uniform_real_distribution<float> uyaw (-3.f, 3.f);
  std::uniform_int_distribution<int> ut (0, 18), ux (0, 52), uz (0, 25);
  for (int k = 0; k < 100; ++k) {
    const float yaw = uyaw (rng);
    const int t = ut (rng), x = ux (rng), y = ux (rng), z = uz (rng);
    const OrientedBox3D room = s.box (t, x, y, z, 0.f), up = s.box (t, x, y, z, yaw);
    // the room-frame anchor is axis-aligned at the grid centre
    EXPECT_TRUE (room.basis.isIdentity ());
    EXPECT_EQ (room.centroid, s.center (x, y, z));
    // the upright-frame anchor is the room-frame anchor rotated about z by the room yaw
    const Eigen::Affine3f r (Eigen::AngleAxisf (yaw, Eigen::Vector3f::UnitZ ()));
    const OrientedBox3D expect = room.transformed (r);
    EXPECT_TRUE (up.centroid.isApprox (expect.centroid, 1e-5f));
    EXPECT_TRUE (up.basis.isApprox (expect.basis, 1e-5f));
    EXPECT_NEAR (std::remainder (up.yaw () - yaw, 2.f * static_cast<float> (M_PI)), 0.f, 1e-5f);
    EXPECT_TRUE (up.isGravityAligned ());
    EXPECT_TRUE (yawRotation (yaw).isApprox (r.rotation (), 1e-6f));
    EXPECT_NEAR (iou3d (up, expect), 1.f, 1e-4f);
  }
}

TEST (AnchorSet, EncodeDecodeRoundTrip)
{
  const AnchorSet s;
  std::mt19937 rng (pcl::dss::test::testSeed (33));
  std::uniform_real_distribution<float> uo (-1.f, 1.f), uyaw (-3.f, 3.f);
  std::uniform_int_distribution<int> ut (0, 18), ux (0, 52), uz (0, 25), uq (0, 3);
  for (int k = 0; k < 500; ++k) {
    const float room_yaw = uyaw (rng);
    const OrientedBox3D anchor = s.box (ut (rng), ux (rng), ux (rng), uz (rng), room_yaw);
    // offsets -> box -> offsets
    Eigen::Matrix<float, 6, 1> o;
    for (int i = 0; i < 6; ++i)
      o[i] = uo (rng);
    const OrientedBox3D d = AnchorSet::decode (anchor, o);
    EXPECT_TRUE (AnchorSet::encode (anchor, d).isApprox (o, 1e-4f)) << k;
    // a random ground truth in the room's axes (turned by a multiple of 90 degrees): box -> offsets -> box
    OrientedBox3D gt = pcl::dss::test::randomBox (rng, 2.f, 1.f, 0.05f, 1.f);
    gt = OrientedBox3D::fromYaw (gt.centroid, room_yaw + uq (rng) * kHalfPi, gt.half_size);
    const OrientedBox3D back = AnchorSet::decode (anchor, AnchorSet::encode (anchor, gt));
    EXPECT_TRUE (back.centroid.isApprox (gt.centroid, 1e-4f)) << k;
    EXPECT_NEAR (back.volume (), gt.volume (), 1e-4f * gt.volume ());
    EXPECT_NEAR (iou3d (back, gt), 1.f, 1e-3f) << k;
    // the definition: centre offset over the anchor's half size in its axes, log of the half-size ratio
    const Eigen::Matrix<float, 6, 1> e = AnchorSet::encode (anchor, anchor);
    EXPECT_LT (e.norm (), 1e-6f);
  }
  // explicit example: anchor at the origin, half sizes (0.5, 0.25, 1); gt shifted by (0.25, -0.25, 0.5), twice as big
  const OrientedBox3D a = OrientedBox3D::fromYaw ({0, 0, 0}, 0.f, {0.5f, 0.25f, 1.f});
  const OrientedBox3D g = OrientedBox3D::fromYaw ({0.25f, -0.25f, 0.5f}, 0.f, {1.f, 0.5f, 2.f});
  const Eigen::Matrix<float, 6, 1> e = AnchorSet::encode (a, g);
  EXPECT_NEAR (e[0], 0.5f, 1e-6f);
  EXPECT_NEAR (e[1], -1.f, 1e-6f);
  EXPECT_NEAR (e[2], 0.5f, 1e-6f);
  for (int i = 3; i < 6; ++i)
    EXPECT_NEAR (e[i], std::log (2.f), 1e-6f);
}

TEST (AnchorSet, InvalidInput)
{
  const AnchorSet s;
  EXPECT_THROW (s.box (19, 0, 0, 0), InvalidInput);
  EXPECT_THROW (s.box (-1, 0, 0, 0), InvalidInput);
  EXPECT_THROW (s.box (0, 53, 0, 0), InvalidInput);
  EXPECT_THROW (s.box (0, 0, 0, 26), InvalidInput);
  EXPECT_THROW (s.box (s.numAnchors ()), InvalidInput);
  EXPECT_THROW (s.box (0, 0, 0, 0, std::numeric_limits<float>::infinity ()), InvalidInput);
  EXPECT_THROW (AnchorSet ({}, Eigen::Vector3f::Zero (), 0.1f, Eigen::Vector3i (2, 2, 2)), InvalidInput);
  EXPECT_THROW (AnchorSet ({{Eigen::Vector3f (1, 1, 0), 1}}, Eigen::Vector3f::Zero (), 0.1f, Eigen::Vector3i (2, 2, 2)),
                InvalidInput);
  EXPECT_THROW (AnchorSet ({{Eigen::Vector3f (1, 1, 1), 3}}, Eigen::Vector3f::Zero (), 0.1f, Eigen::Vector3i (2, 2, 2)),
                InvalidInput);
  EXPECT_THROW (AnchorSet ({{Eigen::Vector3f (1, 1, 1), 1}}, Eigen::Vector3f::Zero (), 0.f, Eigen::Vector3i (2, 2, 2)),
                InvalidInput);
  EXPECT_THROW (AnchorSet ({{Eigen::Vector3f (1, 1, 1), 1}}, Eigen::Vector3f::Zero (), 0.1f, Eigen::Vector3i (2, 0, 2)),
                InvalidInput);
  EXPECT_THROW (AnchorSet ({{Eigen::Vector3f (1, 1, 1), 1}}, Eigen::Vector3f::Zero (), 0.1f,
                           Eigen::Vector3i (100000, 100000, 100000)),
                InvalidInput);
  // a custom set works like the paper's
  const AnchorSet c ({{Eigen::Vector3f (1, 2, 3), 2}}, Eigen::Vector3f (1, 1, 1), 0.5f, Eigen::Vector3i (2, 3, 4));
  EXPECT_EQ (c.numAnchors (), 24u);
  EXPECT_TRUE (c.box (23).centroid.isApprox (Eigen::Vector3f (1.5f, 2.f, 2.5f)));
  const OrientedBox3D a = s.box (0, 0, 0, 0);
  OrientedBox3D flat = a;
  flat.half_size.z () = 0.f;
  EXPECT_THROW (AnchorSet::encode (a, flat), InvalidInput);
  EXPECT_THROW (AnchorSet::encode (flat, a), InvalidInput);
  Eigen::Matrix<float, 6, 1> o = Eigen::Matrix<float, 6, 1>::Zero ();
  o[4] = 200.f; // exp overflows
  EXPECT_THROW (AnchorSet::decode (a, o), InvalidInput);
  o[4] = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (AnchorSet::decode (a, o), InvalidInput);
}
