/*
 * pcl_dss: tests of pcl/dss/features/tsdf_cuda.h: the CUDA TSDF equals the CPU core (no PCL; skips without a GPU).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tsdf_test_utils.h"

#include <cuda_runtime_api.h>
#include <dss_test_utils.h>

#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_cuda.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/memory.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <thread>

using namespace pcl::dss;
using namespace pcl::dss::test;

namespace {

/** Max |gpu - cpu| over all values, and the number of values differing by more than \a tol. */
std::pair<double, std::size_t>
compare (const TSDFVolume& gpu, const TSDFVolume& cpu, double tol_abs, double tol_rel)
{
  EXPECT_EQ (gpu.size (), cpu.size ());
  double mx = 0.0;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < std::min (gpu.size (), cpu.size ()); ++i) {
    const double a = gpu.at (i), b = cpu.at (i);
    const double d = std::abs (a - b);
    if (!(d <= tol_abs + tol_rel * std::abs (b)))
      ++bad;
    mx = std::max (mx, std::isnan (d) ? 1e30 : d);
  }
  return {mx, bad};
}

/** The small scene grid of these tests: 64 x 72 x 40 voxels of 5 cm over the synthetic frames. */
VoxelGrid
smallSceneGrid ()
{
  VoxelGrid vg;
  vg.voxel_size = 0.05f;
  vg.dims = Eigen::Vector3i (64, 72, 40);
  vg.origin = Eigen::Vector3f (-1.6f, 0.3f, -1.4f);
  return vg;
}

/** One TSDF call of a test: a frame, its grids and options. */
struct TSDFCall
{
  const SyntheticFrame* s;
  TSDFGridVector grids;
  Eigen::Vector3i dims;
  TSDFOptions opt;
};

TSDFOptions
optionsOf (TSDFEncoding enc, bool half = false, TSDFCudaSearch search = TSDFCudaSearch::AUTO)
{
  TSDFOptions o;
  o.encoding = enc;
  o.half = half;
  o.cuda_search = search;
  return o;
}

/** Four calls of mixed kinds over two frames of different sizes: boxes (directional), the small scene grid
 * (directional + rgb, single) and boxes again, so that a context running them in turn regrows and reuses its
 * buffers. Not copyable: the calls point at the frames. */
struct MixedCalls
{
  SyntheticFrame big, small;
  std::vector<TSDFCall> calls;

  explicit MixedCalls (unsigned seed)
      : big (makeSyntheticFrame (160, 120, seed)), small (makeSyntheticFrame (64, 48, seed + 1))
  {
    std::mt19937 rng (seed);
    const VoxelGrid vg = smallSceneGrid ();
    const Eigen::Vector3i bdims (30, 30, 30);
    calls = {{&big, gridsFromBoxes (randomBoxes (big.points, 80, rng), 1.25f, bdims), bdims,
              optionsOf (TSDFEncoding::DIRECTIONAL)},
             {&small, {TSDFGrid::fromVoxelGrid (vg, 0.2f)}, vg.dims, optionsOf (TSDFEncoding::DIRECTIONAL_RGB)},
             {&big, {TSDFGrid::fromVoxelGrid (vg, 0.2f)}, vg.dims, optionsOf (TSDFEncoding::SINGLE)},
             {&small, gridsFromBoxes (randomBoxes (small.points, 70, rng), 1.25f, bdims), bdims,
              optionsOf (TSDFEncoding::DIRECTIONAL)}};
  }
  MixedCalls (const MixedCalls&) = delete;
  MixedCalls&
  operator= (const MixedCalls&)
      = delete;
};

/** The bytes of a volume's storage (float or half). */
std::vector<unsigned char>
storageBytes (const TSDFVolume& v)
{
  const void* p = v.half ? static_cast<const void*> (v.half_data.data ()) : static_cast<const void*> (v.data.data ());
  const std::size_t n = v.half ? v.half_data.size () * 2 : v.data.size () * 4;
  const auto* b = static_cast<const unsigned char*> (p);
  return std::vector<unsigned char> (b, b + n);
}

} // namespace

