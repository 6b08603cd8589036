/*
 * pcl_dss: benchmarks of pcl_dss_common (3D IoU, NMS, anchors).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/common/nms.h>

#include <benchmark/benchmark.h>

#include <random>

namespace {

using pcl::dss::OrientedBox3D;

/** Boxes spread over the paper's scene volume (5.2 x 5.2 x 2.5 m) with sizes of the RPN anchors' range
 * (0.2 .. 2 m a side); yaw random (\a rotated) or a multiple of 90 degrees. */
std::vector<OrientedBox3D>
sceneBoxes (int n, unsigned seed, bool rotated)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<float> ux (-2.6f, 2.6f), uy (0.4f, 5.6f), uz (-1.5f, 1.0f), uh (0.1f, 1.0f),
      uyaw (-3.14159f, 3.14159f), us (0.f, 1.f);
  std::uniform_int_distribution<int> q (0, 3);
  std::vector<OrientedBox3D> b;
  b.reserve (n);
  for (int i = 0; i < n; ++i) {
    const float yaw = rotated ? uyaw (rng) : q (rng) * 1.5707963f;
    b.push_back (OrientedBox3D::fromYaw (Eigen::Vector3f (ux (rng), uy (rng), uz (rng)), yaw,
                                         Eigen::Vector3f (uh (rng), uh (rng), 0.5f * uh (rng)), 0, us (rng)));
  }
  return b;
}

void
BM_IoU3dPair (benchmark::State& state)
{
  const auto a = OrientedBox3D::fromYaw ({0, 0, 0}, 0.3f, {0.5f, 0.4f, 0.5f});
  const auto b = OrientedBox3D::fromYaw ({0.2f, 0.1f, 0.1f}, -0.5f, {0.6f, 0.3f, 0.4f});
  for (auto _ : state)
    benchmark::DoNotOptimize (pcl::dss::iou3d (a, b));
}
BENCHMARK (BM_IoU3dPair);

/** The acceptance benchmark: 2000 x 2000 rotated boxes (arg 0: threads, 0 = all). */
void
BM_IoU3dMatrix2000 (benchmark::State& state)
{
  const auto a = sceneBoxes (2000, 1, state.range (1) != 0), b = sceneBoxes (2000, 2, state.range (1) != 0);
  for (auto _ : state) {
    Eigen::MatrixXf m = pcl::dss::iou3dMatrix (a, b, static_cast<int> (state.range (0)));
    benchmark::DoNotOptimize (m.data ());
  }
  state.SetItemsProcessed (state.iterations () * 2000LL * 2000LL);
}
BENCHMARK (BM_IoU3dMatrix2000)
    ->ArgNames ({"threads", "rotated"})
    ->Args ({1, 1})
    ->Args ({0, 1})
    ->Args ({0, 0})
    ->Unit (benchmark::kMillisecond)
    ->UseRealTime ();

/** Greedy NMS of 20000 scene boxes at the RPN's threshold 0.35 (arg 1: rotated, arg 2: top_k). */
void
BM_Nms3d20000 (benchmark::State& state)
{
  const auto b = sceneBoxes (20000, 3, state.range (0) != 0);
  std::size_t kept = 0;
  for (auto _ : state) {
    auto k = pcl::dss::nms3d (b, 0.35f, static_cast<int> (state.range (1)));
    kept = k.size ();
    benchmark::DoNotOptimize (k.data ());
  }
  state.counters["kept"] = static_cast<double> (kept);
}
BENCHMARK (BM_Nms3d20000)
    ->ArgNames ({"rotated", "top_k"})
    ->Args ({1, -1})
    ->Args ({0, -1})
    ->Args ({1, 2000})
    ->Unit (benchmark::kMillisecond);

/** All 1,387,646 anchors of the paper as boxes in a room turned by 0.3 rad. */
void
BM_AnchorBoxes (benchmark::State& state)
{
  const pcl::dss::AnchorSet anchors;
  for (auto _ : state) {
    float s = 0.f;
    for (std::size_t i = 0; i < anchors.numAnchors (); ++i)
      s += anchors.box (i, 0.3f).centroid.x ();
    benchmark::DoNotOptimize (s);
  }
  state.SetItemsProcessed (state.iterations () * static_cast<long long> (anchors.numAnchors ()));
}
BENCHMARK (BM_AnchorBoxes)->Unit (benchmark::kMillisecond);

} // namespace
