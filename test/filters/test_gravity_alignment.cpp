/*
 * pcl_dss: tests of pcl/dss/filters/gravity_alignment.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/filters/gravity_alignment.h>

#include <pcl/common/io.h>

#include "random_holes.h"
#include "room_scene.h"

#include <dss_test_utils.h>

#if DSS_HAVE_IO
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/sunrgbd.h>
#endif
#if DSS_HAVE_SYNTHETIC
#include <pcl/dss/synthetic/scene_generator.h>
#endif

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

using namespace pcl::dss;
using pcl::dss::test::randomRoom;
using pcl::dss::test::RoomSpec;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double
tiltErrorDeg (const Eigen::Matrix3f& a, const Eigen::Matrix3f& b)
{
  return tiltAngleBetween (a, b) / kDeg;
}

} // namespace

TEST (GravityAlignment, EstimatesTiltOfRandomRooms)
{
  std::mt19937 rng (pcl::dss::test::testSeed ());
  for (unsigned k = 0; k < 12; ++k) {
    const RoomSpec s = randomRoom (rng, 100 + k, 0.78f);
    CameraModel cam;
    const auto depth = pcl::dss::test::renderRoom (s, cam);
    const auto cloud = pcl::dss::test::depthToCloud<pcl::PointXYZ> (depth, cam);
    GravityAlignment<pcl::PointXYZ> ga;
    ga.setInputCloud (cloud);
    pcl::PointCloud<pcl::PointXYZ> up;
    ga.filter (up);
    EXPECT_EQ (ga.getStatus (), GravityStatus::FLOOR) << ga.getEstimate ().message;
    EXPECT_LT (tiltErrorDeg (ga.getRtilt (), cam.Rtilt), 0.5) << "room " << k << " pitch " << s.pitch_deg;
    // tilt only, no yaw
    EXPECT_NEAR (ga.getRtilt () (0, 1), ga.getRtilt () (1, 0), 1e-5f);
    EXPECT_GE (ga.getConfidence (), 0.5f);
    // organisation kept, NaN kept, floor points at the floor height
    ASSERT_EQ (up.width, cloud->width);
    ASSERT_EQ (up.height, cloud->height);
    const Eigen::Matrix3f truth = cam.cameraToUpright ();
    double err_sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < cloud->size (); ++i) {
      const auto& p = (*cloud)[i];
      if (!std::isfinite (p.x)) {
        EXPECT_FALSE (std::isfinite (up[i].x));
        continue;
      }
      const Eigen::Vector3f ref = truth * p.getVector3fMap ();
      if (std::abs (ref.z () + s.camera_height) < 0.05f) { // a floor point
        err_sum += std::abs (up[i].z - ref.z ());
        ++n;
      }
    }
    ASSERT_GT (n, 100);
    EXPECT_LT (err_sum / n, 0.03) << "room " << k;
  }
}

TEST (GravityAlignment, ColourIsKeptAndGivenRtiltIsExact)
{
  RoomSpec s;
  CameraModel cam;
  const auto depth = pcl::dss::test::renderRoom (s, cam);
  auto xyz = pcl::dss::test::depthToCloud<pcl::PointXYZ> (depth, cam);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  pcl::copyPointCloud (*xyz, *cloud);
  std::mt19937 rng (7);
  for (auto& p : *cloud) {
    p.r = static_cast<std::uint8_t> (rng ());
    p.g = static_cast<std::uint8_t> (rng ());
    p.b = static_cast<std::uint8_t> (rng ());
  }
  GravityAlignment<pcl::PointXYZRGB> ga;
  ga.setInputCloud (cloud);
  const Eigen::Matrix3f given = pcl::dss::test::rtiltFromPitchRoll (22.f, -4.f);
  ga.setRtilt (given);
  EXPECT_TRUE (ga.hasFixedRtilt ());
  pcl::PointCloud<pcl::PointXYZRGB> out;
  ga.filter (out);
  EXPECT_EQ (ga.getStatus (), GravityStatus::OK);
  ASSERT_EQ (out.size (), cloud->size ());
  // reference in float64: Rtilt * (x, z, -y)
  const Eigen::Matrix3d R = given.cast<double> ();
  for (std::size_t i = 0; i < cloud->size (); i += 97) {
    const auto& p = (*cloud)[i];
    EXPECT_EQ (out[i].rgba, p.rgba);
    if (!std::isfinite (p.x))
      continue;
    const Eigen::Vector3d ref = R * Eigen::Vector3d (p.x, p.z, -p.y);
    EXPECT_NEAR (out[i].x, ref.x (), 1e-5);
    EXPECT_NEAR (out[i].y, ref.y (), 1e-5);
    EXPECT_NEAR (out[i].z, ref.z (), 1e-5);
  }
  // in place works too, and clearRtilt estimates again
  ga.clearRtilt ();
  pcl::PointCloud<pcl::PointXYZRGB> again;
  ga.filter (again);
  EXPECT_EQ (ga.getStatus (), GravityStatus::FLOOR);
  EXPECT_LT (tiltErrorDeg (ga.getRtilt (), cam.Rtilt), 0.5);
  EXPECT_THROW (ga.setRtilt (Eigen::Matrix3f::Constant (0.5f)), InvalidInput);
}

TEST (GravityAlignment, RotationKeepsEveryFieldAndTheHoles)
{
  // random organised clouds with holes of every kind: each finite point is R (x, z, -y) (float64 reference), each
  // other point and every colour come out as they went in, and the cloud's shape and header are kept
  std::mt19937 rng (20261218);
  std::uniform_real_distribution<float> coord (-5.f, 5.f);
  for (int trial = 0; trial < 4; ++trial) {
    auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> (64 + 13 * trial, 48 + 5 * trial);
    cloud->is_dense = false;
    cloud->header.frame_id = "camera_" + std::to_string (trial);
    cloud->header.stamp = 1234567u + static_cast<std::uint64_t> (trial);
    cloud->sensor_origin_ = Eigen::Vector4f (0.1f * trial, 2.f, -1.f, 0.f);
    for (auto& p : *cloud) {
      p.x = coord (rng);
      p.y = coord (rng);
      p.z = coord (rng);
      p.rgba = static_cast<std::uint32_t> (rng ());
      pcl::dss::test::maybeHole (p, rng, 12);
    }
    GravityAlignment<pcl::PointXYZRGB> ga;
    ga.setInputCloud (cloud);
    const Eigen::Matrix3f given = pcl::dss::test::rtiltFromPitchRoll (30.f * trial - 40.f, 7.f - 3.f * trial);
    ga.setRtilt (given);
    pcl::PointCloud<pcl::PointXYZRGB> out;
    out.resize (3); // the output's previous contents do not matter
    ga.filter (out);
    ASSERT_EQ (out.width, cloud->width);
    ASSERT_EQ (out.height, cloud->height);
    ASSERT_EQ (out.size (), cloud->size ());
    EXPECT_FALSE (out.is_dense);
    EXPECT_EQ (out.header.frame_id, cloud->header.frame_id);
    EXPECT_EQ (out.header.stamp, cloud->header.stamp);
    const Eigen::Matrix3d R = given.cast<double> ();
    int finite = 0;
    for (std::size_t i = 0; i < cloud->size (); ++i) {
      const auto &p = (*cloud)[i], &q = out[i];
      ASSERT_EQ (q.rgba, p.rgba) << i;
      if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z)) {
        EXPECT_EQ (std::memcmp (p.data, q.data, 3 * sizeof (float)), 0) << "hole " << i << " changed";
        continue;
      }
      ++finite;
      const Eigen::Vector3d ref = R * Eigen::Vector3d (p.x, p.z, -p.y);
      ASSERT_NEAR (q.x, ref.x (), 1e-5) << i;
      ASSERT_NEAR (q.y, ref.y (), 1e-5) << i;
      ASSERT_NEAR (q.z, ref.z (), 1e-5) << i;
    }
    EXPECT_GT (finite, static_cast<int> (cloud->size ()) / 2);
    // in place: the same cloud
    ga.filter (*cloud);
    ASSERT_EQ (cloud->size (), out.size ());
    EXPECT_EQ (std::memcmp (cloud->points.data (), out.points.data (), out.size () * sizeof (pcl::PointXYZRGB)), 0);
  }
}

TEST (GravityAlignment, UnorganisedAndIndexedInput)
{
  RoomSpec s;
  s.pitch_deg = 25.f;
  s.roll_deg = -4.f;
  CameraModel cam;
  const auto depth = pcl::dss::test::renderRoom (s, cam);
  const auto org = pcl::dss::test::depthToCloud<pcl::PointXYZRGBA> (depth, cam);
  auto flat = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>> ();
  for (const auto& p : *org)
    if (std::isfinite (p.x))
      flat->push_back (p);
  GravityAlignment<pcl::PointXYZRGBA> ga;
  ga.setInputCloud (flat);
  pcl::PointCloud<pcl::PointXYZRGBA> out;
  ga.filter (out);
  EXPECT_EQ (ga.getStatus (), GravityStatus::FLOOR) << ga.getEstimate ().message;
  EXPECT_LT (tiltErrorDeg (ga.getRtilt (), cam.Rtilt), 0.7);
  EXPECT_EQ (out.size (), flat->size ());

  // indices: the output holds the indexed points only
  auto idx = pcl::make_shared<pcl::Indices> ();
  for (std::size_t i = 0; i < org->size (); i += 2)
    idx->push_back (static_cast<int> (i));
  ga.setInputCloud (org);
  ga.setIndices (idx);
  ga.filter (out);
  EXPECT_EQ (out.size (), idx->size ());
  EXPECT_EQ (out.height, 1u);
  EXPECT_LT (tiltErrorDeg (ga.getRtilt (), cam.Rtilt), 0.7);
  // ... and it is what the extracted subset gives: the same estimate and the same points
  pcl::PointCloud<pcl::PointXYZRGBA> subset_out;
  auto subset = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>> ();
  pcl::copyPointCloud (*org, *idx, *subset);
  GravityAlignment<pcl::PointXYZRGBA> on_subset;
  on_subset.setInputCloud (subset);
  on_subset.filter (subset_out);
  EXPECT_TRUE (on_subset.getRtilt () == ga.getRtilt ());
  EXPECT_EQ (on_subset.getEstimate ().num_normals, ga.getEstimate ().num_normals);
  EXPECT_EQ (on_subset.getEstimate ().message, ga.getEstimate ().message);
  ASSERT_EQ (subset_out.size (), out.size ());
  EXPECT_EQ (std::memcmp (subset_out.points.data (), out.points.data (), out.size () * sizeof (pcl::PointXYZRGBA)), 0);
}

TEST (GravityAlignment, ManhattanWhenTheFloorIsHidden)
{
  std::mt19937 rng (pcl::dss::test::testSeed () + 11);
  for (unsigned k = 0; k < 4; ++k) {
    RoomSpec s = randomRoom (rng, 300 + k, 0.78f);
    s.floor = false; // walls only
    s.table = false;
    s.pitch_deg = 5.f + 5.f * k;
    CameraModel cam;
    const auto depth = pcl::dss::test::renderRoom (s, cam);
    const auto cloud = pcl::dss::test::depthToCloud<pcl::PointXYZ> (depth, cam);
    GravityAlignment<pcl::PointXYZ> ga;
    ga.setInputCloud (cloud);
    EXPECT_EQ (ga.estimate (), GravityStatus::MANHATTAN) << ga.getEstimate ().message;
    EXPECT_LT (tiltErrorDeg (ga.getRtilt (), cam.Rtilt), 1.0) << "room " << k;
    EXPECT_LT (ga.getConfidence (), 0.5f);
  }
}

TEST (GravityAlignment, DegenerateInput)
{
  GravityAlignment<pcl::PointXYZ> ga;
  pcl::PointCloud<pcl::PointXYZ> out;
  // empty
  auto empty = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  ga.setInputCloud (empty);
  EXPECT_THROW (ga.filter (out), InvalidInput);
  EXPECT_EQ (ga.getStatus (), GravityStatus::FAILED);
  // all NaN, organised
  auto nan = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (64, 48, pcl::PointXYZ (NAN, NAN, NAN));
  ga.setInputCloud (nan);
  EXPECT_THROW (ga.filter (out), InvalidInput);
  EXPECT_EQ (ga.getStatus (), GravityStatus::FAILED);
  // fewer than 100 points (a perfect plane, but too small to trust)
  auto few = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (int i = 0; i < 99; ++i)
    few->push_back (pcl::PointXYZ (0.1f * (i % 10), 1.2f, 2.f + 0.1f * (i / 10)));
  ga.setInputCloud (few);
  try {
    ga.filter (out);
    FAIL () << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("99 valid points"), std::string::npos) << e.what ();
    EXPECT_NE (std::string (e.what ()).find ("GravityAlignment"), std::string::npos) << e.what ();
  }
  // no planes: points scattered in a ball -> flagged fallback with identity, or an error when fallback is disabled
  std::mt19937 rng (3);
  std::normal_distribution<float> g (0.f, 1.f);
  auto blob = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (int i = 0; i < 20000; ++i)
    blob->push_back (pcl::PointXYZ (g (rng), g (rng), 3.f + g (rng)));
  ga.setInputCloud (blob);
  ga.filter (out);
  EXPECT_EQ (ga.getStatus (), GravityStatus::FALLBACK) << ga.getEstimate ().message;
  EXPECT_TRUE (ga.getRtilt ().isApprox (Eigen::Matrix3f::Identity ()));
  EXPECT_EQ (ga.getConfidence (), 0.f);
  EXPECT_EQ (out.size (), blob->size ());
  ga.setAllowFallback (false);
  EXPECT_THROW (ga.filter (out), InvalidInput);
  // infinities and huge coordinates are ignored, not trusted
  auto inf = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (int i = 0; i < 500; ++i)
    inf->push_back (pcl::PointXYZ (INFINITY, 1e30f, -1e30f));
  ga.setInputCloud (inf);
  EXPECT_EQ (ga.estimate (), GravityStatus::FAILED);
}

#if DSS_HAVE_IO
TEST (GravityAlignment, RealSUNRGBDFrames)
{
  const auto root = pcl::dss::test::dataDir () / "sunrgbd";
  if (!std::filesystem::exists (root))
    GTEST_SKIP () << "no " << root;
  for (const char* name : {"b3do_img_0063", "kv2_0000144"}) {
    const RGBDFrame frame = loadSUNRGBDFrame ((root / name).string ());
    const auto cloud = frameToCloud (frame, PointFrame::CAMERA);
    GravityAlignment<pcl::PointXYZRGB> ga;
    ga.setInputCloud (cloud);
    pcl::PointCloud<pcl::PointXYZRGB> out;
    ga.filter (out);
    const double err = tiltErrorDeg (ga.getRtilt (), frame.camera.Rtilt);
    EXPECT_LT (err, 2.0) << name << ": " << toString (ga.getStatus ()) << " " << ga.getEstimate ().message;
    EXPECT_LT (rotationAngleBetween (ga.getRtilt (), frame.camera.Rtilt) / kDeg, 2.0) << name;
    EXPECT_NE (ga.getStatus (), GravityStatus::FALLBACK) << name;
    std::printf ("[ data ] %s: %s, tilt error %.2f deg (dataset tilt %.1f deg), %s\n", name, toString (ga.getStatus ()),
                 err, std::acos (std::min (1.f, frame.camera.Rtilt (2, 2))) / kDeg, ga.getEstimate ().message.c_str ());
  }
}
#endif

#if DSS_HAVE_SYNTHETIC
TEST (GravityAlignment, SyntheticScenes)
{
  SyntheticSceneGenerator::Params p;
  p.seed = 2024;
  p.image_scale = 0.5f;
  p.camera_candidates = 3;
  SyntheticSceneGenerator gen (p);
  std::vector<double> err;
  for (std::uint64_t k = 0; k < 20; ++k) {
    const RGBDFrame f = gen.generate (k);
    std::vector<float> xyz (f.depth.size () * 3);
    depthToPoints (f.depth.data (), f.camera, PointFrame::CAMERA, xyz.data ());
    auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (f.camera.width, f.camera.height);
    for (std::size_t i = 0; i < cloud->size (); ++i)
      (*cloud)[i] = pcl::PointXYZ (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    GravityAlignment<pcl::PointXYZ> ga;
    ga.setInputCloud (cloud);
    ga.estimate ();
    EXPECT_NE (ga.getStatus (), GravityStatus::FAILED) << f.name;
    err.push_back (tiltErrorDeg (ga.getRtilt (), f.camera.Rtilt));
    if (err.back () > 3.0)
      std::printf ("[ synth ] %s: tilt error %.2f deg, %s: %s\n", f.name.c_str (), err.back (),
                   toString (ga.getStatus ()), ga.getEstimate ().message.c_str ());
  }
  std::sort (err.begin (), err.end ());
  EXPECT_LT (err[err.size () / 2], 1.0);
  EXPECT_LT (err[static_cast<std::size_t> (0.95 * (err.size () - 1))], 3.0);
  std::printf ("[ synth ] tilt error over %zu scenes: median %.2f, max %.2f deg\n", err.size (), err[err.size () / 2],
               err.back ());
}
#endif
