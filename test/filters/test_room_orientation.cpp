/*
 * pcl_dss: tests of pcl/dss/filters/room_orientation.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/filters/room_orientation.h>

#include "room_scene.h"

#include <dss_test_utils.h>

#include <pcl/common/io.h>
#include <pcl/features/normal_3d.h>
#include <pcl/search/kdtree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace pcl::dss;
using pcl::dss::test::randomRoom;
using pcl::dss::test::RoomSpec;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

} // namespace

TEST (RoomOrientation, YawAndFloorOfRandomRooms)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 20);
  int floors_found = 0;
  for (unsigned k = 0; k < 12; ++k) {
    const RoomSpec s = randomRoom (rng, 500 + k, 3.f);
    CameraModel cam;
    const auto depth = pcl::dss::test::renderRoom (s, cam);
    const auto up = pcl::dss::test::depthToCloud<pcl::PointXYZRGB> (depth, cam, PointFrame::UPRIGHT);
    RoomOrientation<pcl::PointXYZRGB> ro;
    ro.setInputCloud (up);
    RoomLayout L;
    ro.compute (L);
    ASSERT_TRUE (L.yaw_valid) << "room " << k;
    EXPECT_LT (yawDifferenceMod90 (L.yaw, s.yaw) / kDeg, 1.0) << "room " << k << " yaw " << s.yaw;
    // ground truth: the share of the valid pixels that see the floor (a low camera looking over the table sees
    // little of it). A floor plane that is claimed must be right; a well visible floor must be found.
    std::size_t valid = 0, floor_px = 0;
    for (const auto& p : *up)
      if (std::isfinite (p.z)) {
        ++valid;
        floor_px += std::abs (p.z + s.camera_height) < 0.05f;
      }
    const double floor_share = static_cast<double> (floor_px) / static_cast<double> (valid);
    if (floor_share > 0.05) {
      EXPECT_TRUE (L.floor_from_plane) << "room " << k << ": floor share " << floor_share;
    }
    if (L.floor_from_plane) {
      EXPECT_NEAR (L.floor_height, -s.camera_height, 0.02f) << "room " << k << ": floor share " << floor_share;
    } else {
      // flagged: the percentile fallback lies at or above the lowest surface seen, never far below the floor
      EXPECT_GT (L.floor_height, -s.camera_height - 0.05f) << "room " << k;
    }
    floors_found += L.floor_from_plane;
    EXPECT_FLOAT_EQ (ro.getYaw (), L.yaw);
    EXPECT_FLOAT_EQ (ro.getFloorHeight (), L.floor_height);
    EXPECT_GE (L.yaw, -static_cast<float> (3.14159265 / 4));
    EXPECT_LT (L.yaw, static_cast<float> (3.14159265 / 4));
  }
  EXPECT_GE (floors_found, 6); // most of these rooms show their floor
}

TEST (RoomOrientation, IndicesAreHonoured)
{
  // the indexed points only: the layout of the extracted subset, and not that of the whole cloud
  std::mt19937 rng (pcl::dss::test::testSeed () + 21);
  const RoomSpec s = randomRoom (rng, 520, 3.f);
  CameraModel cam;
  const auto depth = pcl::dss::test::renderRoom (s, cam);
  const auto up = pcl::dss::test::depthToCloud<pcl::PointXYZRGB> (depth, cam, PointFrame::UPRIGHT);
  auto idx = pcl::make_shared<pcl::Indices> ();
  for (std::size_t i = 0; i < up->size (); ++i)
    if (i % up->width < up->width / 2) // the left half of the image
      idx->push_back (static_cast<int> (i));
  RoomOrientation<pcl::PointXYZRGB> ro;
  ro.setInputCloud (up);
  ro.setIndices (idx);
  RoomLayout with_indices;
  ro.compute (with_indices);
  auto subset = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  pcl::copyPointCloud (*up, *idx, *subset);
  RoomOrientation<pcl::PointXYZRGB> ro_subset;
  ro_subset.setInputCloud (subset);
  RoomLayout on_subset;
  ro_subset.compute (on_subset);
  EXPECT_EQ (with_indices.num_points, on_subset.num_points);
  EXPECT_EQ (with_indices.num_normals, on_subset.num_normals);
  EXPECT_EQ (with_indices.yaw, on_subset.yaw);
  EXPECT_EQ (with_indices.floor_height, on_subset.floor_height);
  EXPECT_EQ (with_indices.floor_inliers, on_subset.floor_inliers);
  // the valid points seen are the indexed ones (the whole organised cloud would be block-sampled instead)
  int finite = 0;
  for (const auto& p : *subset)
    finite += std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z);
  EXPECT_EQ (with_indices.num_points, finite);
  EXPECT_GT (finite, 1000);
}

TEST (RoomOrientation, GivenNormalsAndUnorganisedCloud)
{
  RoomSpec s;
  s.yaw = -0.6f;
  s.pitch_deg = 20.f;
  CameraModel cam;
  const auto depth = pcl::dss::test::renderRoom (s, cam);
  const auto org = pcl::dss::test::depthToCloud<pcl::PointXYZ> (depth, cam, PointFrame::UPRIGHT);
  auto flat = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (std::size_t i = 0; i < org->size (); i += 3)
    if (std::isfinite ((*org)[i].x))
      flat->push_back ((*org)[i]);
  // normals from PCL's own kd-tree normal estimation (an independent route)
  auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>> ();
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud (flat);
  ne.setSearchMethod (pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>> ());
  ne.setKSearch (20);
  ne.compute (*normals);
  RoomOrientation<pcl::PointXYZ> ro;
  ro.setInputCloud (flat);
  ro.setInputNormals (normals);
  RoomLayout a;
  ro.compute (a);
  EXPECT_LT (yawDifferenceMod90 (a.yaw, s.yaw) / kDeg, 1.0);
  EXPECT_NEAR (a.floor_height, -s.camera_height, 0.02f);
  // computing normals itself (voxel grid + normal estimation) agrees
  ro.setInputNormals (nullptr);
  RoomLayout b;
  ro.compute (b);
  EXPECT_LT (yawDifferenceMod90 (b.yaw, s.yaw) / kDeg, 1.0);
  EXPECT_NEAR (b.floor_height, -s.camera_height, 0.02f);
  // mismatched normals are an error
  auto wrong = pcl::make_shared<pcl::PointCloud<pcl::Normal>> ();
  wrong->resize (10);
  ro.setInputNormals (wrong);
  EXPECT_THROW (ro.compute (b), InvalidInput);
}

TEST (RoomOrientation, NoFloorFallsBackToAFlaggedPercentile)
{
  RoomSpec s;
  s.floor = false;
  s.table = false;
  s.pitch_deg = 5.f;
  CameraModel cam;
  const auto depth = pcl::dss::test::renderRoom (s, cam);
  const auto up = pcl::dss::test::depthToCloud<pcl::PointXYZ> (depth, cam, PointFrame::UPRIGHT);
  RoomOrientation<pcl::PointXYZ> ro;
  ro.setInputCloud (up);
  RoomLayout L;
  ro.compute (L);
  EXPECT_FALSE (L.floor_from_plane);
  EXPECT_FALSE (ro.isFloorFromPlane ());
  // brute force over the full cloud: the fallback is the 1% quantile of z of the block-median sample the
  // estimator sees, which lies between the 0.2% and 3% quantiles of all valid z
  std::vector<float> z;
  for (const auto& p : *up)
    if (std::isfinite (p.x))
      z.push_back (p.z);
  std::sort (z.begin (), z.end ());
  const auto q = [&] (double f) { return z[static_cast<std::size_t> (f * static_cast<double> (z.size () - 1))]; };
  EXPECT_GE (L.floor_height, q (0.002));
  EXPECT_LE (L.floor_height, q (0.03));
  EXPECT_TRUE (L.yaw_valid);
  EXPECT_LT (yawDifferenceMod90 (L.yaw, s.yaw) / kDeg, 1.0);
}

TEST (RoomOrientation, TableTopOverAHiddenFloorIsNoFloor)
{
  // no floor plane: the table top is the lowest horizontal surface, and the walls go on below it
  RoomSpec s;
  s.floor = false;
  s.table = true;
  s.pitch_deg = 25.f;
  CameraModel cam;
  const auto depth = pcl::dss::test::renderRoom (s, cam);
  const auto up = pcl::dss::test::depthToCloud<pcl::PointXYZ> (depth, cam, PointFrame::UPRIGHT);
  std::size_t table_px = 0, below_px = 0;
  for (const auto& p : *up)
    if (std::isfinite (p.z)) {
      table_px += std::abs (p.z - (-s.camera_height + 0.75f)) < 0.02f;
      below_px += p.z < -s.camera_height + 0.6f;
    }
  ASSERT_GT (table_px, 1000u); // the table top is well visible ...
  ASSERT_GT (below_px, 1000u); // ... and so is a lot of wall below it
  RoomOrientation<pcl::PointXYZ> ro;
  ro.setInputCloud (up);
  RoomLayout L;
  ro.compute (L);
  EXPECT_FALSE (L.floor_from_plane) << "floor at " << L.floor_height;
  EXPECT_GT (L.floor_points_below, 30);
  EXPECT_LT (L.floor_height, -s.camera_height + 0.6f); // the flagged percentile lies below the table
}

TEST (RoomOrientation, DegenerateInput)
{
  RoomOrientation<pcl::PointXYZ> ro;
  RoomLayout L;
  EXPECT_THROW (ro.compute (L), InvalidInput); // no input
  auto few = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (int i = 0; i < 50; ++i)
    few->push_back (pcl::PointXYZ (0.f, 1.f + i, -1.f));
  ro.setInputCloud (few);
  EXPECT_THROW (ro.compute (L), InvalidInput);
  auto nan = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (40, 30, pcl::PointXYZ (NAN, NAN, NAN));
  ro.setInputCloud (nan);
  EXPECT_THROW (ro.compute (L), InvalidInput);
  // a blob: no walls -> yaw flagged invalid (0), floor flagged as a percentile
  std::mt19937 rng (5);
  std::normal_distribution<float> g (0.f, 1.f);
  auto blob = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (int i = 0; i < 20000; ++i)
    blob->push_back (pcl::PointXYZ (g (rng), 3.f + g (rng), g (rng)));
  ro.setInputCloud (blob);
  ro.compute (L);
  EXPECT_FALSE (L.floor_from_plane);
  if (!L.yaw_valid) {
    EXPECT_EQ (L.yaw, 0.f);
  }
  EXPECT_LT (L.yaw_confidence, 0.5f);
}