TEST (TSDFCuda, NoDeviceIsReportedNotCrashed)
{
  // Works with and without a GPU: deviceAvailable never throws, and a context throws a clear error without one.
  if (TSDFCudaContext::deviceAvailable ()) {
    EXPECT_NO_THROW (TSDFCudaContext ());
  } else {
    EXPECT_THROW (TSDFCudaContext (), pcl::dss::Exception);
  }
}

class TSDFCudaEncodings : public ::testing::TestWithParam<std::tuple<TSDFEncoding, bool>>
{
};

TEST_P (TSDFCudaEncodings, SceneAndBoxesEqualCPU)
{
  DSS_SKIP_WITHOUT_GPU ();
  const TSDFEncoding enc = std::get<0> (GetParam ());
  const bool half = std::get<1> (GetParam ());
  const unsigned seed = testSeed (77);
  const SyntheticFrame s = makeSyntheticFrame (160, 120, seed);
  // a second frame whose result pre-fills the device's output buffer (same size, so the buffer is reused): a voxel
  // the kernel failed to write would keep the other frame's value and show up as a difference
  const SyntheticFrame other = makeSyntheticFrame (160, 120, seed + 1000);
  std::mt19937 rng (seed);
  TSDFOptions opt;
  opt.encoding = enc;
  opt.half = half;
  TSDFCudaContext ctx;

  // scene grid (room-turned) and a batch of boxes, poisoned outputs in between
  const VoxelGrid vg = smallSceneGrid ();
  const TSDFGridVector scene = {TSDFGrid::fromVoxelGrid (vg, 0.2f)};
  const Eigen::Vector3i bdims (30, 30, 30);
  const TSDFGridVector boxes = gridsFromBoxes (randomBoxes (s.points, 50, rng), 1.25f, bdims);
  const TSDFGridVector* grids[2] = {&scene, &boxes};
  const Eigen::Vector3i dims[2] = {vg.dims, bdims};
  const char* name[2] = {"scene", "boxes"};
  // the CPU reference once per grid (the CPU ignores cuda_search); some scene voxels must be near a surface and
  // some behind, or the test says little
  TSDFVolume cpu[2];
  for (int which = 0; which < 2; ++which)
    computeTSDF (s.frame (), *grids[which], dims[which], opt, cpu[which]);
  std::size_t neg = 0, near = 0;
  for (std::size_t i = 0; i < cpu[0].voxelsPerGrid (); ++i) {
    const float v = cpu[0].at (i);
    neg += v < 0.f;
    near += std::abs (v) < cpu[0].truncation;
  }
  EXPECT_GT (neg, 0u);
  EXPECT_GT (near, 0u);
  // both CUDA searches: z order and row-wise
  for (const TSDFCudaSearch search : {TSDFCudaSearch::Z_ORDER, TSDFCudaSearch::ROWS})
    for (int which = 0; which < 2; ++which) {
      opt.cuda_search = search;
      const TSDFVolume& ref = cpu[which];
      TSDFVolume gpu, poison;
      ctx.upload (other.frame ());
      ctx.run (*grids[which], dims[which], opt);
      ctx.download (poison);
      ctx.upload (s.frame ());
      ctx.run (*grids[which], dims[which], opt);
      ctx.download (gpu);
      // the poison must differ from the answer in a good share of the values, or it proves nothing
      std::size_t differ = 0;
      for (std::size_t i = 0; i < ref.size (); ++i)
        differ += poison.at (i) != ref.at (i);
      EXPECT_GT (differ, ref.size () / 100) << "the poison frame gives nearly the same volume";
      ASSERT_EQ (gpu.half, half);
      ASSERT_EQ (gpu.channels, ref.channels);
      ASSERT_EQ (gpu.size (), ref.size ());
      // float: the same arithmetic (shared code, no FMA) -> within 1e-4 voxel units; half: both round the same float
      const auto r = half ? compare (gpu, ref, 1e-3, 1e-3) : compare (gpu, ref, 1e-4, 0.0);
      const bool z = search == TSDFCudaSearch::Z_ORDER;
      EXPECT_EQ (r.second, 0u) << name[which] << (z ? ", z order" : ", row-wise") << ": max abs diff " << r.first
                               << " seed " << seed;
      if (z)
        RecordProperty (std::string ("max_abs_diff_") + name[which], std::to_string (r.first));
    }
}

