/*
 * pcl_dss: tests of pcl/dss/filters/upright_sample.h: the sample GravityAlignment keeps and RoomOrientation takes.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/impl/sampling.hpp>
#include <pcl/dss/filters/room_orientation.h>
#include <pcl/dss/filters/upright_sample.h>

#include "room_scene.h"

#include <dss_test_utils.h>

#include <pcl/common/point_tests.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/search/kdtree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace pcl::dss;
using pcl::dss::test::randomRoom;
using pcl::dss::test::RoomSpec;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

/** A camera-frame cloud of a random room, its camera (true Rtilt) and its spec. */
struct Room
{
  RoomSpec spec;
  CameraModel camera;
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud;
};

Room
makeRoom (std::mt19937& rng, unsigned seed)
{
  Room r;
  r.spec = randomRoom (rng, seed, 0.78f);
  const auto depth = pcl::dss::test::renderRoom (r.spec, r.camera);
  r.cloud = pcl::dss::test::depthToCloud<pcl::PointXYZRGB> (depth, r.camera);
  return r;
}
} // namespace

TEST (UprightSample, IsTheEstimatesSampleInItsUprightFrame)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 40);
  for (unsigned k = 0; k < 6; ++k) {
    const Room room = makeRoom (rng, 700 + k);
    GravityAlignment<pcl::PointXYZRGB> ga;
    ga.setInputCloud (room.cloud);
    pcl::PointCloud<pcl::PointXYZRGB> up;
    ga.filter (up);
    ASSERT_EQ (ga.getStatus (), GravityStatus::FLOOR) << ga.getEstimate ().message;
    const UprightSample::ConstPtr s = ga.getUprightSample ();
    ASSERT_TRUE (s && s->cloud && s->points && s->normals);

    // the cloud: the block-median sample of the camera cloud, rotated (float64) by the filter's rotation
    pcl::PointCloud<pcl::PointXYZ> cam_sample;
    detail::blockMedianSample (*room.cloud, detail::sampleStride (room.cloud->width, ga.getParams ().target_width),
                               ga.getParams ().max_range, cam_sample);
    ASSERT_EQ (s->cloud->width, cam_sample.width);
    ASSERT_EQ (s->cloud->height, cam_sample.height);
    const Eigen::Matrix3d R = ga.getCameraToUpright ().cast<double> ();
    double max_err = 0.0;
    int valid = 0;
    for (std::size_t i = 0; i < cam_sample.size (); ++i) {
      ASSERT_EQ (pcl::isFinite ((*s->cloud)[i]), pcl::isFinite (cam_sample[i])) << "room " << k << " point " << i;
      if (!pcl::isFinite (cam_sample[i]))
        continue;
      ++valid;
      const Eigen::Vector3d ref = R * cam_sample[i].getVector3fMap ().cast<double> ();
      max_err = std::max (max_err, (ref - (*s->cloud)[i].getVector3fMap ().cast<double> ()).cwiseAbs ().maxCoeff ());
    }
    EXPECT_LT (max_err, 1e-5) << "room " << k;
    EXPECT_EQ (valid, ga.getEstimate ().num_points);

    // points with normals: PCL's integral-image normals of the camera-frame sample (the gravity stage's settings),
    // unit, turned to the camera, then rotated (float64) into the upright frame; one per finite normal, in order
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod (ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor (0.05f);
    ne.setNormalSmoothingSize (ga.getParams ().normal_smoothing);
    ne.setDepthDependentSmoothing (false);
    ne.setBorderPolicy (ne.BORDER_POLICY_IGNORE);
    ne.setSearchMethod (pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>> ());
    auto cam_ptr = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (cam_sample);
    ne.setInputCloud (cam_ptr);
    pcl::PointCloud<pcl::Normal> ref_normals;
    ne.compute (ref_normals);
    ASSERT_EQ (s->points->size (), s->normals->size ());
    EXPECT_EQ (static_cast<int> (s->normals->size ()), ga.getEstimate ().num_normals);
    ASSERT_GT (s->points->size (), 1000u);
    std::size_t j = 0;
    double max_point_err = 0.0, max_normal_err = 0.0;
    for (std::size_t i = 0; i < cam_sample.size (); ++i) {
      const Eigen::Vector3d n = ref_normals[i].getNormalVector3fMap ().cast<double> ();
      if (!pcl::isFinite (cam_sample[i]) || !n.allFinite () || !(n.norm () > 0.5))
        continue;
      ASSERT_LT (j, s->points->size ()) << "room " << k << ": too few normals";
      const Eigen::Vector3d p = cam_sample[i].getVector3fMap ().cast<double> ();
      const Eigen::Vector3d ref_n = R * (n.dot (p) > 0.0 ? -n : n).normalized ();
      max_point_err = std::max (max_point_err,
                                ((*s->points)[j].getVector3fMap ().cast<double> () - R * p).cwiseAbs ().maxCoeff ());
      max_normal_err = std::max (
          max_normal_err, ((*s->normals)[j].getNormalVector3fMap ().cast<double> () - ref_n).cwiseAbs ().maxCoeff ());
      ++j;
    }
    EXPECT_EQ (j, s->points->size ()) << "room " << k;
    EXPECT_LT (max_point_err, 1e-5) << "room " << k;
    EXPECT_LT (max_normal_err, 1e-5) << "room " << k;
  }
}

