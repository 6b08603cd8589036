/*
 * pcl_dss: the CPU backend -- layer factory, and its (oneDNN) Conv / Pool / InnerProduct against the float64
 * reference at channel counts where oneDNN picks blocked layouts (16+ channels), forward and backward.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "nets_reference.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/net.h>

#include <gtest/gtest.h>

#include <dss_test_utils.h>

#include <algorithm>
#include <set>

using namespace pcl::dss;
using nlohmann::json;
using ref::Vec;

namespace {

std::int64_t
ri (std::mt19937_64& rng, std::int64_t lo, std::int64_t hi)
{
  return std::uniform_int_distribution<std::int64_t> (lo, hi) (rng);
}

TEST (CPUBackend, FactoryAndErrors)
{
  auto be = makeCPUBackend (2);
  EXPECT_EQ (be->device (), Device::CPU);
  EXPECT_EQ (be->storage (), DType::Float32);
  EXPECT_NE (be->name ().find ("2 threads"), std::string::npos);
  EXPECT_NE (be->name ().find (cpuBackendHasOneDNN () ? "onednn" : "naive"), std::string::npos);
#ifdef DSS_NETS_WITH_ONEDNN
  EXPECT_TRUE (cpuBackendHasOneDNN ());
#endif
  json params{{"num_output", 2}, {"kernel", 2}, {"shape", {1}}};
  for (const auto& t : be->layerTypes ()) {
    LayerSpec s;
    s.name = "x";
    s.type = t;
    s.params = params;
    EXPECT_NO_THROW (be->createLayer (s)) << t;
  }
  LayerSpec s;
  s.name = "mystery";
  s.type = "Deconv";
  try {
    be->createLayer (s);
    FAIL ();
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("'mystery'"), std::string::npos);
    EXPECT_NE (std::string (e.what ()).find ("'Deconv'"), std::string::npos);
  }
  if (!cudaBackendBuilt ()) {
    EXPECT_THROW (makeCUDABackend (DType::Float16), InvalidInput);
  }
}

TEST (LayerRegistry, EveryTypeHasEveryImplementation)
{
  const std::vector<std::string> types = registeredLayerTypes ();
  // the types the nets of models/ use, all registered (and nothing registered twice)
  for (const char* t : {"Conv", "Pool", "ReLU", "InnerProduct", "Dropout", "Concat", "Split", "ROIPooling",
                        "SoftmaxWithLoss", "SmoothL1Loss"})
    EXPECT_EQ (std::count (types.begin (), types.end (), t), 1) << t;
  EXPECT_EQ (std::set<std::string> (types.begin (), types.end ()).size (), types.size ());
  for (const auto& t : types) {
    EXPECT_TRUE (layerImplemented (t, Device::CPU)) << t;
    EXPECT_EQ (layerImplemented (t, Device::CUDA), cudaBackendBuilt ()) << t;
  }
  // the CPU backend creates exactly the registered types, each from the registry's factory
  EXPECT_EQ (makeCPUBackend (1)->layerTypes (), types);
  for (const char* t : {"Bogus", "Input", "Reshape", ""}) {
    EXPECT_FALSE (layerImplemented (t, Device::CPU)) << t;
    EXPECT_FALSE (layerImplemented (t, Device::CUDA)) << t;
  }
}

TEST (LayerRegistry, UnknownTypeThrowsNamingIt)
{
  LayerSpec s;
  s.name = "odd";
  s.type = "Bogus";
  try {
    makeCPUBackend (1)->createLayer (s);
    FAIL () << "no exception";
  } catch (const InvalidInput& e) {
    const std::string m = e.what ();
    EXPECT_EQ (m.rfind ("[pcl::dss::CPUBackend::createLayer]", 0), 0u) << m;
    EXPECT_NE (m.find ("layer 'odd': unknown type 'Bogus'"), std::string::npos) << m;
  }
}

class WideLayers : public ::testing::TestWithParam<int>
{
protected:
  Backend::Ptr be_ = makeCPUBackend (2);
};

TEST_P (WideLayers, Conv)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 40 + GetParam ());
  const int spatial = GetParam () % 2 ? 2 : 3;
  ref::Geo g;
  g.n = ri (rng, 1, 2);
  g.c = GetParam () == 0 ? 3 : ri (rng, 16, 32); // first-layer case (3 channels) and blocked cases
  g.o = ri (rng, 16, 40);
  json kernel = json::array (), stride = json::array (), pad = json::array ();
  Shape bs{g.n, g.c};
  for (int i = 3 - spatial; i < 3; ++i) {
    g.k[i] = ri (rng, 1, spatial == 3 ? 3 : 5);
    g.s[i] = ri (rng, 1, 2);
    g.p[i] = ri (rng, 0, g.k[i] / 2 + 1);
    g.in[i] = ri (rng, std::max<std::int64_t> (g.k[i], 4), spatial == 3 ? 8 : 14);
    kernel.push_back (g.k[i]);
    stride.push_back (g.s[i]);
    pad.push_back (g.p[i]);
    bs.push_back (g.in[i]);
  }
  g.finish ();
  const bool relu = GetParam () >= 2;
  ref::Case c;
  c.spec.name = "wide_conv";
  c.spec.type = "Conv";
  c.spec.bottoms = {"x"};
  c.spec.tops = {"y"};
  c.spec.params = {{"num_output", g.o}, {"kernel", kernel}, {"stride", stride}, {"pad", pad}, {"relu", relu}};
  c.bottom_shapes = {bs};
  c.bottoms = {ref::randVec (rng, static_cast<std::size_t> (shapeNumel (bs)))};
  c.grad = {true};
  c.fd_samples = 6;
  c.fwd_tol = 1e-5;
  c.bwd_tol = 1e-4;
  c.refForward = [g, relu] (const std::vector<Vec>& b, const std::vector<Vec>& p) {
    return std::vector<Vec>{ref::convFwd (g, b[0], p[0], &p[1], relu)};
  };
  c.refBackward = [g, relu] (const std::vector<Vec>& b, const std::vector<Vec>& p, const std::vector<Vec>& dy,
                             std::vector<Vec>& db, std::vector<Vec>& dp) {
    const Vec y = ref::convFwd (g, b[0], p[0], &p[1], relu);
    Vec dx, dw, dbias;
    ref::convBwd (g, b[0], p[0], y, dy[0], relu, dx, dw, dbias);
    db = {dx};
    dp = {dw, dbias};
  };
  ref::checkLayer (c, *be_, rng);
  // the test phase (inference primitives) gives the same forward
  ref::checkLayer (c, *be_, rng, Phase::Test);
}

TEST_P (WideLayers, Pool)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 50 + GetParam ());
  const int spatial = GetParam () % 2 ? 2 : 3;
  ref::Geo g;
  g.n = ri (rng, 1, 2);
  g.c = ri (rng, 16, 33);
  json kernel = json::array (), stride = json::array (), pad = json::array ();
  Shape bs{g.n, g.c};
  for (int i = 3 - spatial; i < 3; ++i) {
    g.k[i] = ri (rng, 2, 3);
    g.s[i] = ri (rng, 1, 2);
    g.p[i] = ri (rng, 0, g.k[i] - 1);
    g.in[i] = ri (rng, 5, 11); // odd and even sizes
    kernel.push_back (g.k[i]);
    stride.push_back (g.s[i]);
    pad.push_back (g.p[i]);
    bs.push_back (g.in[i]);
  }
  g.finish ();
  ref::Case c;
  c.spec.name = "wide_pool";
  c.spec.type = "Pool";
  c.spec.bottoms = {"x"};
  c.spec.tops = {"y"};
  c.spec.params = {{"kernel", kernel}, {"stride", stride}, {"pad", pad}};
  c.bottom_shapes = {bs};
  Vec x (static_cast<std::size_t> (shapeNumel (bs)));
  for (std::size_t i = 0; i < x.size (); ++i)
    x[i] = static_cast<double> ((i * 7919) % x.size ()) / static_cast<double> (x.size ()) - 0.5; // distinct
  c.bottoms = {x};
  c.grad = {true};
  c.fwd_tol = 0;
  c.refForward
      = [g] (const std::vector<Vec>& b, const std::vector<Vec>&) { return std::vector<Vec>{ref::poolFwd (g, b[0])}; };
  c.refBackward = [g] (const std::vector<Vec>& b, const std::vector<Vec>&, const std::vector<Vec>& dy,
                       std::vector<Vec>& db, std::vector<Vec>&) { db = {ref::poolBwd (g, b[0], dy[0])}; };
  ref::checkLayer (c, *be_, rng);
  ref::checkLayer (c, *be_, rng, Phase::Test);
}

TEST_P (WideLayers, InnerProduct)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 60 + GetParam ());
  const std::int64_t N = ri (rng, 1, 8), O = ri (rng, 16, 70);
  const Shape bs{N, ri (rng, 8, 32), 3, 3, 3};
  const std::int64_t K = shapeNumel (bs) / N;
  ref::Case c;
  c.spec.name = "wide_ip";
  c.spec.type = "InnerProduct";
  c.spec.bottoms = {"x"};
  c.spec.tops = {"y"};
  c.spec.params = {{"num_output", O}};
  c.bottom_shapes = {bs};
  c.bottoms = {ref::randVec (rng, static_cast<std::size_t> (N * K))};
  c.grad = {true};
  c.fd_samples = 6;
  c.refForward = [=] (const std::vector<Vec>& b, const std::vector<Vec>& p) {
    return std::vector<Vec>{ref::ipFwd (N, K, O, b[0], p[0], &p[1], false)};
  };
  c.refBackward = [=] (const std::vector<Vec>& b, const std::vector<Vec>& p, const std::vector<Vec>& dy,
                       std::vector<Vec>& db, std::vector<Vec>& dp) {
    Vec dx (static_cast<std::size_t> (N * K), 0.0), dw (static_cast<std::size_t> (O * K), 0.0),
        dbias (static_cast<std::size_t> (O), 0.0);
    for (std::int64_t n = 0; n < N; ++n)
      for (std::int64_t o = 0; o < O; ++o) {
        const double gg = dy[0][static_cast<std::size_t> (n * O + o)];
        dbias[static_cast<std::size_t> (o)] += gg;
        for (std::int64_t k = 0; k < K; ++k) {
          dx[static_cast<std::size_t> (n * K + k)] += gg * p[0][static_cast<std::size_t> (o * K + k)];
          dw[static_cast<std::size_t> (o * K + k)] += gg * b[0][static_cast<std::size_t> (n * K + k)];
        }
      }
    db = {dx};
    dp = {dw, dbias};
  };
  ref::checkLayer (c, *be_, rng);
}

INSTANTIATE_TEST_SUITE_P (RandomShapes, WideLayers, ::testing::Range (0, 4));

/** A Conv -> Pool -> (Conv, Conv) -> Pool -> Conv chain like the RPN's, in the test phase, where the blobs between
 *  the oneDNN layers stay in the blocked layout (Layer::setNativeLayout): outputs and a kept intermediate blob
 *  must equal the float64 reference chain. Channel counts include ones that are not multiples of 16 (padded blocks
 *  that do not fit a plain blob's storage fall back to plain) and 2D and 3D. */
