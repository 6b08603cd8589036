/*
 * pcl_dss: benchmarks of pcl_dss_nets on the CPU backend: the paper's RPN forward (about 2 TFLOP: run it on a quiet
 * machine), single Conv3D layers forward / backward, and a training step of a small 3D net.
 * The side-by-side comparison with libtorch is dss_bench_torch (samples/dss_bench_torch).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "bench_nets_rpn.h"

#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/net.h>

#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

namespace {

using namespace pcl::dss;
using nlohmann::json;

/** Forward of models/rpn_paper.json (1 x 3 x 208 x 208 x 100) on the CPU backend; one warm-up pass first. */
void
BM_NetsRpnPaperForwardCPU (benchmark::State& state)
{
  auto net = Net::fromFile (dss_bench::rpnPaperSpec (), makeCPUBackend (dss_bench::benchThreads ()), Phase::Test);
  dss_bench::fillInput (net->blob ("data").data, 1);
  net->forward (); // builds and caches the oneDNN primitives
  for (auto _ : state) {
    net->forward ();
    benchmark::DoNotOptimize (net->blob ("score_l2").data.raw ());
  }
  const double flops = net->flops ();
  state.counters["GFLOP"] = flops / 1e9;
  state.counters["GFLOP/s"] = benchmark::Counter (flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["net_MiB"] = static_cast<double> (net->memory ().total ()) / (1024.0 * 1024.0);
  state.counters["peak_rss_MiB"] = dss_bench::peakRssMiB ();
  state.counters["threads"] = dss_bench::benchThreads ();
  state.SetLabel (net->backend ().name ());
}
BENCHMARK (BM_NetsRpnPaperForwardCPU)->Unit (benchmark::kSecond)->Iterations (2)->UseRealTime ();

json
convNet (int c, int o, int k, int size, bool pool)
{
  json l = json::array ();
  l.push_back ({{"name", "data"}, {"type", "Input"}, {"tops", {"data"}}, {"params", {{"shape", {1, c, size, size, size}}}}});
  l.push_back ({{"name", "conv"}, {"type", "Conv"}, {"bottoms", {"data"}}, {"tops", {"conv"}},
                {"params", {{"num_output", o}, {"kernel", k}, {"pad", k / 2}, {"relu", true}}}});
  if (pool)
    l.push_back ({{"name", "pool"}, {"type", "Pool"}, {"bottoms", {"conv"}}, {"tops", {"pool"}}, {"params", {{"kernel", 2}}}});
  return {{"name", "conv_bench"}, {"layers", l}};
}

/** One Conv3D (+ReLU) layer forward: args C, O, k, size. */
void
BM_NetsConv3dForward (benchmark::State& state)
{
  const auto c = static_cast<int> (state.range (0)), o = static_cast<int> (state.range (1)),
             k = static_cast<int> (state.range (2)), n = static_cast<int> (state.range (3));
  Net net (convNet (c, o, k, n, false), makeCPUBackend (dss_bench::benchThreads ()), Phase::Test);
  dss_bench::fillInput (net.blob ("data").data, 2);
  net.forward ();
  for (auto _ : state)
    net.forward ();
  state.counters["GFLOP/s"] = benchmark::Counter (net.flops () / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK (BM_NetsConv3dForward)
    ->Args ({3, 96, 5, 48})
    ->Args ({96, 192, 3, 26})
    ->Args ({384, 90, 5, 14})
    ->Unit (benchmark::kMillisecond)
    ->UseRealTime ();

/** Forward + backward of Conv3D -> Pool in the train phase: args C, O, k, size. */
void
BM_NetsConv3dTrainStep (benchmark::State& state)
{
  const auto c = static_cast<int> (state.range (0)), o = static_cast<int> (state.range (1)),
             k = static_cast<int> (state.range (2)), n = static_cast<int> (state.range (3));
  json spec = convNet (c, o, k, n, true);
  spec["layers"].push_back ({{"name", "target"}, {"type", "Input"}, {"tops", {"target"}},
                             {"params", {{"shape", {1, o, n / 2, n / 2, n / 2}}}}});
  spec["layers"].push_back ({{"name", "loss"}, {"type", "SmoothL1Loss"}, {"bottoms", {"pool", "target"}}, {"tops", {"loss"}}});
  Net net (spec, makeCPUBackend (dss_bench::benchThreads ()), Phase::Train);
  dss_bench::fillInput (net.blob ("data").data, 3);
  dss_bench::fillInput (net.blob ("target").data, 4);
  for (auto _ : state) {
    net.zeroParamDiffs ();
    net.forward ();
    net.backward ();
  }
  state.counters["fwd_GFLOP"] = net.flops () / 1e9;
}
BENCHMARK (BM_NetsConv3dTrainStep)->Args ({32, 64, 3, 24})->Unit (benchmark::kMillisecond)->UseRealTime ();

} // namespace