INSTANTIATE_TEST_SUITE_P (All, TSDFCudaEncodings,
                          ::testing::Combine (::testing::Values (TSDFEncoding::DIRECTIONAL,
                                                                 TSDFEncoding::PROJECTIVE_DIRECTIONAL,
                                                                 TSDFEncoding::SINGLE, TSDFEncoding::DIRECTIONAL_RGB),
                                              ::testing::Bool ()),
                          [] (const ::testing::TestParamInfo<std::tuple<TSDFEncoding, bool>>& i) {
                            return encodingName (std::get<0> (i.param)) + (std::get<1> (i.param) ? "_half" : "_float");
                          });

TEST (TSDFCuda, FullSizeSceneGridEqualsCPU)
{
  DSS_SKIP_WITHOUT_GPU ();
  const SyntheticFrame s = makeSyntheticFrame (640, 480, testSeed (88));
  const VoxelGrid vg = VoxelGrid::sceneDefault ();
  const TSDFGridVector grids = {TSDFGrid::fromVoxelGrid (vg)};
  TSDFOptions opt;
  TSDFVolume cpu, gpu;
  computeTSDF (s.frame (), grids, vg.dims, opt, cpu);
  computeTSDFCuda (s.frame (), grids, vg.dims, opt, gpu);
  const auto r = compare (gpu, cpu, 1e-4, 0.0);
  EXPECT_EQ (r.second, 0u) << "max abs diff " << r.first;
}

TEST (TSDFCuda, TwoThousandBoxesInOneCallEqualCPU)
{
  // N = 2000 proposals in one launch (the RPN's count), small grids so that the CPU reference stays fast
  DSS_SKIP_WITHOUT_GPU ();
  const unsigned seed = testSeed (99);
  const SyntheticFrame s = makeSyntheticFrame (320, 240, seed);
  std::mt19937 rng (seed);
  const Eigen::Vector3i dims (8, 8, 8);
  const TSDFGridVector grids = gridsFromBoxes (randomBoxes (s.points, 2000, rng), 1.25f, dims);
  for (const bool half : {false, true}) {
    TSDFOptions opt;
    opt.half = half;
    TSDFVolume cpu, gpu;
    computeTSDF (s.frame (), grids, dims, opt, cpu);
    computeTSDFCuda (s.frame (), grids, dims, opt, gpu);
    ASSERT_EQ (gpu.numGrids (), 2000u);
    const auto r = half ? compare (gpu, cpu, 1e-3, 1e-3) : compare (gpu, cpu, 1e-4, 0.0);
    const char* name = half ? "half" : "float";
    EXPECT_EQ (r.second, 0u) << name << ": max abs diff " << r.first << " seed " << seed;
    RecordProperty (std::string ("max_abs_diff_") + name, std::to_string (r.first));
    // many boxes must hold surface voxels, or equality says little
    std::size_t boxes_near = 0;
    for (std::size_t g = 0; g < cpu.numGrids (); ++g) {
      bool any = false;
      for (std::size_t i = cpu.index (g, 0, 0, 0, 0); i < cpu.index (g, 1, 0, 0, 0) && !any; ++i)
        any = std::abs (cpu.at (i)) < cpu.truncation;
      boxes_near += any;
    }
    EXPECT_GT (boxes_near, 200u);
  }
}

