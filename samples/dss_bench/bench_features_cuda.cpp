/*
 * pcl_dss: benchmarks of pcl_dss_features_cuda (the CUDA TSDF) on a synthetic 640x480 frame. GPU time by CUDA
 * events after warm-up (manual time): the cell-grid build (sort of the points by cell) + the voxel kernel, with the
 * frame already on the device; the upload and the download are timed separately.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "bench_features_frame.h"

#include <pcl/dss/features/tsdf_cuda.h>

#include <benchmark/benchmark.h>
#include <cuda_runtime_api.h>

namespace {

using namespace pcl::dss;

/** GPU time of the work a callable queues on \a stream (events on that stream). */
struct Events
{
  cudaStream_t stream;
  cudaEvent_t a = nullptr, b = nullptr;
  explicit Events (cudaStream_t s) : stream (s)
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
    cudaEventRecord (a, stream);
    f ();
    cudaEventRecord (b, stream);
    cudaEventSynchronize (b);
    float ms = 0.f;
    cudaEventElapsedTime (&ms, a, b);
    return ms * 1e-3;
  }
};

/** Skips the benchmark (true) on a machine without a CUDA device. */
bool
skipWithoutDevice (benchmark::State& st)
{
  if (TSDFCudaContext::deviceAvailable ())
    return false;
  st.SkipWithError ("no CUDA device");
  return true;
}

