/*
 * pcl_dss: benchmarks of the CUDA backend of pcl_dss_nets (compiled into dss_bench when pcl_dss_nets_cuda
 * exists).
 *
 * BM_NetsCudaRpnForward/<dtype>: the paper's RPN (models/rpn_paper.json) on a 3 x 208 x 208 x 100 volume,
 * test phase. BM_NetsCudaRpnTrainStep/<dtype>: the same net with the two-level softmax + smooth-L1 losses,
 * one forward + backward (the trainer's net, rpnTrainingSpec of the default RPNModelConfig).
 * BM_NetsCudaConv3d/<layer>/<dtype>/<pad>: the RPN's convolutions alone, for the per-layer breakdown. Each benchmark
 * runs on a gpu::Context of its own made with ContextOptions::fromEnvironment, so $DSS_CUDA_CONV_LAYOUT,
 * $DSS_CUDNN_AUTOTUNE, $DSS_CUDA_CONV_FOLD and $DSS_CUDA_CONV_PAD (pcl/dss/gpu/options.h) select the convolution path;
 * labels name layout and autotuning. models/ is read from $DSS_SOURCE_DIR, else from the source folder the benchmark
 * was configured in. Times come from CUDA events around each pass (after two warm-up passes); the counters report the
 * median over the iterations ("ms_median"), the achieved TFLOP/s at the median, and GPU memory: pcl_dss_gpu's allocator
 * high-water mark ("alloc_peak_GiB") and the device's used memory from cudaMemGetInfo ("dev_used_GiB", everything the
 * process holds, cuDNN / cuBLAS included). Without a GPU every benchmark skips with a message. SPDX-License-Identifier:
 * BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/memory.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/rpn/rpn_model.h>

#include <benchmark/benchmark.h>
#include <cuda_runtime_api.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace pcl::dss;

bool
haveGpu (benchmark::State& state)
{
  int n = 0;
  if (cudaGetDeviceCount (&n) != cudaSuccess || n == 0) {
    (void)cudaGetLastError ();
    state.SkipWithError ("no CUDA device");
    return false;
  }
  return true;
}

nlohmann::json
loadSpec (const std::string& name)
{
  const char* src = std::getenv ("DSS_SOURCE_DIR");
  const std::string path = std::string (src && *src ? src : DSS_SOURCE_DIR) + "/models/" + name;
  std::ifstream in (path);
  if (!in)
    throw IOError (path, "cannot open the net spec");
  return nlohmann::json::parse (in);
}

double
median (std::vector<double> v)
{
  std::sort (v.begin (), v.end ());
  return v.empty () ? 0.0 : v[v.size () / 2];
}

void
fillRandom (Net& net, const std::string& blob, unsigned seed, float lo, float hi)
{
  Tensor& t = net.blob (blob).data;
  std::mt19937 rng (seed);
  std::uniform_real_distribution<float> u (lo, hi);
  std::vector<float> v (static_cast<std::size_t> (t.numel ()));
  for (auto& x : v)
    x = u (rng);
  t.copyFrom (Tensor::fromVector (t.shape (), v));
}

void
fillLabels (Net& net, const std::string& blob, unsigned seed)
{
  Tensor& t = net.blob (blob).data;
  std::vector<float> v (static_cast<std::size_t> (t.numel ()), -1.f);
  std::mt19937 rng (seed);
  std::uniform_int_distribution<std::size_t> pick (0, v.size () - 1);
  for (int i = 0; i < 256; ++i)
    v[pick (rng)] = i < 128 ? 1.f : 0.f;
  t.copyFrom (Tensor::fromVector (t.shape (), v));
}

/** Time \a pass with CUDA events; counters as described at the top. */
template <typename F>
void
timePasses (benchmark::State& state, const char* what, Net& net, cudaStream_t stream, double flops,
            std::size_t free_before, F&& pass)
{
  cudaEvent_t a, b;
  cudaEventCreate (&a);
  cudaEventCreate (&b);
  for (int w = 0; w < 2; ++w) // warm-up: plans, workspaces, lazy allocations
    pass ();
  net.backend ().synchronize ();
  std::vector<double> ms;
  for (auto _ : state) {
    cudaEventRecord (a, stream);
    pass ();
    cudaEventRecord (b, stream);
    cudaEventSynchronize (b);
    float t = 0.f;
    cudaEventElapsedTime (&t, a, b);
    ms.push_back (t);
    state.SetIterationTime (t * 1e-3);
  }
  std::size_t free_after = 0, total = 0;
  cudaMemGetInfo (&free_after, &total);
  cudaEventDestroy (a);
  cudaEventDestroy (b);
  const double med = median (ms);
  const auto st = gpu::memoryStats ();
  state.counters["ms_median"] = med;
  state.counters["ms_min"] = ms.empty () ? 0.0 : *std::min_element (ms.begin (), ms.end ());
  state.counters["TFLOPs"] = flops * 1e-12;
  state.counters["TFLOP/s"] = med > 0 ? flops / (med * 1e-3) * 1e-12 : 0.0;
  state.counters["alloc_peak_GiB"] = static_cast<double> (st.peak) / (1024.0 * 1024.0 * 1024.0);
  state.counters["dev_used_GiB"]
      = static_cast<double> (free_before > free_after ? free_before - free_after : 0) / (1024.0 * 1024.0 * 1024.0);
  state.counters["net_MiB"] = static_cast<double> (net.memory ().total ()) / (1024.0 * 1024.0);
  std::fprintf (stderr, "[%s] %s median %.3f ms, %.2f TFLOP/s, allocator peak %.3f GiB, device used %.3f GiB; %s\n",
                what, net.backend ().name ().c_str (), med, state.counters["TFLOP/s"].value,
                state.counters["alloc_peak_GiB"].value, state.counters["dev_used_GiB"].value,
                net.memory ().toString ().c_str ());
}