TEST (TSDFCuda, GridShapesEqualCPU)
{
  // the voxel-to-thread maps of the kernel (VoxelMap): 2 or more short columns per warp with a half-used last warp,
  // columns longer than a warp, a column of 31 voxels, and shapes that keep one voxel per thread; each with both
  // CUDA searches
  DSS_SKIP_WITHOUT_GPU ();
  const unsigned seed = testSeed (111);
  const SyntheticFrame s = makeSyntheticFrame (160, 120, seed);
  std::mt19937 rng (seed);
  const TSDFGridVector boxes = gridsFromBoxes (randomBoxes (s.points, 65, rng), 1.25f, Eigen::Vector3i (5, 7, 16));
  TSDFCudaContext ctx;
  ctx.upload (s.frame ());
  for (const Eigen::Vector3i& dims :
       {Eigen::Vector3i (5, 7, 16), Eigen::Vector3i (3, 4, 64), Eigen::Vector3i (4, 3, 31), Eigen::Vector3i (6, 5, 11),
        Eigen::Vector3i (3, 3, 40), Eigen::Vector3i (3, 5, 1)})
    for (const TSDFCudaSearch search : {TSDFCudaSearch::Z_ORDER, TSDFCudaSearch::ROWS}) {
      TSDFOptions opt;
      opt.cuda_search = search;
      TSDFVolume cpu, gpu;
      computeTSDF (s.frame (), boxes, dims, opt, cpu);
      ctx.run (boxes, dims, opt);
      ctx.download (gpu);
      const auto r = compare (gpu, cpu, 1e-4, 0.0);
      EXPECT_EQ (r.second, 0u) << "dims " << dims.transpose ()
                               << (search == TSDFCudaSearch::Z_ORDER ? " z order" : " rows") << ": max abs diff "
                               << r.first << " seed " << seed;
      std::size_t near = 0;
      for (std::size_t i = 0; i < cpu.size (); ++i)
        near += std::abs (cpu.at (i)) < cpu.truncation;
      EXPECT_GT (near, cpu.size () / 50) << "dims " << dims.transpose () << ": too few voxels near a surface";
    }
}

TEST (TSDFCuda, WorkspaceContextReusedAcrossFramesEqualsCPU)
{
  // computeTSDFCuda with a workspace (TSDFEstimation's CUDA path): one context for a loop over frames of different
  // sizes, grids and encodings; each result equals the CPU, so nothing of an earlier call (points, cells, outputs)
  // leaks into a later one
  DSS_SKIP_WITHOUT_GPU ();
  const unsigned seed = testSeed (131);
  const MixedCalls mixed (seed);
  const std::vector<TSDFCall>& calls = mixed.calls;
  TSDFWorkspace ws;
  const void* ctx = nullptr;
  for (std::size_t c = 0; c < calls.size (); ++c) {
    const TSDFOptions& opt = calls[c].opt;
    TSDFVolume cpu, gpu;
    computeTSDF (calls[c].s->frame (), calls[c].grids, calls[c].dims, opt, cpu);
    computeTSDFCuda (calls[c].s->frame (), calls[c].grids, calls[c].dims, opt, gpu, ws);
    ASSERT_TRUE (ws.deviceContext ());
    if (c == 0)
      ctx = ws.deviceContext ().get ();
    EXPECT_EQ (ws.deviceContext ().get (), ctx) << "call " << c << ": a new context";
    const auto r = compare (gpu, cpu, 1e-4, 0.0);
    EXPECT_EQ (r.second, 0u) << "call " << c << ": max abs diff " << r.first << " seed " << seed;
  }
  ws.release ();
  EXPECT_FALSE (ws.deviceContext ());
}

TEST (TSDFCuda, DeviceResultEqualsDownload)
{
  // the result read in place on the device (for the nets) is the downloaded result, byte for byte, in float and half
  DSS_SKIP_WITHOUT_GPU ();
  const unsigned seed = testSeed (141);
  std::mt19937 rng (seed);
  const SyntheticFrame s = makeSyntheticFrame (160, 120, seed);
  const Eigen::Vector3i dims (30, 30, 30);
  const TSDFGridVector boxes = gridsFromBoxes (randomBoxes (s.points, 70, rng), 1.25f, dims);
  TSDFCudaContext ctx;
  EXPECT_EQ (ctx.resultBytes (), 0u);
  EXPECT_THROW (ctx.deviceResult (), InvalidInput);
  ctx.upload (s.frame ());
  EXPECT_THROW (ctx.deviceResult (), InvalidInput);
  for (const bool half : {true, false}) {
    TSDFOptions opt;
    opt.half = half;
    ctx.run (boxes, dims, opt);
    const void* dev = ctx.deviceResult ();
    ASSERT_NE (dev, nullptr);
    TSDFVolume out;
    ctx.download (out);
    const std::size_t bytes = half ? out.half_data.size () * 2 : out.data.size () * 4;
    ASSERT_EQ (ctx.resultBytes (), bytes);
    std::vector<unsigned char> host (bytes), want (bytes);
    ASSERT_EQ (cudaMemcpy (host.data (), dev, bytes, cudaMemcpyDeviceToHost), cudaSuccess);
    std::memcpy (want.data (), half ? static_cast<const void*> (out.half_data.data ()) : out.data.data (), bytes);
    EXPECT_TRUE (host == want) << (half ? "half" : "float");
  }
}

