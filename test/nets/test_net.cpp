/*
 * pcl_dss: Net -- spec errors name the layer, topological sort, automatic splits, whole-net gradients vs finite
 * differences, the test-phase memory plan, FLOPs of the paper's RPN, and the overfitting test (a tiny 3D net learns
 * a random labelled set to > 99% accuracy with the SGD solver).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/solver.h>

#include <gtest/gtest.h>

#include <dss_test_utils.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

using namespace pcl::dss;
using nlohmann::json;

namespace {

json
layer (const std::string& name, const std::string& type, std::vector<std::string> bottoms,
       std::vector<std::string> tops, json params = json::object ())
{
  return {{"name", name}, {"type", type}, {"bottoms", bottoms}, {"tops", tops}, {"params", params}};
}

std::string
errorOf (const json& spec)
{
  try {
    Net net (spec, makeCPUBackend (1));
  }
  catch (const InvalidInput& e) {
    return e.what ();
  }
  return "NO EXCEPTION";
}

/** A small net with fan-out, Concat, Reshape and both losses (smooth, so finite differences work everywhere). */
json
branchySpec ()
{
  json l = json::array ();
  l.push_back (layer ("data", "Input", {}, {"data"}, {{"shape", {2, 2, 4, 4, 3}}}));
  l.push_back (layer ("label", "Input", {}, {"label"}, {{"shape", {2, 3}}}));
  l.push_back (layer ("target", "Input", {}, {"target"}, {{"shape", {2, 6}}}));
  l.push_back (layer ("conv", "Conv", {"data"}, {"conv"}, {{"num_output", 3}, {"kernel", 3}, {"pad", 1}, {"stride", {1, 2, 1}}}));
  l.push_back (layer ("fa", "InnerProduct", {"conv"}, {"fa"}, {{"num_output", 3}}));
  l.push_back (layer ("fb", "InnerProduct", {"conv"}, {"fb"}, {{"num_output", 3}}));
  l.push_back (layer ("cat", "Concat", {"fa", "fb"}, {"cat"}, {{"axis", 1}}));
  l.push_back (layer ("rs", "Reshape", {"cat"}, {"rs"}, {{"shape", {0, 2, -1}}}));
  l.push_back (layer ("cls", "SoftmaxWithLoss", {"rs", "label"}, {"loss_cls"}, {{"loss_weight", 0.5}}));
  l.push_back (layer ("box", "SmoothL1Loss", {"cat", "target"}, {"loss_box"}));
  return {{"name", "branchy"}, {"layers", l}};
}

void
fillRandom (Tensor& t, std::mt19937_64& rng, float lo, float hi)
{
  std::uniform_real_distribution<float> u (lo, hi);
  std::vector<float> v (static_cast<std::size_t> (t.numel ()));
  for (auto& x : v)
    x = u (rng);
  t.copyFrom (Tensor::fromVector (t.shape (), v));
}

TEST (Net, SpecErrorsNameTheLayer)
{
  const json base = branchySpec ();
  auto has = [] (const std::string& e, const std::string& what) {
    return e.find (what) != std::string::npos ? ::testing::AssertionSuccess ()
                                               : ::testing::AssertionFailure () << "'" << what << "' not in: " << e;
  };
  EXPECT_TRUE (has (errorOf (json::array ()), "not a JSON object"));
  EXPECT_TRUE (has (errorOf ({{"layers", json::array ()}}), "no \"layers\""));
  {
    json s = base;
    s["layers"][4]["type"] = "Convolution3D";
    const auto e = errorOf (s);
    EXPECT_TRUE (has (e, "'fa'"));
    EXPECT_TRUE (has (e, "unknown type 'Convolution3D'"));
  }
  {
    json s = base;
    s["layers"][5]["bottoms"] = {"nowhere"};
    const auto e = errorOf (s);
    EXPECT_TRUE (has (e, "'fb'"));
    EXPECT_TRUE (has (e, "bottom 'nowhere'"));
  }
  {
    json s = base;
    s["layers"][5]["tops"] = {"fa"};
    EXPECT_TRUE (has (errorOf (s), "top 'fa' is already produced by layer 'fa'"));
  }
  {
    json s = base;
    s["layers"][5]["name"] = "fa";
    EXPECT_TRUE (has (errorOf (s), "duplicate layer name"));
  }
  {
    json s = base; // conv reads its own descendant: a cycle
    s["layers"][3]["bottoms"] = {"cat"};
    const auto e = errorOf (s);
    EXPECT_TRUE (has (e, "cycle"));
  }
  {
    json s = base; // Concat of mismatching shapes
    s["layers"][5]["params"]["num_output"] = 4;
    s["layers"][6]["params"]["axis"] = 0;
    const auto e = errorOf (s);
    EXPECT_TRUE (has (e, "'cat'"));
  }
  {
    json s = base; // reshape that cannot fit
    s["layers"][7]["params"]["shape"] = {0, 5, -1};
    EXPECT_TRUE (has (errorOf (s), "'rs'"));
  }
  {
    json s = base; // loss labels of the wrong count
    s["layers"][1]["params"]["shape"] = {3, 3};
    EXPECT_TRUE (has (errorOf (s), "'cls'"));
  }
  {
    json s = base; // an input with a bottom
    s["layers"][0]["bottoms"] = {"label"};
    EXPECT_TRUE (has (errorOf (s), "'data'"));
  }
  {
    json s = base;
    s["layers"][3]["params"]["kernel"] = "three";
    EXPECT_TRUE (has (errorOf (s), "'conv'"));
  }
}

