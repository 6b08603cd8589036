/*
 * pcl_dss: the CUDA backend on explicit gpu::Contexts. Two contexts on one device give the results of one context
 * (forward and backward of a small conv net, fp32 and fp16), and two backends driven from two threads on two
 * contexts give the sequential results (compute-sanitizer racecheck runs this binary on the GPU machine). Every
 * test skips cleanly without a GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/net.h>

#include <cuda_runtime_api.h>
#include <gtest/gtest.h>

#include "cuda_test_utils.h"
#include "dss_test_utils.h"

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

using namespace pcl::dss;
using namespace pcl::dss::test;

namespace {

/** A conv / pool / fc net with a loss: every kind of CUDA work (cuDNN with fused bias + ReLU, the channels-last
 * copies, pooling, cuBLASLt, reductions into host sums). */
const char* const kSpec = R"({"name": "tiny", "layers": [
    {"name": "data",  "type": "Input", "tops": ["data"],  "params": {"shape": [2, 3, 10, 8, 6]}},
    {"name": "label", "type": "Input", "tops": ["label"], "params": {"shape": [2]}},
    {"name": "conv1", "type": "Conv", "bottoms": ["data"], "tops": ["conv1"],
     "params": {"num_output": 16, "kernel": 3, "pad": 1, "relu": true}},
    {"name": "pool1", "type": "Pool", "bottoms": ["conv1"], "tops": ["pool1"], "params": {"kernel": 2}},
    {"name": "conv2", "type": "Conv", "bottoms": ["pool1"], "tops": ["conv2"],
     "params": {"num_output": 8, "kernel": 3, "pad": 1, "relu": true}},
    {"name": "fc1",   "type": "InnerProduct", "bottoms": ["conv2"], "tops": ["fc1"], "params": {"num_output": 5}},
    {"name": "loss",  "type": "SoftmaxWithLoss", "bottoms": ["fc1", "label"], "tops": ["loss"]} ]})";

/** What one training step leaves: the loss, the net's scores and every parameter gradient. */
struct Step
{
  float loss = 0.f;
  Vecf scores;
  std::map<std::string, Vecf> grads;
};

/** The input of step \a i of net \a which (distinct for every net and step). */
Vecf
input (int which, int i)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 1000 * static_cast<unsigned> (which) + static_cast<unsigned> (i));
  std::normal_distribution<float> nd (0.f, 1.f);
  Vecf x (2 * 3 * 10 * 8 * 6);
  for (auto& v : x)
    v = nd (rng);
  return x;
}

/** A net on \a backend with the weights of seed 5 (the same in every net built here). */
std::unique_ptr<Net>
makeNet (const Backend::Ptr& backend)
{
  auto net = std::make_unique<Net> (nlohmann::json::parse (kSpec), backend, Phase::Train, 5);
  net->initWeights (5);
  return net;
}

Step
forwardStep (Net& net, int which, int i)
{
  net.blob ("data").data.copyFrom (Tensor::fromVector ({2, 3, 10, 8, 6}, input (which, i)));
  net.blob ("label").data.copyFrom (
      Tensor::fromVector ({2}, {static_cast<float> (i % 5), static_cast<float> (which % 5)}));
  net.zeroParamDiffs ();
  Step s;
  s.loss = net.forward ();
  s.scores = net.blob ("fc1").data.toVector ();
  return s;
}

void
backwardStep (Net& net, Step& s)
{
  net.backward ();
  for (const auto& kv : net.params ())
    s.grads[kv.first] = kv.second.blob->diff.toVector ();
}

Step
trainStep (Net& net, int which, int i)
{
  Step s = forwardStep (net, which, i);
  backwardStep (net, s);
  return s;
}

/** Forward results must be identical; gradients equal up to the summation order of cuDNN's backward-filter
 * engines, which may accumulate with atomics (a race would give errors of order 1). */
void
expectSame (const Step& got, const Step& want, DType storage)
{
  EXPECT_EQ (got.loss, want.loss);
  EXPECT_EQ (got.scores, want.scores);
  ASSERT_EQ (got.grads.size (), want.grads.size ());
  const double tol = storage == DType::Float32 ? 1e-6 : 2e-3;
  for (const auto& kv : want.grads) {
    ASSERT_TRUE (got.grads.count (kv.first)) << kv.first;
    EXPECT_LT (relError (got.grads.at (kv.first), kv.second), tol) << kv.first;
  }
}

