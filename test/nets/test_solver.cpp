/*
 * pcl_dss: tests of pcl/dss/nets/solver.h -- SGD update rule against a float64 reference, learning-rate steps,
 * multipliers, training progress, exact resume from checkpoints, corrupted checkpoints.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "io_test_utils.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/solver.h>

#include <gtest/gtest.h>

#include <dss_test_utils.h>

#include <cmath>
#include <functional>
#include <limits>

using namespace pcl::dss;
namespace fs = std::filesystem;
using pcl::dss::test::bitEqual;
using pcl::dss::test::fillInputs;
using pcl::dss::test::makeTinyNet;

namespace {

std::string
ioErrorOf (const std::function<void ()>& f)
{
  try {
    f ();
  }
  catch (const IOError& e) {
    return e.what ();
  }
  catch (const std::exception& e) {
    return std::string ("WRONG EXCEPTION: ") + e.what ();
  }
  return "NO EXCEPTION";
}

std::map<std::string, Tensor>
snapshot (const Net& net)
{
  std::map<std::string, Tensor> m;
  for (const auto& kv : net.params ())
    m[kv.first] = kv.second.blob->data.clone ();
  return m;
}

void
expectBitEqual (const std::map<std::string, Tensor>& a, const Net& net, const char* what)
{
  const auto p = net.params ();
  ASSERT_EQ (a.size (), p.size ());
  for (const auto& kv : a)
    EXPECT_TRUE (bitEqual (kv.second, p.at (kv.first).blob->data)) << what << ": " << kv.first;
}

} // namespace

TEST (SolverParams, JsonRoundTripAndValidation)
{
  SolverParams p;
  p.base_lr = 0.01f;
  p.momentum = 0.5f;
  p.weight_decay = 1e-4f;
  p.gamma = 0.25f;
  p.step_size = 7;
  p.seed = 123456789012345ull;
  const SolverParams q = SolverParams::fromJson (p.toJson ());
  EXPECT_EQ (q.base_lr, p.base_lr);
  EXPECT_EQ (q.momentum, p.momentum);
  EXPECT_EQ (q.weight_decay, p.weight_decay);
  EXPECT_EQ (q.gamma, p.gamma);
  EXPECT_EQ (q.step_size, p.step_size);
  EXPECT_EQ (q.seed, p.seed);
  EXPECT_EQ (SolverParams::fromJson (nlohmann::json::object ()).base_lr, SolverParams ().base_lr);
  using nlohmann::json;
  for (const json& bad : {json ({{"base_lr", -1}}), json ({{"momentum", 1.0}}), json ({{"momentum", -0.1}}),
                          json ({{"gamma", 0}}), json ({{"step_size", -3}}), json ({{"step_size", 2.5}}),
                          json ({{"seed", -1}}), json ({{"base_lr", "x"}}), json ({{"lr", 0.1}}), json::array ()})
    EXPECT_THROW (SolverParams::fromJson (bad), InvalidInput) << bad.dump ();
  EXPECT_THROW (SGDSolver (nullptr), InvalidInput);
}

TEST (SGDSolver, UpdateMatchesFloat64Reference)
{
  auto net = makeTinyNet (1, Phase::Train, 4, /*dropout=*/false);
  SolverParams sp;
  sp.base_lr = 0.05f;
  sp.momentum = 0.9f;
  sp.weight_decay = 0.01f;
  sp.gamma = 0.5f;
  sp.step_size = 2;
  SGDSolver solver (net, sp);
  ASSERT_EQ (net->phase (), Phase::Train);

  // Caffe's convention, provided by the net: biases lr x2 and no decay.
  const auto params = net->params ();
  ASSERT_TRUE (params.count ("conv1.bias") && params.count ("fc2.weight"));
  EXPECT_EQ (params.at ("conv1.bias").lr_mult, 2.f);
  EXPECT_EQ (params.at ("conv1.bias").decay_mult, 0.f);
  EXPECT_EQ (params.at ("fc2.weight").lr_mult, 1.f);
  EXPECT_EQ (params.at ("fc2.weight").decay_mult, 1.f);

  std::map<std::string, std::vector<double>> w, v;
  for (const auto& kv : params) {
    const auto x = kv.second.blob->data.toVector ();
    w[kv.first].assign (x.begin (), x.end ());
    v[kv.first].assign (x.size (), 0.0);
  }
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  std::normal_distribution<float> g (0.f, 1.f);
  for (int it = 0; it < 7; ++it) {
    const double lr = 0.05 * std::pow (0.5, it / 2);
    EXPECT_FLOAT_EQ (solver.learningRate (), static_cast<float> (lr)) << it;
    for (const auto& kv : params) {
      Blob& b = *kv.second.blob;
      std::vector<float> gv (static_cast<std::size_t> (b.data.numel ()));
      for (auto& x : gv)
        x = g (rng);
      b.diff.copyFrom (Tensor::fromVector (b.data.shape (), gv));
      auto& W = w[kv.first];
      auto& V = v[kv.first];
      for (std::size_t i = 0; i < gv.size (); ++i) {
        const double grad = gv[i] + 0.01 * kv.second.decay_mult * W[i];
        V[i] = 0.9 * V[i] + lr * kv.second.lr_mult * grad;
        W[i] -= V[i];
      }
    }
    solver.applyUpdate ();
    EXPECT_EQ (solver.iteration (), it + 1);
  }
  for (const auto& kv : params) {
    const auto x = kv.second.blob->data.toVector ();
    const auto vel = solver.velocity (kv.first).toVector ();
    for (std::size_t i = 0; i < x.size (); ++i) {
      ASSERT_NEAR (x[i], w[kv.first][i], 1e-5 * (1.0 + std::abs (w[kv.first][i]))) << kv.first << " " << i;
      ASSERT_NEAR (vel[i], v[kv.first][i], 1e-5 * (1.0 + std::abs (v[kv.first][i]))) << kv.first << " " << i;
    }
  }
  EXPECT_THROW (solver.velocity ("nope"), InvalidInput);
}

