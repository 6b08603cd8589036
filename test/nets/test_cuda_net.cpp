/*
 * pcl_dss: whole nets on the CUDA backend against the CPU backend: a small classifier's training step (fp32) and the
 * paper's RPN forward on a small volume (fp32, fp16, bf16). Every GPU test skips cleanly without a GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/net.h>

#include <cuda_runtime_api.h>
#include <gtest/gtest.h>

#include "cuda_test_utils.h"
#include "dss_test_utils.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace pcl::dss;
using namespace pcl::dss::test;

namespace {

class CudaNets : public ::testing::Test
{
protected:
  void
  SetUp () override
  {
    DSS_SKIP_WITHOUT_GPU ();
  }
};

// ---------------------------------------------------------------------------------------------------------------
// whole nets

/** Copy every parameter of \a from into \a to by name. */
void
copyParams (const Net& from, Net& to)
{
  const auto src = from.params ();
  auto dst = to.params ();
  ASSERT_EQ (src.size (), dst.size ());
  for (auto& kv : dst) {
    auto it = src.find (kv.first);
    ASSERT_NE (it, src.end ()) << kv.first;
    kv.second.blob->data.copyFrom (it->second.blob->data);
  }
}

TEST_F (CudaNets, SmallNetTrainStepMatchesCpu)
{
  const nlohmann::json spec = nlohmann::json::parse (R"({"name": "tiny", "layers": [
    {"name": "data",  "type": "Input", "tops": ["data"],  "params": {"shape": [3, 2, 8, 8, 6]}},
    {"name": "label", "type": "Input", "tops": ["label"], "params": {"shape": [3]}},
    {"name": "conv1", "type": "Conv", "bottoms": ["data"], "tops": ["conv1"],
     "params": {"num_output": 8, "kernel": [3, 3, 3], "pad": 1, "relu": true}},
    {"name": "pool1", "type": "Pool", "bottoms": ["conv1"], "tops": ["pool1"], "params": {"kernel": 2}},
    {"name": "conv2", "type": "Conv", "bottoms": ["pool1"], "tops": ["conv2"],
     "params": {"num_output": 6, "kernel": 3, "pad": 1}},
    {"name": "relu2", "type": "ReLU", "bottoms": ["conv2"], "tops": ["relu2"]},
    {"name": "fc1",   "type": "InnerProduct", "bottoms": ["relu2"], "tops": ["fc1"],
     "params": {"num_output": 16, "relu": true}},
    {"name": "drop",  "type": "Dropout", "bottoms": ["fc1"], "tops": ["drop"], "params": {"ratio": 0.5}},
    {"name": "fc2",   "type": "InnerProduct", "bottoms": ["drop"], "tops": ["fc2"], "params": {"num_output": 4}},
    {"name": "loss",  "type": "SoftmaxWithLoss", "bottoms": ["fc2", "label"], "tops": ["loss"]} ]})");
  // dropout differs between devices by design (different random streams): compare with it in the test phase
  // semantics by setting ratio 0 for the equality check
  nlohmann::json s = spec;
  s["layers"][7]["params"]["ratio"] = 0.0;
  Net cpu (s, makeCPUBackend (0), Phase::Train, 3);
  Net gpu (s, makeCUDABackend (DType::Float32), Phase::Train, 3);
  copyParams (cpu, gpu);
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  const Vecf x = randn (rng, 3 * 2 * 8 * 8 * 6);
  cpu.blob ("data").data.copyFrom (Tensor::fromVector ({3, 2, 8, 8, 6}, x));
  gpu.blob ("data").data.copyFrom (Tensor::fromVector ({3, 2, 8, 8, 6}, x));
  const Vecf lab{0, 3, 1};
  cpu.blob ("label").data.copyFrom (Tensor::fromVector ({3}, lab));
  gpu.blob ("label").data.copyFrom (Tensor::fromVector ({3}, lab));
  cpu.zeroParamDiffs ();
  gpu.zeroParamDiffs ();
  const float lc = cpu.forward ();
  const float lg = gpu.forward ();
  EXPECT_NEAR (lg, lc, 1e-5 * std::abs (lc));
  cpu.backward ();
  gpu.backward ();
  const auto pc = cpu.params ();
  const auto pg = gpu.params ();
  for (const auto& kv : pc) {
    const Vecf a = pg.at (kv.first).blob->diff.toVector ();
    const Vecf b = kv.second.blob->diff.toVector ();
    EXPECT_LT (relError (a, b), 1e-5) << kv.first;
  }
}

TEST_F (CudaNets, PaperRpnForwardMatchesCpuOnSmallVolume)
{
  const auto path = pcl::dss::test::sourceDir () / "models" / "rpn_paper.json";
  if (!std::filesystem::exists (path))
    GTEST_SKIP () << "no " << path;
  std::ifstream in (path);
  nlohmann::json spec = nlohmann::json::parse (in);
  spec["layers"][0]["params"]["shape"] = {1, 3, 20, 18, 12};
  for (DType st : {DType::Float32, DType::Float16, DType::BFloat16}) {
    SCOPED_TRACE (toString (st));
    Net cpu (spec, makeCPUBackend (0), Phase::Test, 5);
    Net gpu (spec, makeCUDABackend (st), Phase::Test, 5);
    // weights as the storage dtype holds them, so both sides use the same values
    for (auto& kv : cpu.params ())
      kv.second.blob->data.copyFrom (kv.second.blob->data.cast (st));
    copyParams (cpu, gpu);
    std::mt19937_64 rng (pcl::dss::test::testSeed ());
    const Vecf x = quantize (randn (rng, 3 * 20 * 18 * 12), st);
    cpu.blob ("data").data.copyFrom (Tensor::fromVector ({1, 3, 20, 18, 12}, x));
    gpu.blob ("data").data.copyFrom (Tensor::fromVector ({1, 3, 20, 18, 12}, x));
    cpu.forward ();
    gpu.forward ();
    for (const auto& out : cpu.outputNames ()) {
      const Vecf a = gpu.blob (out).data.toVector ();
      const Vecf b = cpu.blob (out).data.toVector ();
      EXPECT_EQ (gpu.blob (out).data.shape (), cpu.blob (out).data.shape ()) << out;
      EXPECT_LT (relError (a, b), tolFor (st)) << out;
    }
  }
}

} // namespace