class NativeLayoutChain : public ::testing::TestWithParam<int>
{
};

TEST_P (NativeLayoutChain, MatchesFloat64Reference)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 90 + GetParam ());
  const int spatial = GetParam () % 2 ? 2 : 3;
  const std::int64_t c0 = GetParam () < 2 ? 3 : 16;
  const std::int64_t c1 = GetParam () < 2 ? 32 : 17, c2 = ri (rng, 14, 33), c3 = ri (rng, 1, 20), c4 = ri (rng, 2, 9);
  const std::int64_t n = ri (rng, 1, 2), side = spatial == 3 ? 10 : 20;
  const json k3 = spatial == 3 ? json{3, 3, 3} : json{3, 3}, k2 = spatial == 3 ? json{2, 2, 2} : json{2, 2};
  const json k1 = spatial == 3 ? json{1, 1, 1} : json{1, 1};
  Shape in{n, c0};
  for (int i = 0; i < spatial; ++i)
    in.push_back (side - i);
  auto conv = [] (const char* name, const char* bottom, std::int64_t o, const json& k, int pad, bool relu) {
    return json{{"name", name},
                {"type", "Conv"},
                {"bottoms", {bottom}},
                {"tops", {name}},
                {"params", {{"num_output", o}, {"kernel", k}, {"pad", pad}, {"relu", relu}}}};
  };
  auto pool = [] (const char* name, const char* bottom, const json& k, int stride, int pad) {
    return json{{"name", name},
                {"type", "Pool"},
                {"bottoms", {bottom}},
                {"tops", {name}},
                {"params", {{"kernel", k}, {"stride", stride}, {"pad", pad}}}};
  };
  json layers = json::array ();
  layers.push_back ({{"name", "data"}, {"type", "Input"}, {"tops", {"data"}}, {"params", {{"shape", in}}}});
  layers.push_back (conv ("conv1", "data", c1, k3, 1, true));
  layers.push_back (pool ("pool1", "conv1", k2, 2, 0));
  layers.push_back (conv ("conv2", "pool1", c2, k3, 1, true));
  layers.push_back (conv ("conv3", "pool1", c3, k1, 0, false));
  layers.push_back (pool ("pool2", "conv2", k2, 1, 1));
  layers.push_back (conv ("head", "pool2", c4, k3, 1, false));
  Net net ({{"name", "chain"}, {"layers", layers}}, makeCPUBackend (2), Phase::Test, 3);
  const bool keep = GetParam () == 2;
  if (keep)
    net.keepBlobs ({"pool1"});
  for (auto& kv : net.params ())
    if (kv.first.find (".bias") != std::string::npos)
      kv.second.blob->data.copyFrom (ref::toTensor (
          kv.second.blob->data.shape (), ref::randVec (rng, static_cast<std::size_t> (kv.second.blob->data.numel ()))));
  const Vec x = ref::roundToFloat (ref::randVec (rng, static_cast<std::size_t> (shapeNumel (in))));
  net.blob ("data").data.copyFrom (ref::toTensor (in, x));
  net.forward ();
  net.forward (); // again: the cached primitives and recorded layouts give the same result

  // float64 reference of the same chain
  auto geo = [&] (const Shape& s, std::int64_t o, int k, int stride, int pad) {
    ref::Geo g;
    g.n = s[0];
    g.c = s[1];
    g.o = o;
    for (int i = 3 - spatial, j = 2; i < 3; ++i, ++j) {
      g.in[i] = s[static_cast<std::size_t> (j)];
      g.k[i] = k;
      g.s[i] = stride;
      g.p[i] = pad;
    }
    g.finish ();
    return g;
  };
  auto outShape = [&] (const ref::Geo& g, std::int64_t c) {
    Shape s{g.n, c};
    for (int i = 3 - spatial; i < 3; ++i)
      s.push_back (g.out[i]);
    return s;
  };
  auto w = [&] (const std::string& l) { return ref::toDouble (net.params ().at (l + ".weight").blob->data); };
  auto b = [&] (const std::string& l) { return ref::toDouble (net.params ().at (l + ".bias").blob->data); };
  const Vec bias_conv1 = b ("conv1"), bias_conv2 = b ("conv2"), bias_conv3 = b ("conv3"), bias_head = b ("head");
  const ref::Geo g1 = geo (in, c1, 3, 1, 1);
  const Vec y1 = ref::convFwd (g1, x, w ("conv1"), &bias_conv1, true);
  const Shape s1 = outShape (g1, c1);
  const ref::Geo gp1 = geo (s1, c1, 2, 2, 0);
  const Vec p1 = ref::poolFwd (gp1, y1);
  const Shape sp1 = outShape (gp1, c1);
  const ref::Geo g2 = geo (sp1, c2, 3, 1, 1), g3 = geo (sp1, c3, 1, 1, 0);
  const Vec y2 = ref::convFwd (g2, p1, w ("conv2"), &bias_conv2, true);
  const Vec y3 = ref::convFwd (g3, p1, w ("conv3"), &bias_conv3, false);
  const ref::Geo gp2 = geo (outShape (g2, c2), c2, 2, 1, 1);
  const Vec p2 = ref::poolFwd (gp2, y2);
  const ref::Geo g4 = geo (outShape (gp2, c2), c4, 3, 1, 1);
  const Vec y4 = ref::convFwd (g4, p2, w ("head"), &bias_head, false);

  ASSERT_EQ (net.blob ("head").data.shape (), outShape (g4, c4));
  ASSERT_EQ (net.blob ("conv3").data.shape (), outShape (g3, c3));
  ref::expectClose (ref::toDouble (net.blob ("head").data), y4, 1e-4, "head");
  ref::expectClose (ref::toDouble (net.blob ("conv3").data), y3, 1e-4, "conv3");
  if (keep)
    ref::expectClose (ref::toDouble (net.blob ("pool1").data), p1, 1e-5, "kept pool1");

  // the train phase (plain layouts everywhere) agrees with the test phase
  const Vec head_test = ref::toDouble (net.blob ("head").data);
  net.setPhase (Phase::Train);
  net.blob ("data").data.copyFrom (ref::toTensor (in, x));
  net.forward ();
  ref::expectClose (ref::toDouble (net.blob ("head").data), head_test, 1e-5, "train vs test phase");
}