/** The convolution layout and autotuning of \a o, for labels. */
std::string
convMode (const gpu::ContextOptions& o)
{
  const gpu::ConvTuning& c = o.conv;
  const char* l = c.layout == gpu::ConvLayout::CHANNELS_LAST
                      ? "ndhwc"
                      : (c.layout == gpu::ConvLayout::CHANNELS_FIRST ? "ncdhw" : "default-layout");
  return std::string (l) + (c.autotune_candidates > 1 ? " autotune " + std::to_string (c.autotune_candidates) : "");
}

/** A fresh context from the environment (its own plans and workspaces) with the allocator's peak restarted. */
gpu::Context::Ptr
freshContext (const gpu::ContextOptions& o)
{
  cudaDeviceSynchronize ();
  auto ctx = gpu::Context::create (o);
  gpu::resetPeakMemory (o.device);
  return ctx;
}

DType
dtypeArg (std::int64_t a)
{
  return a == 0 ? DType::Float32 : (a == 1 ? DType::Float16 : DType::BFloat16);
}

void
BM_NetsCudaRpnForward (benchmark::State& state)
{
  if (!haveGpu (state))
    return;
  try {
    const DType st = dtypeArg (state.range (0));
    const gpu::ContextOptions opt = gpu::ContextOptions::fromEnvironment ();
    state.SetLabel (std::string (toString (st)) + " " + convMode (opt));
    auto ctx = freshContext (opt);
    std::size_t free_before = 0, total = 0;
    cudaMemGetInfo (&free_before, &total);
    Net net (loadSpec ("rpn_paper.json"), makeCUDABackend (st, ctx), Phase::Test, 1);
    fillRandom (net, "data", 11, -1.f, 1.f);
    timePasses (state, ("RpnForward " + convMode (opt)).c_str (), net, ctx->stream (), net.flops (), free_before,
                [&] { net.forward (); });
  } catch (const Exception& e) {
    state.SkipWithError (e.what ());
  }
}
BENCHMARK (BM_NetsCudaRpnForward)
    ->Arg (1)
    ->Arg (2)
    ->Arg (0)
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (10);

