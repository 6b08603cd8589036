/*
 * pcl_dss: tests of <pcl/dss/filters/preprocessing.h> (the tools' cloud -> gravity -> room stage) against running
 * GravityAlignment and RoomOrientation by hand, on the real frames of ../shared/data read with the tools' loader.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "../dss_test_utils.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/preprocessing.h>
#include <pcl/dss/filters/room_orientation.h>
#include <pcl/dss/io/frame_source.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace pcl::dss;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

namespace {

InputFrame
realFrame (const std::string& name)
{
  return loadInputFrame ((test::dataDir () / "sunrgbd" / name).string ());
}

/** The two stages by hand, as the tools ran them before the preprocessing stage existed. */
struct ByHand
{
  Cloud upright;
  GravityEstimate gravity;
  RoomLayout room;
};

ByHand
byHand (const Cloud::ConstPtr& cloud, const Eigen::Matrix3f* rtilt, int threads)
{
  ByHand h;
  GravityAlignment<pcl::PointXYZRGB> ga;
  ga.setInputCloud (cloud);
  ga.setNumberOfThreads (threads);
  if (rtilt)
    ga.setRtilt (*rtilt);
  ga.filter (h.upright);
  h.gravity = ga.getEstimate ();
  RoomOrientation<pcl::PointXYZRGB> ro;
  RoomLayoutParams rp;
  rp.threads = threads;
  ro.setParams (rp);
  ro.setInputCloud (pcl::make_shared<Cloud> (h.upright));
  ro.setUprightSample (ga.getUprightSample ());
  ro.compute (h.room);
  return h;
}

void
expectSame (const Cloud& a, const Cloud& b)
{
  ASSERT_EQ (a.size (), b.size ());
  EXPECT_EQ (a.width, b.width);
  EXPECT_EQ (a.height, b.height);
  for (std::size_t i = 0; i < a.size (); ++i) {
    const auto &p = a[i], &q = b[i];
    if (!std::isfinite (q.z)) {
      ASSERT_FALSE (std::isfinite (p.z)) << i;
      continue;
    }
    ASSERT_EQ (p.x, q.x) << i;
    ASSERT_EQ (p.y, q.y) << i;
    ASSERT_EQ (p.z, q.z) << i;
    ASSERT_EQ (p.rgba, q.rgba) << i;
  }
}

void
expectSameRoom (const RoomLayout& a, const RoomLayout& b)
{
  EXPECT_EQ (a.yaw, b.yaw);
  EXPECT_EQ (a.yaw_valid, b.yaw_valid);
  EXPECT_EQ (a.floor_height, b.floor_height);
  EXPECT_EQ (a.floor_from_plane, b.floor_from_plane);
  EXPECT_EQ (a.floor_inliers, b.floor_inliers);
}

} // namespace

TEST (Preprocessing, EstimatedTiltEqualsTheTwoStagesByHand)
{
  DSS_SKIP_WITHOUT_DATA (test::dataDir () / "sunrgbd");
  for (const char* name : {"b3do_img_0063", "kv2_0000144"}) {
    SCOPED_TRACE (name);
    const InputFrame in = realFrame (name);
    const ByHand h = byHand (in.cloud, nullptr, 1);
    Preprocessing<pcl::PointXYZRGB> pre;
    pre.setInputCloud (in.cloud);
    Cloud upright;
    pre.compute (upright);
    const PreprocessingResult& r = pre.getResult ();
    EXPECT_TRUE (r.gravity_ok);
    EXPECT_TRUE (r.room_ok);
    EXPECT_TRUE (r.error.empty ()) << r.error;
    EXPECT_EQ (r.gravity.status, h.gravity.status);
    EXPECT_TRUE (r.Rtilt ().isApprox (h.gravity.Rtilt, 0.f)) << r.Rtilt () << "\n" << h.gravity.Rtilt;
    EXPECT_NE (r.gravity.status, GravityStatus::OK); // estimated, not given
    ASSERT_TRUE (pre.getUprightSample ());
    expectSame (upright, h.upright);
    expectSameRoom (r.room, h.room);
    // the estimate is close to the dataset's own tilt (docs/status.md: < 2 deg on these frames)
    EXPECT_LT (tiltAngleBetween (r.Rtilt (), in.frame.camera.Rtilt) * 180.0 / M_PI, 2.0);
  }
}