TEST (UprightSample, RoomLayoutFromItMatchesTheLayoutOfTheUprightCloud)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 41);
  int floors = 0;
  for (unsigned k = 0; k < 12; ++k) {
    const Room room = makeRoom (rng, 800 + k);
    GravityAlignment<pcl::PointXYZRGB> ga;
    ga.setInputCloud (room.cloud);
    auto up = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
    ga.filter (*up);
    ASSERT_NE (ga.getStatus (), GravityStatus::FAILED);
    RoomOrientation<pcl::PointXYZRGB> own, shared;
    own.setInputCloud (up);
    RoomLayout a, b;
    own.compute (a);
    shared.setInputCloud (up);
    shared.setUprightSample (ga.getUprightSample ());
    shared.compute (b);
    EXPECT_EQ (a.num_points, b.num_points) << "room " << k;
    EXPECT_NEAR (a.num_normals, b.num_normals, 0.05 * a.num_normals) << "room " << k;
    ASSERT_EQ (a.yaw_valid, b.yaw_valid) << "room " << k;
    if (a.yaw_valid) {
      EXPECT_LT (yawDifferenceMod90 (a.yaw, b.yaw) / kDeg, 0.5) << "room " << k;
    }
    // against the truth as well: the yaw of the room in the estimate's upright frame, the floor below the camera
    EXPECT_LT (yawDifferenceMod90 (b.yaw, room.spec.yaw) / kDeg, 1.5) << "room " << k;
    EXPECT_EQ (a.floor_from_plane, b.floor_from_plane) << "room " << k;
    EXPECT_NEAR (a.floor_height, b.floor_height, 0.01f) << "room " << k;
    if (b.floor_from_plane) {
      EXPECT_NEAR (b.floor_height, -room.spec.camera_height, 0.03f) << "room " << k;
      ++floors;
    }
  }
  EXPECT_GE (floors, 6);
}

TEST (UprightSample, OfAnUnorganisedCloud)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 44);
  const Room room = makeRoom (rng, 960);
  auto flat = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  for (const auto& p : *room.cloud)
    if (std::isfinite (p.x))
      flat->push_back (p);
  GravityAlignment<pcl::PointXYZRGB> ga;
  ga.setInputCloud (flat);
  auto up = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  ga.filter (*up);
  ASSERT_EQ (ga.getStatus (), GravityStatus::FLOOR) << ga.getEstimate ().message;
  const UprightSample::ConstPtr s = ga.getUprightSample ();
  ASSERT_TRUE (s);
  // the cloud: every valid point, rotated like the filter's output; the points with normals: voxel centroids
  ASSERT_EQ (s->cloud->size (), up->size ());
  double max_err = 0.0;
  for (std::size_t i = 0; i < up->size (); ++i)
    max_err = std::max (max_err,
                        ((*s->cloud)[i].getVector3fMap () - (*up)[i].getVector3fMap ()).cwiseAbs ().maxCoeff () * 1.0);
  EXPECT_LT (max_err, 1e-5);
  EXPECT_EQ (static_cast<int> (s->normals->size ()), ga.getEstimate ().num_normals);
  EXPECT_LT (s->points->size (), up->size () / 4);
  RoomOrientation<pcl::PointXYZRGB> own, shared;
  own.setInputCloud (up);
  shared.setUprightSample (s);
  RoomLayout a, b;
  own.compute (a);
  shared.compute (b);
  EXPECT_EQ (a.num_points, b.num_points);
  ASSERT_TRUE (a.yaw_valid && b.yaw_valid);
  EXPECT_LT (yawDifferenceMod90 (a.yaw, b.yaw) / kDeg, 1.0);
  EXPECT_LT (yawDifferenceMod90 (b.yaw, room.spec.yaw) / kDeg, 1.5);
  EXPECT_EQ (a.floor_from_plane, b.floor_from_plane);
  EXPECT_NEAR (a.floor_height, b.floor_height, 0.02f);
}