INSTANTIATE_TEST_SUITE_P (Variants, NativeLayoutChain, ::testing::Range (0, 4));

TEST (CPUBackend, ParamGradientsAccumulate)
{
  // backward adds to the params' diffs (the solver zeroes them): two backward passes give twice the gradient
  auto be = makeCPUBackend (1);
  for (const char* type : {"Conv", "InnerProduct"}) {
    LayerSpec s;
    s.name = "acc";
    s.type = type;
    s.params = {{"num_output", 17}, {"kernel", 3}};
    s.bottoms = {"x"};
    s.tops = {"y"};
    auto l = be->createLayer (s);
    Blob x, y;
    std::mt19937_64 rng (5);
    x.data = ref::toTensor ({2, 16, 5, 5, 5}, ref::randVec (rng, 2 * 16 * 125));
    x.diff = Tensor ({2, 16, 5, 5, 5});
    std::vector<Blob*> b{&x}, t{&y};
    l->reshape (b, t);
    for (auto& p : l->params ()) {
      p.blob->data.copyFrom (
          ref::toTensor (p.blob->data.shape (), ref::randVec (rng, static_cast<std::size_t> (p.blob->data.numel ()))));
      p.blob->diff.zero ();
    }
    l->forward (b, t);
    y.diff = ref::toTensor (y.data.shape (), ref::randVec (rng, static_cast<std::size_t> (y.data.numel ())));
    l->backward (t, {true}, b);
    const auto once = l->params ()[0].blob->diff.toVector ();
    const auto dx1 = x.diff.toVector ();
    l->backward (t, {true}, b);
    const auto twice = l->params ()[0].blob->diff.toVector ();
    for (std::size_t i = 0; i < once.size (); ++i)
      ASSERT_NEAR (twice[i], 2 * once[i], 1e-4 * (1 + std::abs (once[i]))) << type;
    EXPECT_EQ (x.diff.toVector (), dx1) << type << ": bottom diffs are overwritten, not accumulated";
  }
}

} // namespace
