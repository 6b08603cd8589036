/*
 * pcl_dss: every CPU layer's forward against a float64 reference, its backward against the float64 analytic
 * backward, and that analytic backward against central finite differences (relative error < 1e-4), on random
 * shapes. Also LayerSpec parsing and WindowParams.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "nets_reference.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/layer.h>

#include <gtest/gtest.h>

#include <dss_test_utils.h>

#include <numeric>

using namespace pcl::dss;
using ref::Vec;
using nlohmann::json;

namespace {

std::int64_t
ri (std::mt19937_64& rng, std::int64_t lo, std::int64_t hi)
{
  return std::uniform_int_distribution<std::int64_t> (lo, hi) (rng);
}

LayerSpec
spec (const std::string& type, const json& params, int bottoms = 1, int tops = 1)
{
  LayerSpec s;
  s.name = "l_" + type;
  s.type = type;
  for (int i = 0; i < bottoms; ++i)
    s.bottoms.push_back ("b" + std::to_string (i));
  for (int i = 0; i < tops; ++i)
    s.tops.push_back ("t" + std::to_string (i));
  s.params = params;
  return s;
}

/** Distinct values (shuffled grid with jitter): no ties for max pooling, finite differences stay on one side. */
Vec
distinct (std::mt19937_64& rng, std::size_t n)
{
  Vec v (n);
  std::iota (v.begin (), v.end (), 0.0);
  std::shuffle (v.begin (), v.end (), rng);
  for (auto& x : v)
    x = (x - static_cast<double> (n) / 2) / static_cast<double> (n) * 4.0;
  return v;
}

ref::Case
convCase (std::mt19937_64& rng, int spatial)
{
  ref::Geo g;
  g.n = ri (rng, 1, 2);
  g.c = ri (rng, 1, 4);
  g.o = ri (rng, 1, 5);
  json kernel = json::array (), stride = json::array (), pad = json::array ();
  Shape bs{g.n, g.c};
  for (int i = 3 - spatial; i < 3; ++i) {
    g.k[i] = ri (rng, 1, 3);
    g.s[i] = ri (rng, 1, 2);
    g.p[i] = ri (rng, 0, g.k[i] - 1);
    g.in[i] = ri (rng, std::max<std::int64_t> (g.k[i], 2), 7);
    kernel.push_back (g.k[i]);
    stride.push_back (g.s[i]);
    pad.push_back (g.p[i]);
    bs.push_back (g.in[i]);
  }
  g.finish ();
  const bool bias = ri (rng, 0, 3) != 0, relu = ri (rng, 0, 1) == 1;
  ref::Case c;
  c.spec = spec ("Conv", {{"num_output", g.o}, {"kernel", kernel}, {"stride", stride}, {"pad", pad}, {"bias", bias},
                          {"relu", relu}});
  c.bottom_shapes = {bs};
  c.bottoms = {ref::randVec (rng, static_cast<std::size_t> (shapeNumel (bs)))};
  c.grad = {true};
  c.refForward = [g, bias, relu] (const std::vector<Vec>& b, const std::vector<Vec>& p) {
    return std::vector<Vec>{ref::convFwd (g, b[0], p[0], bias ? &p[1] : nullptr, relu)};
  };
  c.refBackward = [g, bias, relu] (const std::vector<Vec>& b, const std::vector<Vec>& p, const std::vector<Vec>& dy,
                                   std::vector<Vec>& db, std::vector<Vec>& dp) {
    const Vec y = ref::convFwd (g, b[0], p[0], bias ? &p[1] : nullptr, relu);
    Vec dx, dw, dbias;
    ref::convBwd (g, b[0], p[0], y, dy[0], relu, dx, dw, dbias);
    db = {dx};
    dp = {dw};
    if (bias)
      dp.push_back (dbias);
  };
  return c;
}