TEST (SGDSolver, ZeroLearningRateMultiplierFreezesALayer)
{
  auto spec = pcl::dss::test::tinySpec (4, 3, false);
  for (auto& l : spec["layers"])
    if (l["name"] == "conv1")
      l["params"]["lr_mult"] = {0, 0};
  auto net = std::make_shared<Net> (spec, makeCPUBackend (1), Phase::Train, 1);
  ASSERT_EQ (net->params ().at ("conv1.weight").lr_mult, 0.f);
  const Tensor conv = net->params ().at ("conv1.weight").blob->data.clone ();
  const Tensor fc = net->params ().at ("fc1.weight").blob->data.clone ();
  SolverParams sp;
  sp.base_lr = 0.1f;
  SGDSolver solver (net, sp);
  for (int i = 0; i < 3; ++i) {
    fillInputs (*net, solver.rng ());
    solver.step ();
  }
  EXPECT_TRUE (bitEqual (conv, net->params ().at ("conv1.weight").blob->data));
  EXPECT_FALSE (bitEqual (fc, net->params ().at ("fc1.weight").blob->data));
}

TEST (SGDSolver, TrainingReducesTheLoss)
{
  auto net = makeTinyNet (1, Phase::Train, 4, /*dropout=*/false);
  SolverParams sp;
  sp.base_lr = 0.02f;
  sp.weight_decay = 0.f;
  SGDSolver solver (net, sp);
  std::mt19937_64 rng (17);
  fillInputs (*net, rng); // one fixed batch: the net must fit it
  const float first = solver.step ();
  float last = first;
  for (int i = 0; i < 80; ++i)
    last = solver.step ();
  EXPECT_TRUE (std::isfinite (first));
  EXPECT_LT (last, 0.5f * first) << "first " << first << " last " << last;
}

TEST (SGDSolver, NonFiniteLossIsAnErrorAndChangesNothing)
{
  auto net = makeTinyNet (1, Phase::Train, 4, false);
  SGDSolver solver (net);
  std::mt19937_64 rng (1);
  fillInputs (*net, rng);
  net->params ().at ("fc2.bias").blob->data.fill (std::numeric_limits<float>::quiet_NaN ());
  const auto before = snapshot (*net);
  EXPECT_THROW (solver.step (), InvalidInput);
  EXPECT_EQ (solver.iteration (), 0);
  const auto after = snapshot (*net);
  for (const auto& kv : before) {
    if (kv.first != "fc2.bias") {
      EXPECT_TRUE (bitEqual (kv.second, after.at (kv.first))) << kv.first;
    }
  }
}

