/*
 * pcl_dss: benchmarks of pcl_dss_io (depth-to-cloud of a 640x480 frame, SUN RGB-D frame loading).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/camera.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/sunrgbd.h>

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <cstdlib>
#include <filesystem>
#include <random>

namespace {

/** A 640x480 frame like a Kinect's: a room-like depth (floor, back wall, a box) with ~25% missing pixels, random
 * colour of \a color_scale times the depth's size, a SUN RGB-D camera tilted by 10 degrees. */
pcl::dss::RGBDFrame
syntheticFrame (int color_scale = 1)
{
  pcl::dss::RGBDFrame f;
  f.name = "bench";
  f.camera = pcl::dss::CameraModel (518.858f, 519.470f, 284.582f, 208.736f, 640, 480, 1.f);
  f.camera.Rtilt = Eigen::AngleAxisf (0.17f, Eigen::Vector3f::UnitX ()).toRotationMatrix ();
  std::mt19937 rng (7);
  f.depth.resize (640 * 480);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      float d = 3.5f; // back wall
      if (v > 300)
        d = std::min (d, 1.2f * 480.f / (v - 240)); // floor
      if (u > 200 && u < 350 && v > 180 && v < 330)
        d = 2.1f; // a box
      f.depth[v * 640 + u] = (rng () % 4 == 0) ? 0.f : d + 0.001f * (rng () % 20);
    }
  f.color_width = 640 * color_scale;
  f.color_height = 480 * color_scale;
  f.rgb.resize (static_cast<std::size_t> (f.color_width) * f.color_height * 3);
  for (auto& c : f.rgb)
    c = static_cast<std::uint8_t> (rng ());
  return f;
}

void
BM_DepthToCloudXYZRGB (benchmark::State& state)
{
  const pcl::dss::RGBDFrame f = syntheticFrame (static_cast<int> (state.range (1)));
  pcl::dss::DepthImageToPointCloud<pcl::PointXYZRGB> d2c;
  d2c.setInputFrame (f);
  d2c.setOutputFrame (state.range (0) ? pcl::dss::PointFrame::UPRIGHT : pcl::dss::PointFrame::CAMERA);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  std::size_t valid = 0;
  for (auto _ : state) {
    valid = d2c.compute (cloud);
    benchmark::DoNotOptimize (cloud.points.data ());
  }
  state.counters["valid_points"] = static_cast<double> (valid);
  state.SetItemsProcessed (state.iterations () * 640 * 480);
  state.SetLabel (std::string (state.range (0) ? "upright" : "camera") + ", colour " + std::to_string (f.color_width)
                  + "x" + std::to_string (f.color_height));
}
// args: upright?, colour scale (1: registered 640x480, 2: 1280x960 registered by scaling)
BENCHMARK (BM_DepthToCloudXYZRGB)->Args ({0, 1})->Args ({1, 1})->Args ({1, 2})->Unit (benchmark::kMillisecond);

void
BM_DepthToCloudXYZ (benchmark::State& state)
{
  const pcl::dss::RGBDFrame f = syntheticFrame ();
  pcl::dss::DepthImageToPointCloud<pcl::PointXYZ> d2c;
  d2c.setInputFrame (f);
  d2c.setOutputFrame (pcl::dss::PointFrame::UPRIGHT);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (auto _ : state) {
    d2c.compute (cloud);
    benchmark::DoNotOptimize (cloud.points.data ());
  }
  state.SetItemsProcessed (state.iterations () * 640 * 480);
}
BENCHMARK (BM_DepthToCloudXYZ)->Unit (benchmark::kMillisecond);

/** The PCL-free core (plain xyz array), what the GPU-side code and the trainers call. */
void
BM_DepthToPointsCore (benchmark::State& state)
{
  const pcl::dss::RGBDFrame f = syntheticFrame ();
  std::vector<float> xyz (3 * f.depth.size ());
  for (auto _ : state) {
    benchmark::DoNotOptimize (
        pcl::dss::depthToPoints (f.depth.data (), f.camera, pcl::dss::PointFrame::UPRIGHT, xyz.data (), 8.f));
    benchmark::ClobberMemory ();
  }
  state.SetItemsProcessed (state.iterations () * 640 * 480);
}
BENCHMARK (BM_DepthToPointsCore)->Unit (benchmark::kMillisecond);

/** Loading the real SUN RGB-D frame (561x427 depth PNG, JPEG colour, annotation) from ../shared/data; skipped when
 * it is absent ($DSS_DATA_DIR overrides the folder). */
void
BM_LoadSUNRGBDFrame (benchmark::State& state)
{
  const char* env = std::getenv ("DSS_DATA_DIR");
  const std::filesystem::path data
      = env ? std::filesystem::path (env) : std::filesystem::path (DSS_SOURCE_DIR) / ".." / "shared" / "data";
  const std::filesystem::path frame = data / "sunrgbd" / "b3do_img_0063";
  if (!std::filesystem::exists (frame)) {
    state.SkipWithError ("no SUN RGB-D test frame (set DSS_DATA_DIR)");
    return;
  }
  for (auto _ : state) {
    const pcl::dss::RGBDFrame f = pcl::dss::loadSUNRGBDFrame (frame.string ());
    benchmark::DoNotOptimize (f.depth.data ());
  }
}
BENCHMARK (BM_LoadSUNRGBDFrame)->Unit (benchmark::kMillisecond);

} // namespace