TEST (Net, FromFileErrorsNameTheFile)
{
  const auto dir = pcl::dss::test::tempDir ("net_file");
  EXPECT_THROW (Net::fromFile ((dir / "missing.json").string (), makeCPUBackend (1)), IOError);
  {
    std::ofstream (dir / "bad.json") << "{\"layers\": [";
  }
  try {
    Net::fromFile ((dir / "bad.json").string (), makeCPUBackend (1));
    FAIL ();
  }
  catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find ("bad.json"), std::string::npos);
    EXPECT_EQ (std::string (e.what ()).find ('\n'), std::string::npos) << "one line";
  }
  {
    std::ofstream (dir / "good.json") << branchySpec ().dump ();
  }
  auto net = Net::fromFile ((dir / "good.json").string (), makeCPUBackend (1));
  EXPECT_EQ (net->name (), "branchy");
  std::filesystem::remove_all (dir);
}

TEST (Net, TopologicalOrderSplitsAndOutputs)
{
  json s = branchySpec ();
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  std::vector<json> l (s["layers"].begin (), s["layers"].end ());
  std::shuffle (l.begin (), l.end (), rng);
  json shuffled = s;
  shuffled["layers"] = l;
  Net a (s, makeCPUBackend (1), Phase::Test, 5), b (shuffled, makeCPUBackend (1), Phase::Test, 5);
  // every layer runs after the producers of its bottoms
  std::set<std::string> made;
  for (const auto& ly : b.layers ()) {
    for (const auto& bt : ly->spec ().bottoms)
      EXPECT_TRUE (made.count (bt)) << ly->name () << " reads " << bt << " before it is made";
    for (const auto& t : ly->spec ().tops)
      made.insert (t);
  }
  // fan-out of conv (fa, fb) and cat (rs, box) got automatic splits
  EXPECT_NO_THROW (a.layer ("conv_split"));
  EXPECT_NO_THROW (a.layer ("cat_split"));
  EXPECT_EQ (a.layer ("conv_split").spec ().tops.size (), 2u);
  std::vector<std::string> outs = a.outputNames ();
  std::sort (outs.begin (), outs.end ());
  EXPECT_EQ (outs, (std::vector<std::string>{"loss_box", "loss_cls"}));
  EXPECT_EQ (a.inputNames (), (std::vector<std::string>{"data", "label", "target"}));
  // same weights (same seed, same parameter order) -> same losses, whatever the file order
  for (Net* n : {&a, &b}) {
    std::mt19937_64 r2 (3);
    fillRandom (n->blob ("data").data, r2, -1, 1);
    n->blob ("label").data.copyFrom (Tensor::fromVector ({2, 3}, {0.f, 1.f, 1.f, -1.f, 0.f, 1.f}));
    fillRandom (n->blob ("target").data, r2, -1, 1);
  }
  EXPECT_FLOAT_EQ (a.forward (), b.forward ());
  EXPECT_EQ (a.params ().size (), 6u);
  EXPECT_EQ (a.params ().count ("conv.weight"), 1u);
  EXPECT_EQ (a.params ().at ("conv.bias").lr_mult, 2.f);
  EXPECT_EQ (a.params ().at ("conv.bias").decay_mult, 0.f);
}