TEST (Preprocessing, GivenRtiltEqualsTheTwoStagesByHand)
{
  DSS_SKIP_WITHOUT_DATA (test::dataDir () / "sunrgbd");
  const InputFrame in = realFrame ("b3do_img_0063");
  ASSERT_TRUE (in.has_rtilt);
  const ByHand h = byHand (in.cloud, &in.frame.camera.Rtilt, 2);
  Preprocessing<pcl::PointXYZRGB> pre;
  pre.setInputCloud (in.cloud);
  pre.setRtilt (in.frame.camera.Rtilt);
  pre.setNumberOfThreads (2);
  EXPECT_TRUE (pre.hasFixedRtilt ());
  Cloud upright;
  pre.compute (upright);
  const PreprocessingResult& r = pre.getResult ();
  EXPECT_EQ (r.gravity.status, GravityStatus::OK);
  EXPECT_TRUE (r.Rtilt ().isApprox (in.frame.camera.Rtilt, 0.f));
  EXPECT_FALSE (pre.getUprightSample ()); // nothing sampled: the room stage sampled the upright cloud itself
  expectSame (upright, h.upright);
  expectSameRoom (r.room, h.room);
  // the upright cloud is the loader's upright cloud (the same Rtilt applied by DepthImageToPointCloud)
  FrameSourceOptions o;
  o.cloud_frame = PointFrame::UPRIGHT;
  const InputFrame up = loadInputFrame (in.source, o);
  std::size_t n = 0;
  for (std::size_t i = 0; i < upright.size (); i += 101)
    if (std::isfinite (upright[i].z)) {
      ++n;
      EXPECT_NEAR (upright[i].x, (*up.cloud)[i].x, 1e-4f);
      EXPECT_NEAR (upright[i].y, (*up.cloud)[i].y, 1e-4f);
      EXPECT_NEAR (upright[i].z, (*up.cloud)[i].z, 1e-4f);
    }
  EXPECT_GT (n, 100u);
  pre.clearRtilt ();
  EXPECT_FALSE (pre.hasFixedRtilt ());
}

TEST (Preprocessing, IndicesGoToTheGravityStage)
{
  DSS_SKIP_WITHOUT_DATA (test::dataDir () / "sunrgbd");
  const InputFrame in = realFrame ("kv2_0000144");
  auto indices = pcl::make_shared<pcl::Indices> ();
  for (std::size_t i = 0; i < in.cloud->size (); i += 2)
    if (std::isfinite ((*in.cloud)[i].z))
      indices->push_back (static_cast<int> (i));
  Preprocessing<pcl::PointXYZRGB> pre;
  pre.setInputCloud (in.cloud);
  pre.setIndices (indices);
  Cloud upright;
  pre.compute (upright);
  EXPECT_EQ (upright.size (), indices->size ());
  EXPECT_TRUE (pre.getResult ().room_ok);
}

TEST (Preprocessing, BadInputThrowsAndKeepsTheReason)
{
  Preprocessing<pcl::PointXYZRGB> pre;
  Cloud out;
  EXPECT_THROW (pre.compute (out), InvalidInput); // no input
  auto nan_cloud = pcl::make_shared<Cloud> (64, 48);
  for (auto& p : *nan_cloud)
    p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN ();
  pre.setInputCloud (nan_cloud);
  EXPECT_THROW (pre.compute (out), InvalidInput);
  EXPECT_FALSE (pre.getResult ().gravity_ok);
  EXPECT_FALSE (pre.getResult ().room_ok);
  EXPECT_EQ (pre.getResult ().gravity.status, GravityStatus::FAILED);
  EXPECT_FALSE (pre.getResult ().error.empty ());
  EXPECT_FALSE (pre.getUprightSample ());
}