TEST (TSDFCuda, InvalidInputThrows)
{
  DSS_SKIP_WITHOUT_GPU ();
  const SyntheticFrame s = makeSyntheticFrame (32, 24, 5);
  TSDFCudaContext ctx;
  TSDFVolume out;
  EXPECT_THROW (ctx.run ({TSDFGrid ()}, Eigen::Vector3i (4, 4, 4), TSDFOptions ()), InvalidInput); // no frame
  EXPECT_THROW (ctx.download (out), InvalidInput);
  std::vector<float> nan (s.points.size (), std::numeric_limits<float>::quiet_NaN ());
  TSDFFrame f = s.frame ();
  f.points = nan.data ();
  EXPECT_THROW (ctx.upload (f), InvalidInput);
  ctx.upload (s.frame ());
  TSDFGrid bad;
  bad.voxel_size.x () = 0.f;
  EXPECT_THROW (ctx.run ({bad}, Eigen::Vector3i (4, 4, 4), TSDFOptions ()), InvalidInput);
  EXPECT_THROW (ctx.run ({TSDFGrid ()}, Eigen::Vector3i (0, 4, 4), TSDFOptions ()), InvalidInput);
}

TEST (TSDFCuda, RunsOnTheGivenGpuContext)
{
  DSS_SKIP_WITHOUT_GPU ();
  const gpu::Context::Ptr g = gpu::Context::create ();
  TSDFCudaContext a (g), b;
  EXPECT_EQ (a.context (), g);
  ASSERT_TRUE (b.context ());
  EXPECT_NE (b.context (), g) << "a context made without one must have its own";
  EXPECT_NE (b.context ()->stream (), g->stream ());
  EXPECT_THROW (a.deviceResultAsync (), InvalidInput);
}

TEST (TSDFCuda, TwoContextsOnTwoThreadsEqualCPU)
{
  // two TSDFCudaContexts on two gpu::Contexts of one device, driven from two threads at once, each alternating two
  // calls of the mixed set (frames of two sizes, scene grid and boxes, four encodings; thread 1 in half) for several
  // rounds, so their buffers regrow while the other stream runs: every result equals the CPU's, so neither
  // context's work touches the other's buffers or waits on the wrong stream (compute-sanitizer racecheck runs this
  // on the GPU)
  DSS_SKIP_WITHOUT_GPU ();
  const unsigned seed = testSeed (151);
  const MixedCalls mixed (seed);
  std::vector<TSDFCall> calls = mixed.calls;
  for (std::size_t c = 0; c < calls.size (); ++c)
    calls[c].opt.half = c % 2 == 1; // thread w runs calls w and w + 2
  std::vector<TSDFVolume> cpu (calls.size ());
  for (std::size_t c = 0; c < calls.size (); ++c)
    computeTSDF (calls[c].s->frame (), calls[c].grids, calls[c].dims, calls[c].opt, cpu[c]);
  const gpu::Context::Ptr gctx[2] = {gpu::Context::create (), gpu::Context::create ()};
  ASSERT_NE (gctx[0]->stream (), gctx[1]->stream ());
  constexpr int kRounds = 6;
  std::vector<TSDFVolume> results[2];
  std::string errors[2];
  std::atomic<int> ready{0};
  auto work = [&] (int w) {
    try {
      TSDFCudaContext ctx (gctx[w]);
      ++ready;
      while (ready.load () < 2) // start together, so the two streams' work overlaps
        std::this_thread::yield ();
      for (int r = 0; r < kRounds; ++r) {
        const TSDFCall& j = calls[w + 2 * (r % 2)];
        ctx.upload (j.s->frame ());
        ctx.run (j.grids, j.dims, j.opt);
        results[w].emplace_back ();
        ctx.download (results[w].back ());
      }
    } catch (const std::exception& e) {
      errors[w] = e.what ();
      ++ready;
    }
  };
  std::thread t0 (work, 0), t1 (work, 1);
  t0.join ();
  t1.join ();
  for (int w = 0; w < 2; ++w) {
    ASSERT_TRUE (errors[w].empty ()) << "thread " << w << ": " << errors[w];
    ASSERT_EQ (results[w].size (), static_cast<std::size_t> (kRounds));
    for (int r = 0; r < kRounds; ++r) {
      const std::size_t c = w + 2 * (r % 2);
      const TSDFVolume& g = results[w][r];
      const auto d = calls[c].opt.half ? compare (g, cpu[c], 1e-3, 1e-3) : compare (g, cpu[c], 1e-4, 0.0);
      EXPECT_EQ (d.second, 0u) << "thread " << w << " round " << r << " (call " << c << "): max abs diff " << d.first
                               << " seed " << seed;
    }
  }
}