TEST (SGDSolver, ResumeFromCheckpointIsBitIdentical)
{
  const fs::path dir = pcl::dss::test::tempDir ("solver_resume");
  const std::string ckpt = (dir / "ckpt.safetensors").string ();
  SolverParams sp;
  sp.base_lr = 0.02f;
  sp.step_size = 5; // the lr steps between N and N + M
  sp.gamma = 0.5f;
  sp.seed = 42;
  const int N = 4, M = 6;
  auto train = [] (SGDSolver& s, int iters) {
    for (int i = 0; i < iters; ++i) {
      fillInputs (s.net (), s.rng ()); // inputs drawn from the solver's stream
      s.step ();
    }
  };

  // straight N + M
  auto a = makeTinyNet (1, Phase::Train);
  SGDSolver sa (a, sp);
  train (sa, N + M);

  // N, checkpoint
  auto b = makeTinyNet (1, Phase::Train);
  SGDSolver sb (b, sp);
  train (sb, N);
  sb.saveCheckpoint (ckpt);
  EXPECT_EQ (pcl::dss::test::listDir (dir), std::vector<std::string> ({"ckpt.safetensors"}));

  // a fresh net (other initial weights, other dropout seed) and solver (other seed and lr) resume M
  auto c = makeTinyNet (77, Phase::Train);
  SolverParams other = sp;
  other.seed = 7;
  other.base_lr = 0.5f;
  SGDSolver sc (c, other);
  sc.loadCheckpoint (ckpt);
  EXPECT_EQ (sc.iteration (), N);
  EXPECT_EQ (sc.params ().base_lr, sp.base_lr);
  EXPECT_EQ (sc.params ().seed, sp.seed);
  train (sc, M);

  EXPECT_EQ (sc.iteration (), sa.iteration ());
  EXPECT_EQ (sc.learningRate (), sa.learningRate ());
  expectBitEqual (snapshot (*a), *c, "resumed weights");
  for (const auto& kv : a->params ())
    EXPECT_TRUE (bitEqual (sa.velocity (kv.first), sc.velocity (kv.first))) << kv.first;
  EXPECT_EQ (sa.rng () (), sc.rng () ());
  fs::remove_all (dir);
}

TEST (SGDSolver, BadCheckpointsAreRejectedWithoutChanges)
{
  const fs::path dir = pcl::dss::test::tempDir ("solver_bad");
  const std::string ckpt = (dir / "ckpt.safetensors").string ();
  auto a = makeTinyNet (1, Phase::Train);
  SGDSolver sa (a);
  fillInputs (*a, sa.rng ());
  sa.step ();
  sa.saveCheckpoint (ckpt);
  const auto bytes = pcl::dss::test::slurp (ckpt);

  auto b = makeTinyNet (2, Phase::Train);
  SGDSolver sb (b);
  const auto before = snapshot (*b);
  const std::string bad = (dir / "bad.safetensors").string ();

  // truncated
  for (std::size_t len : {std::size_t (0), std::size_t (20), bytes.size () / 2, bytes.size () - 1}) {
    pcl::dss::test::spit (bad, std::vector<std::uint8_t> (bytes.begin (), bytes.begin () + static_cast<long> (len)));
    const std::string e = ioErrorOf ([&] { sb.loadCheckpoint (bad); });
    EXPECT_EQ (e.rfind (bad + ": ", 0), 0u) << e;
  }
  // a weights file is no checkpoint
  saveWeights (*a, bad);
  EXPECT_NE (ioErrorOf ([&] { sb.loadCheckpoint (bad); }).find ("not a solver checkpoint"), std::string::npos);
  // tampered metadata
  WeightFile f = readSafetensors (ckpt);
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>> {
           {"iteration", "-1"}, {"iteration", "3x"}, {"solver", "{"}, {"solver", R"({"momentum": 2})"},
           {"rng", "garbage"}, {"layer_state", "[]"}, {"layer_state", "{}"}}) {
    WeightFile g = f;
    g.metadata[key] = value;
    writeSafetensors (bad, g);
    const std::string e = ioErrorOf ([&] { sb.loadCheckpoint (bad); });
    EXPECT_EQ (e.rfind (bad + ": ", 0), 0u) << key << "=" << value << ": " << e;
  }
  // another net's checkpoint: names the tensor and both shapes
  auto c = makeTinyNet (3, Phase::Train, /*conv_out=*/5);
  SGDSolver sc (c);
  sc.saveCheckpoint (bad);
  const std::string e = ioErrorOf ([&] { sb.loadCheckpoint (bad); });
  EXPECT_NE (e.find ("'conv1.bias'"), std::string::npos) << e; // the first mismatch in name order
  EXPECT_NE (e.find ("[5]"), std::string::npos) << e;
  EXPECT_NE (e.find ("[4]"), std::string::npos) << e;

  EXPECT_EQ (sb.iteration (), 0);
  expectBitEqual (before, *b, "after rejected checkpoints");
  // an unwritable place: IOError, nothing left behind
  const std::string nowhere = (dir / "missing_dir" / "c.safetensors").string ();
  EXPECT_EQ (ioErrorOf ([&] { sb.saveCheckpoint (nowhere); }).rfind (nowhere + ": ", 0), 0u);
  EXPECT_FALSE (fs::exists (dir / "missing_dir"));
  fs::remove_all (dir);
}