TEST (Net, WholeNetGradientMatchesFiniteDifferences)
{
  Net net (branchySpec (), makeCPUBackend (1), Phase::Train, 11);
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 1);
  fillRandom (net.blob ("data").data, rng, -1, 1);
  net.blob ("label").data.copyFrom (Tensor::fromVector ({2, 3}, {1.f, 0.f, 0.f, 1.f, -1.f, 1.f}));
  fillRandom (net.blob ("target").data, rng, -0.3f, 0.3f);
  net.zeroParamDiffs ();
  const float l0 = net.forward ();
  EXPECT_TRUE (std::isfinite (l0));
  net.backward ();
  // float32 forward: step 1e-2 on weights of size ~1, tolerance 2% of the gradient scale
  for (auto& kv : net.params ()) {
    Tensor& w = kv.second.blob->data;
    const auto g = kv.second.blob->diff.toVector ();
    double scale = 1e-6;
    for (float x : g)
      scale = std::max (scale, static_cast<double> (std::abs (x)));
    std::vector<float> v = w.toVector ();
    for (std::size_t i = 0; i < v.size (); i += std::max<std::size_t> (1, v.size () / 7)) {
      const float x0 = v[i];
      const float h = 1e-2f;
      v[i] = x0 + h;
      w.copyFrom (Tensor::fromVector (w.shape (), v));
      const double fp = net.forward ();
      v[i] = x0 - h;
      w.copyFrom (Tensor::fromVector (w.shape (), v));
      const double fm = net.forward ();
      v[i] = x0;
      w.copyFrom (Tensor::fromVector (w.shape (), v));
      const double fd = (fp - fm) / (2.0 * h);
      EXPECT_NEAR (g[i], fd, 2e-2 * scale) << kv.first << "[" << i << "]";
    }
  }
  // the data gradient is not computed (nothing upstream learns), so its diff stays unallocated
  EXPECT_FALSE (net.blob ("data").diff.allocated ());
}

TEST (Net, TestPhaseSharesMemoryAndKeepsOutputs)
{
  // a chain: data -> c1 -> p1 -> c2 -> p2 -> fc; in the test phase c1's and c2's storage can be reused
  json l = json::array ();
  l.push_back (layer ("data", "Input", {}, {"data"}, {{"shape", {1, 2, 12, 12, 12}}}));
  l.push_back (layer ("c1", "Conv", {"data"}, {"c1"}, {{"num_output", 6}, {"kernel", 3}, {"pad", 1}, {"relu", true}}));
  l.push_back (layer ("p1", "Pool", {"c1"}, {"p1"}, {{"kernel", 2}}));
  l.push_back (layer ("c2", "Conv", {"p1"}, {"c2"}, {{"num_output", 6}, {"kernel", 3}, {"pad", 1}, {"relu", true}}));
  l.push_back (layer ("p2", "Pool", {"c2"}, {"p2"}, {{"kernel", 2}}));
  l.push_back (layer ("fc", "InnerProduct", {"p2"}, {"fc"}, {{"num_output", 5}}));
  const json spec{{"name", "chain"}, {"layers", l}};
  Net train (spec, makeCPUBackend (1), Phase::Train, 9), test (spec, makeCPUBackend (1), Phase::Test, 9);
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 2);
  fillRandom (train.blob ("data").data, rng, -1, 1);
  test.blob ("data").data.copyFrom (train.blob ("data").data);
  train.forward ();
  test.forward ();
  EXPECT_EQ (train.blob ("fc").data.toVector (), test.blob ("fc").data.toVector ());
  const auto mt = train.memory (), ms = test.memory ();
  EXPECT_LT (ms.activations, mt.activations);
  EXPECT_EQ (ms.activation_diffs, 0u);
  // c2 and p2 can reuse the storage of c1 / p1 once their readers have run
  std::size_t all = 0;
  for (const auto& n : test.blobNames ())
    all += test.blob (n).data.bytes ();
  EXPECT_LT (ms.activations, all);
  EXPECT_NE (ms.toString ().find ("MiB"), std::string::npos);
  // keepBlobs keeps an intermediate value intact
  test.keepBlobs ({"c1"});
  test.forward ();
  EXPECT_EQ (train.blob ("c1").data.toVector (), test.blob ("c1").data.toVector ());
  EXPECT_THROW (test.keepBlobs ({"nope"}), InvalidInput);
  EXPECT_THROW (test.backward (), InvalidInput);
  // switching phases back and forth keeps working
  test.setPhase (Phase::Train);
  test.forward ();
  test.backward ();
  EXPECT_GT (test.memory ().activation_diffs, 0u);
  // a new input shape flows through
  test.setPhase (Phase::Test);
  EXPECT_THROW (test.reshapeInput ("data", {1, 2, 16, 16, 16}), InvalidInput); // fc weights fixed at 5 x 162
  EXPECT_EQ (test.blob ("data").data.shape (), (Shape{1, 2, 12, 12, 12}));      // unchanged after the failure
  EXPECT_THROW (test.reshapeInput ("nope", {1}), InvalidInput);
  test.reshapeInput ("data", {3, 2, 12, 12, 12});
  EXPECT_EQ (test.blob ("fc").data.shape (), (Shape{3, 5}));
}