ref::Case
poolCase (std::mt19937_64& rng, int spatial)
{
  ref::Geo g;
  g.n = ri (rng, 1, 2);
  g.c = ri (rng, 1, 3);
  json kernel = json::array (), stride = json::array (), pad = json::array ();
  Shape bs{g.n, g.c};
  for (int i = 3 - spatial; i < 3; ++i) {
    g.k[i] = ri (rng, 1, 3);
    g.s[i] = ri (rng, 1, 3);
    g.p[i] = ri (rng, 0, g.k[i] - 1);
    g.in[i] = ri (rng, g.k[i], 8);
    kernel.push_back (g.k[i]);
    stride.push_back (g.s[i]);
    pad.push_back (g.p[i]);
    bs.push_back (g.in[i]);
  }
  g.finish ();
  ref::Case c;
  c.spec = spec ("Pool", {{"kernel", kernel}, {"stride", stride}, {"pad", pad}});
  c.bottom_shapes = {bs};
  c.bottoms = {distinct (rng, static_cast<std::size_t> (shapeNumel (bs)))};
  c.grad = {true};
  c.fwd_tol = 0;
  c.refForward = [g] (const std::vector<Vec>& b, const std::vector<Vec>&) {
    return std::vector<Vec>{ref::poolFwd (g, b[0])};
  };
  c.refBackward = [g] (const std::vector<Vec>& b, const std::vector<Vec>&, const std::vector<Vec>& dy,
                       std::vector<Vec>& db, std::vector<Vec>&) { db = {ref::poolBwd (g, b[0], dy[0])}; };
  return c;
}

class LayerGradient : public ::testing::TestWithParam<int>
{
protected:
  Backend::Ptr backend_ = makeCPUBackend (2);
};