void
runBatch (benchmark::State& st, const TSDFGridVector& grids, const Eigen::Vector3i& dims, TSDFOptions opt)
{
  if (skipWithoutDevice (st))
    return;
  const dss_bench_tsdf::Frame& fr = dss_bench_tsdf::benchFrame ();
  TSDFCudaContext ctx;
  ctx.upload (fr.frame ());
  for (int w = 0; w < 3; ++w) // warm-up: module load, allocations
    ctx.run (grids, dims, opt);
  ctx.synchronize ();
  Events ev (ctx.context ()->stream ());
  for (auto _ : st)
    st.SetIterationTime (ev.seconds ([&] { ctx.run (grids, dims, opt); }));
  const double voxels = static_cast<double> (grids.size ()) * dims.x () * dims.y () * dims.z ();
  st.counters["voxels/s"] = benchmark::Counter (voxels, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["out_GB/s"] = benchmark::Counter (voxels * numChannels (opt.encoding) * (opt.half ? 2 : 4) * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
  st.SetLabel (encodingName (opt.encoding) + (opt.half ? " half" : " float") + " cell "
               + (opt.cell_fraction == 0.f ? std::string ("auto") : std::to_string (opt.cell_fraction).substr (0, 4))
               + (opt.cuda_search == TSDFCudaSearch::Z_ORDER ? " z-order"
                  : opt.cuda_search == TSDFCudaSearch::ROWS  ? " row-wise"
                                                             : " auto"));
}

/** Search argument of the benchmarks: 0 row-wise, 2 z order, 3 automatic (the default: z order for 64 grids or
 * more, else row-wise). 1 is unused (it was a search since removed): the names of the other cases stay those of
 * older builds, so that A/B runs compare them by name. */
void
setSearch (TSDFOptions& opt, long long arg)
{
  opt.cuda_search = arg == 0 ? TSDFCudaSearch::ROWS : arg == 2 ? TSDFCudaSearch::Z_ORDER : TSDFCudaSearch::AUTO;
}

/** Scene volume 208 x 208 x 100 at 2.5 cm from the 640x480 frame. Args: encoding, half, cell edge in percent of the
 * truncation radius (TSDFOptions::cell_fraction; 0 = automatic, the default: 50 for a scene grid), search (setSearch;
 * 3, automatic, is the default: row-wise here). */
void
BM_TSDFCudaScene (benchmark::State& st)
{
  const VoxelGrid g = VoxelGrid::sceneDefault ();
  TSDFOptions opt;
  opt.encoding = static_cast<TSDFEncoding> (st.range (0));
  opt.half = st.range (1) != 0;
  opt.cell_fraction = static_cast<float> (st.range (2)) / 100.f;
  setSearch (opt, st.range (3));
  runBatch (st, {TSDFGrid::fromVoxelGrid (g)}, g.dims, opt);
}
BENCHMARK (BM_TSDFCudaScene)
    ->Args ({0, 0, 0, 3})
    ->Args ({0, 1, 0, 3})
    ->Args ({1, 0, 0, 3})
    ->Args ({2, 0, 0, 3})
    ->Args ({3, 1, 0, 3})
    ->Args ({0, 0, 0, 2})
    ->Args ({0, 0, 35, 0})
    ->Args ({0, 0, 100, 0})
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (30);

/** N proposal boxes x 30^3, padded x1.25. Args: N, half, cell edge in percent of the median truncation radius (0 =
 * automatic, the default: 25 from 64 boxes on), search (setSearch; 3, automatic, is the default: z order here). */
void
BM_TSDFCudaBoxes (benchmark::State& st)
{
  const Eigen::Vector3i dims (30, 30, 30);
  TSDFOptions opt;
  opt.half = st.range (1) != 0;
  opt.cell_fraction = static_cast<float> (st.range (2)) / 100.f;
  setSearch (opt, st.range (3));
  runBatch (st, dss_bench_tsdf::proposalGrids (static_cast<int> (st.range (0)), dims), dims, opt);
}
BENCHMARK (BM_TSDFCudaBoxes)
    ->Args ({2000, 0, 0, 3})
    ->Args ({2000, 1, 0, 3})
    ->Args ({200, 0, 0, 3})
    ->Args ({2000, 0, 0, 0})
    ->Args ({2000, 0, 50, 0})
    ->Args ({2000, 0, 50, 2})
    ->Args ({2000, 0, 35, 2})
    ->Args ({2000, 0, 20, 2})
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (20);

/** Host -> device copy of the frame (640 x 480 points + colour), pageable memory. */
void
BM_TSDFCudaUpload (benchmark::State& st)
{
  if (skipWithoutDevice (st))
    return;
  const dss_bench_tsdf::Frame& fr = dss_bench_tsdf::benchFrame ();
  TSDFCudaContext ctx;
  ctx.upload (fr.frame ());
  Events ev (ctx.context ()->stream ());
  for (auto _ : st)
    st.SetIterationTime (ev.seconds ([&] { ctx.upload (fr.frame ()); }));
}
BENCHMARK (BM_TSDFCudaUpload)->UseManualTime ()->Unit (benchmark::kMillisecond)->Iterations (30);

/** The case of the result benchmarks (download, compute with a workspace). Args: N (0: the scene grid, else N
 * proposal boxes x 30^3), half. */
struct ResultCase
{
  TSDFGridVector grids;
  Eigen::Vector3i dims;
  TSDFOptions opt;

  explicit ResultCase (const benchmark::State& st)
  {
    if (st.range (0) == 0) {
      const VoxelGrid g = VoxelGrid::sceneDefault ();
      grids = {TSDFGrid::fromVoxelGrid (g)};
      dims = g.dims;
    } else {
      dims = Eigen::Vector3i (30, 30, 30);
      grids = dss_bench_tsdf::proposalGrids (static_cast<int> (st.range (0)), dims);
    }
    opt.half = st.range (1) != 0;
  }
};

/** Device -> host copy of a result into a TSDFVolume already of its size (pageable memory, as TSDFEstimation
 * gets it). Args: ResultCase. */
void
BM_TSDFCudaDownload (benchmark::State& st)
{
  if (skipWithoutDevice (st))
    return;
  const ResultCase c (st);
  TSDFCudaContext ctx;
  ctx.upload (dss_bench_tsdf::benchFrame ().frame ());
  ctx.run (c.grids, c.dims, c.opt);
  TSDFVolume out;
  ctx.download (out); // allocates and faults in the host side once
  Events ev (ctx.context ()->stream ());
  for (auto _ : st)
    st.SetIterationTime (ev.seconds ([&] { ctx.download (out); }));
  st.counters["GB/s"] = benchmark::Counter (static_cast<double> (ctx.resultBytes ()) * 1e-9,
                                            benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK (BM_TSDFCudaDownload)
    ->Args ({0, 0})
    ->Args ({2000, 0})
    ->Args ({2000, 1})
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (10);

/** What a TSDFEstimation on CUDA costs a frame after the first (computeTSDFCuda with a kept workspace: validation,
 * upload, cell grid, voxels, download into a volume of the same size). Args: ResultCase. */
void
BM_TSDFCudaComputeWorkspace (benchmark::State& st)
{
  if (skipWithoutDevice (st))
    return;
  const ResultCase c (st);
  const TSDFFrame frame = dss_bench_tsdf::benchFrame ().frame ();
  TSDFWorkspace ws;
  TSDFVolume out;
  for (int w = 0; w < 2; ++w)
    computeTSDFCuda (frame, c.grids, c.dims, c.opt, out, ws);
  Events ev (static_cast<TSDFCudaContext*> (ws.deviceContext ().get ())->context ()->stream ());
  for (auto _ : st)
    st.SetIterationTime (ev.seconds ([&] { computeTSDFCuda (frame, c.grids, c.dims, c.opt, out, ws); }));
}
BENCHMARK (BM_TSDFCudaComputeWorkspace)
    ->Args ({0, 0})
    ->Args ({2000, 1})
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (10);

} // namespace