TEST (TSDFCuda, ConsumerOnTheSameStreamReadsDeviceResultAsync)
{
  // a GPU consumer (as the RPN will be) reads the result in stream order without a host wait: copies queued right
  // after run on the same gpu::Context's stream, and on a second context made to wait for the first, hold the bytes
  // the download gives. The result buffer first holds another frame's result of the same size, so a copy that ran
  // ahead of the voxel kernel would show.
  DSS_SKIP_WITHOUT_GPU ();
  const unsigned seed = testSeed (161);
  std::mt19937 rng (seed);
  const SyntheticFrame s = makeSyntheticFrame (160, 120, seed), other = makeSyntheticFrame (160, 120, seed + 1000);
  const Eigen::Vector3i dims (30, 30, 30);
  const TSDFGridVector boxes = gridsFromBoxes (randomBoxes (s.points, 400, rng), 1.25f, dims);
  const gpu::Context::Ptr g = gpu::Context::create (), g2 = gpu::Context::create ();
  TSDFCudaContext ctx (g);
  for (const bool half : {true, false}) {
    TSDFOptions opt;
    opt.half = half;
    TSDFVolume poison, want;
    ctx.upload (other.frame ());
    ctx.run (boxes, dims, opt);
    ctx.download (poison);
    const std::size_t bytes = ctx.resultBytes ();
    gpu::DeviceBuffer same (bytes, "the consumer's copy"), second (bytes, "the second context's copy");
    ctx.upload (s.frame ());
    ctx.run (boxes, dims, opt);
    ASSERT_EQ (ctx.resultBytes (), bytes);
    const void* dev = ctx.deviceResultAsync ();
    ASSERT_EQ (cudaMemcpyAsync (same.data (), dev, bytes, cudaMemcpyDeviceToDevice, g->stream ()), cudaSuccess);
    g2->waitFor (*g);
    ASSERT_EQ (cudaMemcpyAsync (second.data (), dev, bytes, cudaMemcpyDeviceToDevice, g2->stream ()), cudaSuccess);
    g2->synchronize ("test");
    ctx.download (want);
    const std::vector<unsigned char> ref = storageBytes (want), bad = storageBytes (poison);
    ASSERT_EQ (ref.size (), bytes);
    EXPECT_NE (ref, bad) << "the poison frame gives the same bytes: the test proves nothing";
    std::vector<unsigned char> got (bytes), got2 (bytes);
    ASSERT_EQ (cudaMemcpy (got.data (), same.data (), bytes, cudaMemcpyDeviceToHost), cudaSuccess);
    ASSERT_EQ (cudaMemcpy (got2.data (), second.data (), bytes, cudaMemcpyDeviceToHost), cudaSuccess);
    EXPECT_TRUE (got == ref) << (half ? "half" : "float") << ": same stream";
    EXPECT_TRUE (got2 == ref) << (half ? "half" : "float") << ": second context after waitFor";
  }
}