TEST_P (LayerGradient, Conv3D)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 100 + GetParam ());
  auto c = convCase (rng, 3);
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, Conv2D)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 200 + GetParam ());
  auto c = convCase (rng, 2);
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, MaxPool3D)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 300 + GetParam ());
  auto c = poolCase (rng, 3);
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, MaxPool2D)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 400 + GetParam ());
  auto c = poolCase (rng, 2);
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, InnerProduct)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 500 + GetParam ());
  const std::int64_t N = ri (rng, 1, 4), O = ri (rng, 1, 6);
  Shape bs = GetParam () % 2 ? Shape{N, ri (rng, 1, 3), ri (rng, 1, 3), ri (rng, 1, 3), ri (rng, 1, 3)}
                             : Shape{N, ri (rng, 1, 20)};
  const std::int64_t K = shapeNumel (bs) / N;
  const bool bias = GetParam () != 2, relu = GetParam () % 3 == 1;
  ref::Case c;
  c.spec = spec ("InnerProduct", {{"num_output", O}, {"bias", bias}, {"relu", relu}});
  c.bottom_shapes = {bs};
  c.bottoms = {ref::randVec (rng, static_cast<std::size_t> (N * K))};
  c.grad = {true};
  c.refForward = [=] (const std::vector<Vec>& b, const std::vector<Vec>& p) {
    return std::vector<Vec>{ref::ipFwd (N, K, O, b[0], p[0], bias ? &p[1] : nullptr, relu)};
  };
  c.refBackward = [=] (const std::vector<Vec>& b, const std::vector<Vec>& p, const std::vector<Vec>& dy0,
                       std::vector<Vec>& db, std::vector<Vec>& dp) {
    const Vec y = ref::ipFwd (N, K, O, b[0], p[0], bias ? &p[1] : nullptr, relu);
    Vec dy = dy0[0];
    for (std::size_t i = 0; i < dy.size (); ++i)
      if (relu && !(y[i] > 0))
        dy[i] = 0;
    Vec dx (static_cast<std::size_t> (N * K), 0.0), dw (static_cast<std::size_t> (O * K), 0.0),
        dbias (static_cast<std::size_t> (O), 0.0);
    for (std::int64_t n = 0; n < N; ++n)
      for (std::int64_t o = 0; o < O; ++o) {
        const double g = dy[static_cast<std::size_t> (n * O + o)];
        dbias[static_cast<std::size_t> (o)] += g;
        for (std::int64_t k = 0; k < K; ++k) {
          dx[static_cast<std::size_t> (n * K + k)] += g * p[0][static_cast<std::size_t> (o * K + k)];
          dw[static_cast<std::size_t> (o * K + k)] += g * b[0][static_cast<std::size_t> (n * K + k)];
        }
      }
    db = {dx};
    dp = {dw};
    if (bias)
      dp.push_back (dbias);
  };
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, ReLU)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 600 + GetParam ());
  const Shape bs{ri (rng, 1, 3), ri (rng, 1, 4), ri (rng, 1, 5), ri (rng, 1, 5)};
  const double slope = GetParam () % 2 ? 0.1 : 0.0;
  ref::Case c;
  c.spec = spec ("ReLU", {{"negative_slope", slope}});
  c.bottom_shapes = {bs};
  Vec x = ref::randVec (rng, static_cast<std::size_t> (shapeNumel (bs)));
  for (auto& v : x)
    v = v < 0 ? v - 0.01 : v + 0.01; // away from the kink
  c.bottoms = {x};
  c.grad = {true};
  c.refForward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&) {
    Vec y = b[0];
    for (auto& v : y)
      v = v > 0 ? v : slope * v;
    return std::vector<Vec>{y};
  };
  c.refBackward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&, const std::vector<Vec>& dy,
                       std::vector<Vec>& db, std::vector<Vec>&) {
    Vec dx = dy[0];
    for (std::size_t i = 0; i < dx.size (); ++i)
      dx[i] *= b[0][i] > 0 ? 1.0 : slope;
    db = {dx};
  };
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, Concat)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 700 + GetParam ());
  const int axis = static_cast<int> (ri (rng, 0, 3));
  Shape base{ri (rng, 1, 3), ri (rng, 1, 3), ri (rng, 1, 4), ri (rng, 1, 4)};
  const int nb = static_cast<int> (ri (rng, 1, 3));
  ref::Case c;
  c.spec = spec ("Concat", {{"axis", axis}}, nb);
  std::vector<std::int64_t> sizes;
  for (int b = 0; b < nb; ++b) {
    Shape s = base;
    s[static_cast<std::size_t> (axis)] = ri (rng, 1, 3);
    sizes.push_back (s[static_cast<std::size_t> (axis)]);
    c.bottom_shapes.push_back (s);
    c.bottoms.push_back (ref::randVec (rng, static_cast<std::size_t> (shapeNumel (s))));
    c.grad.push_back (b != 1);
  }
  std::int64_t outer = 1, inner = 1, total = 0;
  for (int i = 0; i < axis; ++i)
    outer *= base[static_cast<std::size_t> (i)];
  for (std::size_t i = static_cast<std::size_t> (axis) + 1; i < base.size (); ++i)
    inner *= base[i];
  for (auto s : sizes)
    total += s;
  c.refForward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&) {
    Vec y;
    for (std::int64_t o = 0; o < outer; ++o)
      for (std::size_t k = 0; k < b.size (); ++k) {
        const std::int64_t chunk = sizes[k] * inner;
        y.insert (y.end (), b[k].begin () + o * chunk, b[k].begin () + (o + 1) * chunk);
      }
    return std::vector<Vec>{y};
  };
  c.refBackward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&, const std::vector<Vec>& dy,
                       std::vector<Vec>& db, std::vector<Vec>&) {
    db.assign (b.size (), Vec ());
    std::size_t pos = 0;
    for (std::int64_t o = 0; o < outer; ++o)
      for (std::size_t k = 0; k < b.size (); ++k) {
        const std::int64_t chunk = sizes[k] * inner;
        db[k].insert (db[k].end (), dy[0].begin () + static_cast<std::ptrdiff_t> (pos),
                      dy[0].begin () + static_cast<std::ptrdiff_t> (pos) + chunk);
        pos += static_cast<std::size_t> (chunk);
      }
    (void)total;
  };
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, ROIPooling)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 800 + GetParam ());
  const std::int64_t N = ri (rng, 1, 2), C = ri (rng, 1, 3), H = ri (rng, 4, 12), W = ri (rng, 4, 12);
  const std::int64_t R = ri (rng, 1, 4), ph = ri (rng, 1, 4), pw = ri (rng, 1, 4);
  const double scale = GetParam () % 2 ? 0.5 : 1.0;
  Vec rois;
  for (std::int64_t r = 0; r < R; ++r) {
    const double x1 = static_cast<double> (ri (rng, -2, static_cast<std::int64_t> (W / scale)));
    const double y1 = static_cast<double> (ri (rng, -2, static_cast<std::int64_t> (H / scale)));
    rois.insert (rois.end (), {static_cast<double> (ri (rng, 0, N - 1)), x1 + 0.3, y1 + 0.2,
                               x1 + static_cast<double> (ri (rng, 0, 12)) + 0.4,
                               y1 + static_cast<double> (ri (rng, 0, 12)) + 0.1});
  }
  ref::Case c;
  c.spec = spec ("ROIPooling", {{"pooled_h", ph}, {"pooled_w", pw}, {"spatial_scale", scale}}, 2);
  c.bottom_shapes = {{N, C, H, W}, {R, 5}};
  c.bottoms = {distinct (rng, static_cast<std::size_t> (N * C * H * W)), rois};
  c.grad = {true, false};
  c.fwd_tol = 0;
  c.refForward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&) {
    return std::vector<Vec>{ref::roiFwd (N, C, H, W, b[0], b[1], ph, pw, scale)};
  };
  c.refBackward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&, const std::vector<Vec>& dy,
                       std::vector<Vec>& db, std::vector<Vec>&) {
    std::vector<std::int64_t> arg;
    ref::roiFwd (N, C, H, W, b[0], b[1], ph, pw, scale, &arg);
    Vec dx (b[0].size (), 0.0);
    for (std::size_t o = 0; o < arg.size (); ++o)
      if (arg[o] >= 0)
        dx[static_cast<std::size_t> (arg[o])] += dy[0][o];
    db = {dx, Vec (b[1].size (), 0.0)};
  };
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, SoftmaxWithLoss)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 900 + GetParam ());
  const std::int64_t N = ri (rng, 1, 3), C = ri (rng, 2, 5);
  const bool spatial = GetParam () % 2 == 1, weighted = GetParam () >= 2;
  Shape ss{N, C};
  std::int64_t S = 1;
  if (spatial) {
    ss.push_back (ri (rng, 1, 3));
    ss.push_back (ri (rng, 1, 4));
    S = ss[2] * ss[3];
  }
  Vec lab (static_cast<std::size_t> (N * S));
  for (auto& l : lab)
    l = static_cast<double> (ri (rng, -1, C - 1));
  lab[0] = 0; // at least one valid label
  ref::Case c;
  c.spec = spec ("SoftmaxWithLoss", json::object (), weighted ? 3 : 2);
  c.bottom_shapes = {ss, spatial ? Shape{N, 1, ss[2], ss[3]} : Shape{N}};
  c.bottoms = {ref::randVec (rng, static_cast<std::size_t> (N * C * S), -3, 3), lab};
  c.grad = {true, false};
  if (weighted) {
    c.bottom_shapes.push_back (c.bottom_shapes[1]);
    c.bottoms.push_back (ref::randVec (rng, lab.size (), 0, 2));
    c.grad.push_back (false);
  }
  c.refForward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&) {
    return std::vector<Vec>{{ref::softmaxLoss (N, C, S, b[0], b[1], weighted ? &b[2] : nullptr)}};
  };
  c.refBackward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&, const std::vector<Vec>& dy,
                       std::vector<Vec>& db, std::vector<Vec>&) {
    Vec dx;
    ref::softmaxLoss (N, C, S, b[0], b[1], weighted ? &b[2] : nullptr, &dx, dy[0][0]);
    db = {dx, Vec (b[1].size (), 0.0)};
    if (weighted)
      db.push_back (Vec (b[1].size (), 0.0));
  };
  ref::checkLayer (c, *backend_, rng);
}

