/*
 * pcl_dss: benchmarks of pcl_dss_synthetic (scene generation, ray casting, the depth sensor model).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/synthetic/scene_generator.h>
#include <pcl/dss/synthetic/sensor_model.h>

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

namespace {

using pcl::dss::SyntheticSceneGenerator;

/** one whole scene (layout, 16 camera candidates, ray casting with shading, sensor model, ground truth) per
 * iteration; arg: sensor (0 kv1, 1 kv2, 2 xtion, 3 realsense) at SUN RGB-D's image size */
void
BM_SyntheticScene (benchmark::State& state)
{
  SyntheticSceneGenerator::Params p;
  p.seed = 1;
  p.sensor = static_cast<SyntheticSceneGenerator::SensorMix> (state.range (0));
  const SyntheticSceneGenerator gen (p);
  std::uint64_t k = 0, pixels = 0;
  for (auto _ : state) {
    pcl::dss::SyntheticSceneInfo info;
    const pcl::dss::RGBDFrame f = gen.generate (k++ % 16, &info); // 16 fixed scenes, in turn
    pixels += f.depth.size ();
    benchmark::DoNotOptimize (f.depth.data ());
  }
  state.counters["scenes/s"]
      = benchmark::Counter (static_cast<double> (state.iterations ()), benchmark::Counter::kIsRate);
  state.counters["Mpixel/s"] = benchmark::Counter (pixels * 1e-6, benchmark::Counter::kIsRate);
}
BENCHMARK (BM_SyntheticScene)->Arg (0)->Arg (1)->Arg (2)->Arg (3)->Unit (benchmark::kMillisecond);

/** the depth sensor model alone on a 640 x 480 slanted plane (1 - 5 m) */
void
BM_DepthSensorModel (benchmark::State& state)
{
  const auto type = static_cast<pcl::dss::SensorType> (state.range (0));
  const pcl::dss::DepthSensorModel m = pcl::dss::DepthSensorModel::preset (type);
  const int W = 640, H = 480;
  std::vector<float> depth (W * H), cosi (W * H);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      depth[v * W + u] = 1.f + 4.f * u / W;
      cosi[v * W + u] = 0.2f + 0.8f * v / H;
    }
  pcl::dss::IdealDepthInput in;
  in.width = W;
  in.height = H;
  in.depth = depth.data ();
  in.cos_incidence = cosi.data ();
  std::vector<float> out;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    pcl::dss::simulateDepthSensor (m, in, seed++, out);
    benchmark::DoNotOptimize (out.data ());
  }
  state.counters["Mpixel/s"] = benchmark::Counter (state.iterations () * W * H * 1e-6, benchmark::Counter::kIsRate);
}
BENCHMARK (BM_DepthSensorModel)->Arg (0)->Arg (1)->Unit (benchmark::kMillisecond);

} // namespace