class CudaContexts : public ::testing::TestWithParam<DType>
{
protected:
  void
  SetUp () override
  {
    DSS_SKIP_WITHOUT_GPU ();
  }
};

TEST_P (CudaContexts, BackendRunsOnTheGivenContext)
{
  auto ctx = gpu::Context::create ();
  auto be = makeCUDABackend (GetParam (), ctx);
  EXPECT_EQ (cudaBackendContext (*be), ctx);
  EXPECT_EQ (cudaBackendContext (*makeCPUBackend (1)), nullptr);
  auto own = makeCUDABackend (GetParam ());
  ASSERT_NE (cudaBackendContext (*own), nullptr);
  EXPECT_NE (cudaBackendContext (*own), ctx);
  auto net = makeNet (be);
  trainStep (*net, 0, 0);
  EXPECT_GT (ctx->workspaceBytes (), 0u); // the scratch of the step came from this context
  EXPECT_EQ (be->workspaceBytes (), ctx->workspaceBytes ());
  EXPECT_EQ (cudaBackendContext (*own)->workspaceBytes (), 0u);
}

TEST_P (CudaContexts, TwoContextsEqualOne)
{
  const DType st = GetParam ();
  // reference: both nets on one context, one after the other
  auto shared = gpu::Context::create ();
  auto a1 = makeNet (makeCUDABackend (st, shared));
  auto b1 = makeNet (makeCUDABackend (st, shared));
  std::vector<Step> ref_a, ref_b;
  for (int i = 0; i < 2; ++i) {
    ref_a.push_back (trainStep (*a1, 0, i));
    ref_b.push_back (trainStep (*b1, 1, i));
  }
  // each net on a context of its own, their steps interleaved on the two streams
  auto a2 = makeNet (makeCUDABackend (st, gpu::Context::create ()));
  auto b2 = makeNet (makeCUDABackend (st, gpu::Context::create ()));
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE ("step " + std::to_string (i));
    Step sa = forwardStep (*a2, 0, i);
    Step sb = forwardStep (*b2, 1, i);
    backwardStep (*a2, sa);
    backwardStep (*b2, sb);
    expectSame (sa, ref_a[static_cast<std::size_t> (i)], st);
    expectSame (sb, ref_b[static_cast<std::size_t> (i)], st);
  }
}

TEST_P (CudaContexts, TwoThreadsOnTwoContextsEqualSequential)
{
  const DType st = GetParam ();
  constexpr int kSteps = 3;
  auto ca = gpu::Context::create (), cb = gpu::Context::create ();
  auto a = makeNet (makeCUDABackend (st, ca));
  auto b = makeNet (makeCUDABackend (st, cb));
  std::vector<Step> seq_a, seq_b;
  for (int i = 0; i < kSteps; ++i) {
    seq_a.push_back (trainStep (*a, 0, i));
    seq_b.push_back (trainStep (*b, 1, i));
  }
  // fresh nets on the same two contexts (their plans and scratch already exist), one thread each
  auto a2 = makeNet (makeCUDABackend (st, ca));
  auto b2 = makeNet (makeCUDABackend (st, cb));
  std::vector<Step> par_a (kSteps), par_b (kSteps);
  std::string err_a, err_b;
  auto run = [] (Net* net, int which, std::vector<Step>* out, std::string* err) {
    try {
      for (int i = 0; i < kSteps; ++i)
        (*out)[static_cast<std::size_t> (i)] = trainStep (*net, which, i);
    } catch (const std::exception& e) {
      *err = e.what ();
    }
  };
  std::thread ta (run, a2.get (), 0, &par_a, &err_a);
  std::thread tb (run, b2.get (), 1, &par_b, &err_b);
  ta.join ();
  tb.join ();
  ASSERT_EQ (err_a, "");
  ASSERT_EQ (err_b, "");
  for (int i = 0; i < kSteps; ++i) {
    SCOPED_TRACE ("step " + std::to_string (i));
    expectSame (par_a[static_cast<std::size_t> (i)], seq_a[static_cast<std::size_t> (i)], st);
    expectSame (par_b[static_cast<std::size_t> (i)], seq_b[static_cast<std::size_t> (i)], st);
  }
}

INSTANTIATE_TEST_SUITE_P (Storage, CudaContexts, ::testing::Values (DType::Float32, DType::Float16),
                          [] (const ::testing::TestParamInfo<DType>& i) { return toString (i.param); });

} // namespace