TEST (UprightSample, BelongsToOneFrame)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 42);
  const Room first = makeRoom (rng, 900), second = makeRoom (rng, 901);
  GravityAlignment<pcl::PointXYZRGB> ga;
  ga.setInputCloud (first.cloud);
  auto up1 = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  ga.filter (*up1);
  const UprightSample::ConstPtr s1 = ga.getUprightSample ();
  ASSERT_TRUE (s1);
  const pcl::PointCloud<pcl::PointXYZ> cloud1 = *s1->cloud;
  const RoomLayout layout1 = estimateRoomLayout (*s1);
  ga.setInputCloud (second.cloud);
  auto up2 = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  ga.filter (*up2);
  // a new estimate makes a new sample; the one kept is untouched
  ASSERT_TRUE (ga.getUprightSample ());
  EXPECT_NE (ga.getUprightSample ().get (), s1.get ());
  ASSERT_EQ (s1->cloud->size (), cloud1.size ());
  for (std::size_t i = 0; i < cloud1.size (); ++i)
    ASSERT_TRUE (std::memcmp ((*s1->cloud)[i].data, cloud1[i].data, 3 * sizeof (float)) == 0) << i;

  RoomOrientation<pcl::PointXYZRGB> ro;
  RoomLayout from_sample, own;
  ro.setUprightSample (s1);
  ro.compute (from_sample); // no input cloud needed
  EXPECT_EQ (from_sample.yaw, layout1.yaw);
  EXPECT_EQ (from_sample.floor_height, layout1.floor_height);
  EXPECT_EQ (from_sample.num_points, layout1.num_points);
  // a new cloud forgets the sample of another frame: the layout is the second cloud's own
  ro.setInputCloud (up2);
  EXPECT_FALSE (ro.getUprightSample ());
  ro.compute (own);
  RoomOrientation<pcl::PointXYZRGB> ref;
  ref.setInputCloud (up2);
  RoomLayout expect;
  ref.compute (expect);
  EXPECT_EQ (own.yaw, expect.yaw);
  EXPECT_EQ (own.floor_height, expect.floor_height);
  EXPECT_EQ (own.num_normals, expect.num_normals);
  EXPECT_NE (own.num_normals, from_sample.num_normals);

  // a given Rtilt samples nothing
  ga.setRtilt (second.camera.Rtilt);
  EXPECT_FALSE (ga.getUprightSample ());
  ga.filter (*up2);
  EXPECT_FALSE (ga.getUprightSample ());
  // a failed estimate leaves none
  ga.clearRtilt ();
  auto nan = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> (64, 48);
  for (auto& p : *nan)
    p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN ();
  ga.setInputCloud (nan);
  EXPECT_EQ (ga.estimate (), GravityStatus::FAILED);
  EXPECT_FALSE (ga.getUprightSample ());
}

TEST (UprightSample, IncompleteSamplesAreRejected)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 43);
  const Room room = makeRoom (rng, 950);
  GravityAlignment<pcl::PointXYZRGB> ga;
  ga.setInputCloud (room.cloud);
  ASSERT_EQ (ga.estimate (), GravityStatus::FLOOR);
  const UprightSample good = *ga.getUprightSample ();
  RoomLayoutParams params;

  UprightSample s = good;
  s.normals.reset ();
  EXPECT_THROW (estimateRoomLayout (s, params), InvalidInput);
  s = good;
  s.cloud.reset ();
  EXPECT_THROW (estimateRoomLayout (s, params), InvalidInput);
  s = good;
  s.normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>> (*good.normals);
  s.normals->resize (good.normals->size () - 1);
  try {
    estimateRoomLayout (s, params);
    FAIL () << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("normals for"), std::string::npos) << e.what ();
  }
  // too few valid points in the cloud
  s = good;
  params.min_points = ga.getEstimate ().num_points + 1;
  try {
    estimateRoomLayout (s, params);
    FAIL () << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("valid points"), std::string::npos) << e.what ();
  }
  // through the class too
  RoomOrientation<pcl::PointXYZ> ro;
  auto bad = pcl::make_shared<UprightSample> (good);
  bad->points.reset ();
  ro.setUprightSample (bad);
  RoomLayout L;
  EXPECT_THROW (ro.compute (L), InvalidInput);
}