void
BM_NetsCudaRpnTrainStep (benchmark::State& state)
{
  if (!haveGpu (state))
    return;
  try {
    const DType st = dtypeArg (state.range (0));
    const gpu::ContextOptions opt = gpu::ContextOptions::fromEnvironment ();
    state.SetLabel (std::string (toString (st)) + " " + convMode (opt));
    auto ctx = freshContext (opt);
    std::size_t free_before = 0, total = 0;
    cudaMemGetInfo (&free_before, &total);
    Net net (rpnTrainingSpec (loadSpec ("rpn_paper.json"), RPNModelConfig (), 1), makeCUDABackend (st, ctx),
             Phase::Train, 1);
    fillRandom (net, "data", 11, -1.f, 1.f);
    for (int lvl = 1; lvl <= 2; ++lvl) {
      const std::string l = "_l" + std::to_string (lvl);
      fillLabels (net, "label" + l, 20 + lvl);
      fillRandom (net, "target" + l, 30 + lvl, -1.f, 1.f);
      fillRandom (net, "bw" + l, 40 + lvl, 0.f, 1.f);
    }
    // forward + backward: about 3x the forward FLOPs
    timePasses (state, ("RpnTrainStep " + convMode (opt)).c_str (), net, ctx->stream (), 3.0 * net.flops (),
                free_before, [&] {
                  net.zeroParamDiffs ();
                  net.forward ();
                  net.backward ();
                });
  } catch (const Exception& e) {
    state.SkipWithError (e.what ());
  }
}
BENCHMARK (BM_NetsCudaRpnTrainStep)->Arg (2)->Arg (1)->UseManualTime ()->Unit (benchmark::kMillisecond)->Iterations (5);

/** One RPN convolution alone: range(0) = 0 conv1, 1 conv2, 2 conv3, 3 bbox_l2 head; range(1) = storage dtype
 * (0 fp32, 1 fp16, 2 bf16); range(2) = input-channel padding multiple (ConvTuning::channel_alignment, 1 = none). */
void
BM_NetsCudaConv3d (benchmark::State& state)
{
  if (!haveGpu (state))
    return;
  struct L
  {
    const char* name;
    std::int64_t c, d, h, w, k, ks, pad;
  };
  const L ls[] = {{"conv1", 3, 208, 208, 100, 96, 5, 2},
                  {"conv2", 96, 104, 104, 50, 192, 3, 1},
                  {"conv3", 192, 52, 52, 25, 384, 3, 1},
                  {"bbox_l2", 384, 53, 53, 26, 90, 5, 2}};
  const L& l = ls[state.range (0)];
  const DType st = dtypeArg (state.range (1));
  const std::string pad = std::to_string (state.range (2));
  try {
    gpu::ContextOptions opt = gpu::ContextOptions::fromEnvironment ();
    opt.conv.channel_alignment = static_cast<int> (state.range (2));
    state.SetLabel (std::string (l.name) + " " + toString (st) + " pad" + pad + " " + convMode (opt));
    nlohmann::json spec = {
        {"name", l.name},
        {"layers",
         {{{"name", "data"}, {"type", "Input"}, {"tops", {"data"}}, {"params", {{"shape", {1, l.c, l.d, l.h, l.w}}}}},
          {{"name", "conv"},
           {"type", "Conv"},
           {"bottoms", {"data"}},
           {"tops", {"conv"}},
           {"params", {{"num_output", l.k}, {"kernel", l.ks}, {"pad", l.pad}, {"relu", true}}}}}}};
    auto ctx = freshContext (opt);
    std::size_t free_before = 0, total = 0;
    cudaMemGetInfo (&free_before, &total);
    Net net (spec, makeCUDABackend (st, ctx), Phase::Test, 1);
    fillRandom (net, "data", 5, -1.f, 1.f);
    const std::string what = std::string (l.name) + " " + toString (st) + " pad" + pad + " " + convMode (opt);
    timePasses (state, what.c_str (), net, ctx->stream (), net.flops (), free_before, [&] { net.forward (); });
  } catch (const Exception& e) {
    state.SkipWithError (e.what ());
  }
}
BENCHMARK (BM_NetsCudaConv3d)
    ->ArgsProduct ({{0}, {1, 2}, {1, 8, 16}})
    ->ArgsProduct ({{1, 2, 3}, {1, 2}, {8}})
    ->UseManualTime ()
    ->Unit (benchmark::kMillisecond)
    ->Iterations (10);

} // namespace