TEST_P (LayerGradient, SmoothL1Loss)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 1000 + GetParam ());
  const Shape s{ri (rng, 1, 3), ri (rng, 1, 6), ri (rng, 1, 4)};
  const bool weighted = GetParam () % 2 == 0;
  const double sigma = GetParam () >= 2 ? 3.0 : 1.0;
  ref::Case c;
  c.spec = spec ("SmoothL1Loss", {{"sigma", sigma}}, weighted ? 3 : 2);
  const auto n = static_cast<std::size_t> (shapeNumel (s));
  c.bottom_shapes = {s, s};
  c.bottoms = {ref::randVec (rng, n, -2, 2), ref::randVec (rng, n, -2, 2)};
  // keep |d| away from the switch point 1/sigma^2 so central differences stay on one branch
  for (std::size_t i = 0; i < n; ++i) {
    const double d = c.bottoms[0][i] - c.bottoms[1][i];
    if (std::abs (std::abs (d) - 1.0 / (sigma * sigma)) < 1e-3)
      c.bottoms[0][i] += 0.01;
  }
  c.grad = {true, true};
  if (weighted) {
    c.bottom_shapes.push_back (s);
    c.bottoms.push_back (ref::randVec (rng, n, 0, 2));
    c.grad.push_back (false);
  }
  const double norm = static_cast<double> (s[0]);
  c.refForward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&) {
    return std::vector<Vec>{{ref::smoothL1 (b[0], b[1], weighted ? &b[2] : nullptr, sigma, norm)}};
  };
  c.refBackward = [=] (const std::vector<Vec>& b, const std::vector<Vec>&, const std::vector<Vec>& dy,
                       std::vector<Vec>& db, std::vector<Vec>&) {
    Vec da, dbb;
    ref::smoothL1 (b[0], b[1], weighted ? &b[2] : nullptr, sigma, norm, &da, &dbb, dy[0][0]);
    db = {da, dbb};
  };
  ref::checkLayer (c, *backend_, rng);
}

