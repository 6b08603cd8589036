/*
 * pcl_dss: benchmarks of pcl_dss_filters (gravity alignment and room orientation of a 640x480 frame).
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The frame is the analytic test room of test/filters (a tilted Kinect-like camera in a box room with a table,
 * depth noise growing with distance, 5% missing pixels), rendered at 640 x 480, fx 525. Target (issue #5): gravity
 * alignment + room orientation under 30 ms per frame on the 2-core development machine.
 */
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/preprocessing.h>
#include <pcl/dss/filters/room_orientation.h>

#include "../../test/filters/room_scene.h"

#include <benchmark/benchmark.h>

#include <pcl/point_types.h>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

struct FilterFrame
{
  Cloud::Ptr camera_cloud;
  Cloud::Ptr upright_cloud;
  pcl::dss::CameraModel camera;
};

const FilterFrame&
frame640 ()
{
  static const FilterFrame f = [] {
    FilterFrame out;
    pcl::dss::test::RoomSpec s;
    s.width = 640;
    s.height = 480;
    s.fx = 525.f;
    s.pitch_deg = 18.f;
    s.roll_deg = -3.f;
    s.yaw = 0.35f;
    const auto depth = pcl::dss::test::renderRoom (s, out.camera);
    out.camera_cloud = pcl::dss::test::depthToCloud<pcl::PointXYZRGB> (depth, out.camera);
    out.upright_cloud
        = pcl::dss::test::depthToCloud<pcl::PointXYZRGB> (depth, out.camera, pcl::dss::PointFrame::UPRIGHT);
    return out;
  }();
  return f;
}

/** Estimate Rtilt and rotate the organised 640x480 cloud (what dss_align does first). */
void
BM_GravityAlignment_640x480 (benchmark::State& state)
{
  const FilterFrame& f = frame640 ();
  pcl::dss::GravityAlignment<pcl::PointXYZRGB> ga;
  ga.setInputCloud (f.camera_cloud);
  Cloud out;
  for (auto _ : state) {
    ga.filter (out);
    benchmark::DoNotOptimize (out.points.data ());
  }
  if (ga.getStatus () != pcl::dss::GravityStatus::FLOOR)
    state.SkipWithError ("gravity estimate is not FLOOR");
  state.counters["tilt_err_deg"] = pcl::dss::tiltAngleBetween (ga.getRtilt (), f.camera.Rtilt) * 57.29578f;
}
BENCHMARK (BM_GravityAlignment_640x480)->Unit (benchmark::kMillisecond);

/** Rotation only, with a given Rtilt (the dataset case). */
void
BM_GravityAlignmentGivenRtilt_640x480 (benchmark::State& state)
{
  const FilterFrame& f = frame640 ();
  pcl::dss::GravityAlignment<pcl::PointXYZRGB> ga;
  ga.setInputCloud (f.camera_cloud);
  ga.setRtilt (f.camera.Rtilt);
  Cloud out;
  for (auto _ : state) {
    ga.filter (out);
    benchmark::DoNotOptimize (out.points.data ());
  }
}
BENCHMARK (BM_GravityAlignmentGivenRtilt_640x480)->Unit (benchmark::kMillisecond);

/** Room yaw and floor height of the upright 640x480 cloud. */
void
BM_RoomOrientation_640x480 (benchmark::State& state)
{
  const FilterFrame& f = frame640 ();
  pcl::dss::RoomOrientation<pcl::PointXYZRGB> ro;
  ro.setInputCloud (f.upright_cloud);
  pcl::dss::RoomLayout L;
  for (auto _ : state) {
    ro.compute (L);
    benchmark::ClobberMemory ();
  }
  state.counters["yaw_deg"] = L.yaw * 57.29578f;
  state.counters["yaw_err_deg"] = pcl::dss::yawDifferenceMod90 (L.yaw, 0.35f) * 57.29578f;
}
BENCHMARK (BM_RoomOrientation_640x480)->Unit (benchmark::kMillisecond);

/** The whole per-frame job of dss_align, the preprocessing stage: estimate + rotate, then yaw and floor on the
 * result (from the estimate's sample and normals). Target < 30 ms. */
void
BM_AlignFrame_640x480 (benchmark::State& state)
{
  const FilterFrame& f = frame640 ();
  pcl::dss::Preprocessing<pcl::PointXYZRGB> pre;
  Cloud up;
  for (auto _ : state) {
    pre.setInputCloud (f.camera_cloud);
    pre.compute (up);
    benchmark::ClobberMemory ();
  }
  if (!pre.getUprightSample () || !pre.getResult ().room_ok)
    state.SkipWithError ("no upright sample or no room layout");
}
BENCHMARK (BM_AlignFrame_640x480)->Unit (benchmark::kMillisecond);

} // namespace
