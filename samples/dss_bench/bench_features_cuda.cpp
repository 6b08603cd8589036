/*
 * pcl_dss: benchmarks of pcl_dss_features_cuda (the CUDA TSDF) on a synthetic 640x480 frame. GPU time by CUDA
 * events after warm-up (manual time): the cell-grid build (sort of the points by cell) + the voxel kernel, with the
 * frame already on the device; the upload and the download are timed separately.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "bench_features_frame.h"

#include <pcl/dss/features/tsdf_cuda.h>

#include <benchmark/benchmark.h>
#include <algorithm>
#include <cuda_runtime_api.h>

namespace {

using namespace pcl::dss;

struct Events
{
  cudaEvent_t a = nullptr, b = nullptr;
  Events ()
  {
    cudaEventCreate (&a);
    cudaEventCreate (&b);
  }
  ~Events ()
  {
    cudaEventDestroy (a);
    cudaEventDestroy (b);
  }
  template <typename F>
  double
  seconds (F&& f)
  {
    cudaEventRecord (a, 0);
    f ();
    cudaEventRecord (b, 0);
    cudaEventSynchronize (b);
    float ms = 0.f;
    cudaEventElapsedTime (&ms, a, b);
    return ms * 1e-3;
  }
};

void
runBatch (benchmark::State& st, const TSDFGridVector& grids, const Eigen::Vector3i& dims, TSDFOptions opt)
{
  if (!TSDFCudaContext::deviceAvailable ()) {
    st.SkipWithError ("no CUDA device");
    return;
  }
  static const dss_bench_tsdf::Frame fr = dss_bench_tsdf::makeFrame ();
  TSDFCudaContext ctx;
  ctx.upload (fr.frame ());
  for (int w = 0; w < 3; ++w) // warm-up: module load, allocations
    ctx.run (grids, dims, opt);
  ctx.synchronize ();
  Events ev;
  for (auto _ : st)
    st.SetIterationTime (ev.seconds ([&] { ctx.run (grids, dims, opt); }));
  const double voxels = static_cast<double> (grids.size ()) * dims.x () * dims.y () * dims.z ();
  st.counters["voxels/s"] = benchmark::Counter (voxels, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["out_GB/s"] = benchmark::Counter (voxels * numChannels (opt.encoding) * (opt.half ? 2 : 4) * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
  st.SetLabel (encodingName (opt.encoding) + (opt.half ? " half" : " float") + " cell " +
               std::to_string (opt.cell_fraction).substr (0, 4) + (opt.batched_search ? " batched" : " row-wise"));
}

/** Scene volume 208 x 208 x 100 at 2.5 cm from the 640x480 frame. Args: encoding, half, cell edge in percent of the
 * truncation radius (TSDFOptions::cell_fraction; 50 is the default), batched search (1, the default) or row-wise. */
void
BM_TSDFCudaScene (benchmark::State& st)
{
  const VoxelGrid g = VoxelGrid::sceneDefault ();
  TSDFOptions opt;
  opt.encoding = static_cast<TSDFEncoding> (st.range (0));
  opt.half = st.range (1) != 0;
  opt.cell_fraction = static_cast<float> (st.range (2)) / 100.f;
  opt.batched_search = st.range (3) != 0;
  runBatch (st, {TSDFGrid::fromVoxelGrid (g)}, g.dims, opt);
}
BENCHMARK (BM_TSDFCudaScene)
    ->Args ({0, 0, 50, 1})
    ->Args ({0, 1, 50, 1})
    ->Args ({1, 0, 50, 1})
    ->Args ({2, 0, 50, 1})
    ->Args ({3, 1, 50, 1})
    ->Args ({0, 0, 50, 0})
    ->Args ({0, 0, 35, 1})
    ->Args ({0, 0, 70, 1})
    ->Args ({0, 0, 100, 1})
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (30);

/** N proposal boxes x 30^3, padded x1.25. Args: N, half, cell edge in percent of the median truncation radius,
 * batched search (1) or row-wise (0). */