INSTANTIATE_TEST_SUITE_P (RandomShapes, LayerGradient, ::testing::Range (0, 4));

// ------------------------------------------------------------------------------------------------------------
TEST (Layer, DropoutTrainMasksAndScalesTestIsIdentity)
{
  auto be = makeCPUBackend (2);
  auto l = be->createLayer (spec ("Dropout", {{"ratio", 0.3}}));
  Blob x, y;
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  const Shape s{4, 50, 50};
  x.data = ref::toTensor (s, ref::randVec (rng, 10000, 0.5, 1.5));
  std::vector<Blob*> b{&x}, t{&y};
  l->reshape (b, t);
  l->setPhase (Phase::Train);
  l->setSeed (7);
  l->forward (b, t);
  const auto xv = x.data.toVector (), yv = y.data.toVector ();
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < xv.size (); ++i) {
    if (yv[i] == 0.f)
      ++dropped;
    else
      EXPECT_NEAR (yv[i], xv[i] / 0.7f, 1e-5f);
  }
  EXPECT_NEAR (static_cast<double> (dropped) / 10000.0, 0.3, 0.03);
  // backward uses the same mask
  y.diff = Tensor::fromVector (s, std::vector<float> (10000, 1.f));
  x.diff = Tensor (s);
  l->backward (t, {true}, b);
  const auto dx = x.diff.toVector ();
  for (std::size_t i = 0; i < xv.size (); ++i)
    EXPECT_FLOAT_EQ (dx[i], yv[i] == 0.f ? 0.f : 1.f / 0.7f);
  // the RNG state round-trips: same state -> same mask
  const json st = l->state ();
  l->forward (b, t);
  const auto y1 = y.data.toVector ();
  l->setState (st);
  l->forward (b, t);
  EXPECT_EQ (y.data.toVector (), y1);
  EXPECT_THROW (l->setState (json{{"rng", "garbage"}}), InvalidInput);
  // test phase: identity
  l->setPhase (Phase::Test);
  l->forward (b, t);
  EXPECT_EQ (y.data.toVector (), xv);
  EXPECT_THROW (be->createLayer (spec ("Dropout", {{"ratio", 1.0}})), InvalidInput);
}

