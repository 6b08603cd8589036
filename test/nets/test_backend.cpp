/*
 * pcl_dss: the CPU backend -- layer factory, and its (oneDNN) Conv / Pool / InnerProduct against the float64
 * reference at channel counts where oneDNN picks blocked layouts (16+ channels), forward and backward.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "nets_reference.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/cuda_backend.h>

#include <gtest/gtest.h>

#include <dss_test_utils.h>

using namespace pcl::dss;
using ref::Vec;
using nlohmann::json;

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
  }
  catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("'mystery'"), std::string::npos);
    EXPECT_NE (std::string (e.what ()).find ("'Deconv'"), std::string::npos);
  }
  if (!cudaBackendBuilt ()) {
    EXPECT_THROW (makeCUDABackend (DType::Float16), InvalidInput);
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
  c.refForward = [g] (const std::vector<Vec>& b, const std::vector<Vec>&) {
    return std::vector<Vec>{ref::poolFwd (g, b[0])};
  };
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
      p.blob->data.copyFrom (ref::toTensor (p.blob->data.shape (), ref::randVec (rng, static_cast<std::size_t> (p.blob->data.numel ()))));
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