TEST (Net, PaperRpnFlopsAreCountedExactly)
{
  const auto path = pcl::dss::test::sourceDir () / "models" / "rpn_paper.json";
  if (!std::filesystem::exists (path))
    GTEST_SKIP () << "models/rpn_paper.json not present";
  auto net = Net::fromFile (path.string (), makeCPUBackend (1), Phase::Test);
  // conv k^3 on (C -> O) at output D x H x W: 2 * O * D*H*W * C * k^3 (the shapes of DESIGN.md)
  auto conv = [] (double c, double o, double k, double d, double h, double w) { return 2.0 * o * d * h * w * c * k * k * k; };
  const double want = conv (3, 96, 5, 208, 208, 100) + conv (96, 192, 3, 104, 104, 50) + conv (192, 192, 1, 52, 52, 25) +
                      conv (192, 8, 2, 53, 53, 26) + conv (192, 24, 2, 53, 53, 26) + conv (192, 384, 3, 52, 52, 25) +
                      conv (384, 30, 5, 53, 53, 26) + conv (384, 90, 5, 53, 53, 26);
  EXPECT_DOUBLE_EQ (net->flops (), want);
  EXPECT_GT (want, 1.9e12);
  EXPECT_LT (want, 2.1e12);
  EXPECT_EQ (net->blob ("score_l1").data.shape (), (Shape{1, 8, 53, 53, 26}));
  EXPECT_EQ (net->blob ("bbox_l2").data.shape (), (Shape{1, 90, 53, 53, 26}));
  // the test-phase plan shares storage: far less than the sum of all activations (conv1 alone is 1.66 GB)
  std::size_t all = 0;
  for (const auto& n : net->blobNames ())
    all += net->blob (n).data.bytes ();
  const auto m = net->memory ();
  EXPECT_LT (m.activations, all * 3 / 4);
  EXPECT_GE (m.activations, net->blob ("conv1").data.bytes () + net->blob ("pool1").data.bytes ());
}

/** The overfitting test: conv3d -> relu -> pool -> ip -> softmax loss memorises 24 random volumes with random
 * labels (4 classes) to > 99% training accuracy. */
TEST (Net, TinyNetOverfitsRandomLabels)
{
  const int N = 24, K = 4;
  json l = json::array ();
  l.push_back (layer ("data", "Input", {}, {"data"}, {{"shape", {N, 2, 6, 6, 6}}}));
  l.push_back (layer ("label", "Input", {}, {"label"}, {{"shape", {N}}}));
  l.push_back (layer ("conv1", "Conv", {"data"}, {"conv1"}, {{"num_output", 8}, {"kernel", 3}, {"pad", 1}}));
  l.push_back (layer ("relu1", "ReLU", {"conv1"}, {"relu1"}));
  l.push_back (layer ("pool1", "Pool", {"relu1"}, {"pool1"}, {{"kernel", 2}}));
  l.push_back (layer ("fc", "InnerProduct", {"pool1"}, {"fc"}, {{"num_output", K}, {"weight_std", 0.05}}));
  l.push_back (layer ("loss", "SoftmaxWithLoss", {"fc", "label"}, {"loss"}));
  const json spec{{"name", "overfit"}, {"layers", l}};
  auto net = std::make_shared<Net> (spec, makeCPUBackend (2), Phase::Train, 21);
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 3);
  fillRandom (net->blob ("data").data, rng, -1, 1);
  std::vector<float> labels (N);
  std::uniform_int_distribution<int> cls (0, K - 1);
  for (auto& x : labels)
    x = static_cast<float> (cls (rng));
  net->blob ("label").data.copyFrom (Tensor::fromVector ({N}, labels));
  SolverParams sp;
  sp.base_lr = 0.05f;
  sp.momentum = 0.9f;
  sp.weight_decay = 0.f;
  SGDSolver solver (net, sp);
  float loss = 0.f;
  auto accuracy = [&] {
    const auto s = net->blob ("fc").data.toVector ();
    int ok = 0;
    for (int i = 0; i < N; ++i)
      ok += std::max_element (s.begin () + i * K, s.begin () + (i + 1) * K) - (s.begin () + i * K) ==
            static_cast<long> (labels[static_cast<std::size_t> (i)]);
    return static_cast<double> (ok) / N;
  };
  const float l0 = solver.step ();
  double acc = 0;
  for (int it = 0; it < 300 && acc <= 0.99; ++it) {
    loss = solver.step ();
    if (it % 10 == 9) {
      net->forward ();
      acc = accuracy ();
    }
  }
  EXPECT_GT (acc, 0.99) << "loss " << l0 << " -> " << loss;
  EXPECT_LT (loss, 0.5f * l0);
}

} // namespace