TEST (Layer, SoftmaxProbTopAndNormalizations)
{
  auto be = makeCPUBackend (1);
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  const Vec x = ref::randVec (rng, 2 * 3 * 4, -2, 2);
  const Vec lab{0, 2, -1, 1, 1, 1, 0, -1};
  const Vec wt = ref::randVec (rng, 8, 0.1, 2);
  for (const char* norm : {"valid", "batch", "weights", "none"}) {
    auto l = be->createLayer (spec ("SoftmaxWithLoss", {{"normalization", norm}}, 3, 2));
    Blob bx, bl, bw, loss, prob;
    bx.data = ref::toTensor ({2, 3, 4}, x);
    bl.data = ref::toTensor ({2, 4}, lab);
    bw.data = ref::toTensor ({2, 4}, wt);
    std::vector<Blob*> b{&bx, &bl, &bw}, t{&loss, &prob};
    l->reshape (b, t);
    l->forward (b, t);
    const double unnorm = ref::softmaxLoss (2, 3, 4, ref::roundToFloat (x), lab, nullptr) * 6; // 6 valid labels
    (void)unnorm;
    // weighted sum computed directly
    double s = 0, wsum = 0;
    for (std::int64_t n = 0; n < 2; ++n)
      for (std::int64_t j = 0; j < 4; ++j) {
        const double l0 = lab[static_cast<std::size_t> (n * 4 + j)];
        if (l0 < 0)
          continue;
        double z = 0;
        for (int c = 0; c < 3; ++c)
          z += std::exp (static_cast<float> (x[static_cast<std::size_t> ((n * 3 + c) * 4 + j)]));
        const double w = static_cast<float> (wt[static_cast<std::size_t> (n * 4 + j)]);
        s -= w * (static_cast<float> (x[static_cast<std::size_t> ((n * 3 + static_cast<int> (l0)) * 4 + j)]) - std::log (z));
        wsum += w;
      }
    const double denom = std::string (norm) == "valid" ? 6 : std::string (norm) == "batch" ? 2
                         : std::string (norm) == "weights" ? wsum : 1;
    EXPECT_NEAR (loss.data.toVector ()[0], s / denom, 1e-5 * std::abs (s / denom)) << norm;
    // probabilities sum to one along the class axis
    const auto p = prob.data.toVector ();
    for (int n = 0; n < 2; ++n)
      for (int j = 0; j < 4; ++j)
        EXPECT_NEAR (p[static_cast<std::size_t> ((n * 3 + 0) * 4 + j)] + p[static_cast<std::size_t> ((n * 3 + 1) * 4 + j)] +
                         p[static_cast<std::size_t> ((n * 3 + 2) * 4 + j)],
                     1.0, 1e-6);
  }
}

TEST (Layer, LossesRejectBadLabelsAndWeights)
{
  auto be = makeCPUBackend (1);
  auto l = be->createLayer (spec ("SoftmaxWithLoss", json::object (), 2));
  Blob bx, bl, loss;
  bx.data = Tensor::zeros ({2, 3});
  std::vector<Blob*> b{&bx, &bl}, t{&loss};
  for (float bad : {3.f, -2.f, 0.5f, std::numeric_limits<float>::quiet_NaN (), 1e30f}) {
    bl.data = Tensor::fromVector ({2}, {0.f, bad});
    l->reshape (b, t);
    EXPECT_THROW (l->forward (b, t), InvalidInput) << bad;
  }
  bl.data = Tensor::fromVector ({3}, {0.f, 1.f, 2.f});
  EXPECT_THROW (l->reshape (b, t), InvalidInput); // label count
  auto s = be->createLayer (spec ("SmoothL1Loss", json::object (), 3));
  Blob a, c, w;
  a.data = Tensor::zeros ({2, 2});
  c.data = Tensor::zeros ({2, 2});
  w.data = Tensor::fromVector ({2, 2}, {1.f, -1.f, 0.f, 1.f});
  std::vector<Blob*> b2{&a, &c, &w};
  s->reshape (b2, t);
  EXPECT_THROW (s->forward (b2, t), InvalidInput);
  c.data = Tensor::zeros ({2, 3});
  EXPECT_THROW (s->reshape (b2, t), InvalidInput);
}