void
BM_TSDFCudaBoxes (benchmark::State& st)
{
  static const dss_bench_tsdf::Frame fr = dss_bench_tsdf::makeFrame ();
  const Eigen::Vector3i dims (30, 30, 30);
  TSDFOptions opt;
  opt.half = st.range (1) != 0;
  opt.cell_fraction = static_cast<float> (st.range (2)) / 100.f;
  opt.batched_search = st.range (3) != 0;
  runBatch (st, gridsFromBoxes (dss_bench_tsdf::makeProposals (fr, static_cast<int> (st.range (0))), 1.25f, dims),
            dims, opt);
}
BENCHMARK (BM_TSDFCudaBoxes)
    ->Args ({2000, 0, 50, 1})
    ->Args ({2000, 1, 50, 1})
    ->Args ({200, 0, 50, 1})
    ->Args ({2000, 0, 50, 0})
    ->Args ({2000, 1, 50, 0})
    ->Args ({2000, 0, 35, 0})
    ->Args ({2000, 0, 25, 0})
    ->Args ({2000, 0, 35, 1})
    ->Args ({2000, 0, 70, 1})
    ->Args ({2000, 0, 100, 1})
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (20);

/** The 2000 boxes of BM_TSDFCudaBoxes sorted by voxel size and split into \a levels groups of equal count, one
 * call each (each call sizes its cells from its own boxes: cell edge = cell % x the group's median truncation
 * radius); the time is that of all the calls. Args: levels, cell edge in percent. */
void
BM_TSDFCudaBoxesLevels (benchmark::State& st)
{
  if (!TSDFCudaContext::deviceAvailable ()) {
    st.SkipWithError ("no CUDA device");
    return;
  }
  static const dss_bench_tsdf::Frame fr = dss_bench_tsdf::makeFrame ();
  const Eigen::Vector3i dims (30, 30, 30);
  TSDFOptions opt;
  opt.cell_fraction = static_cast<float> (st.range (1)) / 100.f;
  TSDFGridVector all = gridsFromBoxes (dss_bench_tsdf::makeProposals (fr, 2000), 1.25f, dims);
  std::sort (all.begin (), all.end (),
             [] (const TSDFGrid& a, const TSDFGrid& b) { return a.voxel_size.maxCoeff () < b.voxel_size.maxCoeff (); });
  const int levels = static_cast<int> (st.range (0));
  std::vector<TSDFGridVector> parts (levels);
  for (std::size_t i = 0; i < all.size (); ++i)
    parts[i * levels / all.size ()].push_back (all[i]);
  TSDFCudaContext ctx;
  ctx.upload (fr.frame ());
  auto runAll = [&] {
    for (const auto& p : parts)
      ctx.run (p, dims, opt);
  };
  for (int w = 0; w < 3; ++w)
    runAll ();
  ctx.synchronize ();
  Events ev;
  for (auto _ : st)
    st.SetIterationTime (ev.seconds (runAll));
  st.SetLabel (std::to_string (levels) + " levels, cell " + std::to_string (opt.cell_fraction).substr (0, 4));
}
BENCHMARK (BM_TSDFCudaBoxesLevels)
    ->ArgsProduct ({{1, 2, 4, 8}, {25, 35, 50}})
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (10);

/** Host -> device copy of the frame (640 x 480 points + colour), pageable memory. */
void
BM_TSDFCudaUpload (benchmark::State& st)
{
  if (!TSDFCudaContext::deviceAvailable ()) {
    st.SkipWithError ("no CUDA device");
    return;
  }
  static const dss_bench_tsdf::Frame fr = dss_bench_tsdf::makeFrame ();
  TSDFCudaContext ctx;
  ctx.upload (fr.frame ());
  Events ev;
  for (auto _ : st)
    st.SetIterationTime (ev.seconds ([&] { ctx.upload (fr.frame ()); }));
}
BENCHMARK (BM_TSDFCudaUpload)->UseManualTime ()->Unit (benchmark::kMillisecond)->Iterations (30);

} // namespace