TEST (Layer, ShapeErrorsNameTheLayer)
{
  auto be = makeCPUBackend (1);
  auto conv = be->createLayer (spec ("Conv", {{"num_output", 2}, {"kernel", {3, 3, 3}}}));
  Blob x, y;
  std::vector<Blob*> b{&x}, t{&y};
  x.data = Tensor ({1, 2, 5, 5}); // 2D input for a 3D kernel
  try {
    conv->reshape (b, t);
    FAIL () << "no throw";
  }
  catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("l_Conv"), std::string::npos) << e.what ();
  }
  x.data = Tensor ({1, 2, 2, 5, 5}); // smaller than the kernel
  EXPECT_THROW (conv->reshape (b, t), InvalidInput);
  x.data = Tensor ({1, 2, 5, 5, 5});
  conv->reshape (b, t);
  EXPECT_EQ (y.data.shape (), (Shape{1, 2, 3, 3, 3}));
  x.data = Tensor ({1, 3, 5, 5, 5}); // channel count changes after the weights exist
  EXPECT_THROW (conv->reshape (b, t), InvalidInput);
  EXPECT_THROW (be->createLayer (spec ("Conv", {{"kernel", 3}})), InvalidInput);             // no num_output
  EXPECT_THROW (be->createLayer (spec ("Conv", {{"num_output", 2}, {"kernel", {3, 3, 3, 3}}})), InvalidInput);
  EXPECT_THROW (be->createLayer (spec ("Conv", {{"num_output", 2}, {"kernel", 3}, {"stride", 0}})), InvalidInput);
  EXPECT_THROW (be->createLayer (spec ("Pool", {{"kernel", 2}, {"pad", 2}})), InvalidInput); // pad >= kernel
  EXPECT_THROW (be->createLayer (spec ("Pool", {{"kernel", 2}, {"method", "ave"}})), InvalidInput);
  EXPECT_THROW (be->createLayer (spec ("ROIPooling", {{"spatial_scale", -1.0}}, 2)), InvalidInput);
  auto roi = be->createLayer (spec ("ROIPooling", json::object (), 2));
  Blob f, r, o;
  f.data = Tensor::zeros ({1, 2, 8, 8});
  r.data = Tensor::fromVector ({1, 5}, {1.f, 0.f, 0.f, 4.f, 4.f}); // batch index 1 of 1
  std::vector<Blob*> rb{&f, &r}, rt{&o};
  roi->reshape (rb, rt);
  EXPECT_THROW (roi->forward (rb, rt), InvalidInput);
}

TEST (LayerSpec, JsonRoundTripAndErrors)
{
  const json j = {{"name", "c1"}, {"type", "Conv"}, {"bottoms", {"data"}}, {"tops", {"c1"}},
                  {"params", {{"num_output", 4}, {"kernel", 3}}}};
  const LayerSpec s = LayerSpec::fromJson (j);
  EXPECT_EQ (s.name, "c1");
  EXPECT_EQ (s.type, "Conv");
  EXPECT_EQ (s.bottoms, std::vector<std::string>{"data"});
  EXPECT_EQ (s.params.at ("num_output"), 4);
  EXPECT_EQ (LayerSpec::fromJson (s.toJson ()).toJson (), s.toJson ());
  EXPECT_THROW (LayerSpec::fromJson (json::array ()), InvalidInput);
  EXPECT_THROW (LayerSpec::fromJson ({{"type", "Conv"}}), InvalidInput);
  EXPECT_THROW (LayerSpec::fromJson ({{"name", "x"}}), InvalidInput);
  EXPECT_THROW (LayerSpec::fromJson ({{"name", "x"}, {"type", "ReLU"}, {"bottoms", 3}}), InvalidInput);
  EXPECT_THROW (LayerSpec::fromJson ({{"name", "x"}, {"type", "ReLU"}, {"tops", {""}}}), InvalidInput);
  EXPECT_THROW (LayerSpec::fromJson ({{"name", "x"}, {"type", "ReLU"}, {"params", 1}}), InvalidInput);
}

TEST (WindowParams, ParseAndOutputSize)
{
  const auto w = WindowParams::parse ({{"kernel", {5, 3, 3}}, {"stride", 2}, {"pad", {2, 1, 0}}}, 3, false, "");
  EXPECT_EQ (w.kernel, (std::vector<std::int64_t>{5, 3, 3}));
  EXPECT_EQ (w.stride, (std::vector<std::int64_t>{2, 2, 2}));
  EXPECT_EQ (w.pad, (std::vector<std::int64_t>{2, 1, 0}));
  EXPECT_EQ (w.outSize (0, 208), 104);
  EXPECT_EQ (w.outSize (2, 10), 4);
  const auto p = WindowParams::parse ({{"kernel", 2}}, 2, true, "");
  EXPECT_EQ (p.stride, (std::vector<std::int64_t>{2, 2}));
  EXPECT_THROW (WindowParams::parse ({{"kernel", {2, 2}}, {"pad", {1, 1, 1}}}, 2, false, ""), InvalidInput);
  EXPECT_THROW (WindowParams::parse ({{"stride", 1}}, 3, false, ""), InvalidInput);
  EXPECT_THROW (WindowParams::parse ({{"kernel", -1}}, 3, false, ""), InvalidInput);
}

} // namespace
