/*
 * pcl_dss: float64 reference implementations of the nets layers (forward and analytic backward), written
 * independently of nets/src as plain loops, plus the harness that checks a CPU layer against them and checks the
 * reference gradients against central finite differences.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/layer.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace ref {

using Vec = std::vector<double>;

/** Window geometry with 3 spatial axes (2D: depth 1). */
struct Geo
{
  std::int64_t n = 1, c = 1, o = 1;
  std::int64_t in[3] = {1, 1, 1}, k[3] = {1, 1, 1}, s[3] = {1, 1, 1}, p[3] = {0, 0, 0}, out[3] = {1, 1, 1};
  void
  finish ()
  {
    for (int i = 0; i < 3; ++i)
      out[i] = (in[i] + 2 * p[i] - k[i]) / s[i] + 1;
  }
  std::int64_t
  isz () const
  {
    return in[0] * in[1] * in[2];
  }
  std::int64_t
  osz () const
  {
    return out[0] * out[1] * out[2];
  }
  std::int64_t
  ksz () const
  {
    return k[0] * k[1] * k[2];
  }
};

/** Calls f(out_flat, in_flat_or_-1, kernel_flat) for every output position and kernel tap. */
template <typename F>
void
forWindow (const Geo& g, F&& f)
{
  for (std::int64_t od = 0; od < g.out[0]; ++od)
    for (std::int64_t oh = 0; oh < g.out[1]; ++oh)
      for (std::int64_t ow = 0; ow < g.out[2]; ++ow)
        for (std::int64_t kd = 0; kd < g.k[0]; ++kd)
          for (std::int64_t kh = 0; kh < g.k[1]; ++kh)
            for (std::int64_t kw = 0; kw < g.k[2]; ++kw) {
              const std::int64_t id = od * g.s[0] - g.p[0] + kd, ih = oh * g.s[1] - g.p[1] + kh,
                                 iw = ow * g.s[2] - g.p[2] + kw;
              const bool in = id >= 0 && id < g.in[0] && ih >= 0 && ih < g.in[1] && iw >= 0 && iw < g.in[2];
              f ((od * g.out[1] + oh) * g.out[2] + ow, in ? (id * g.in[1] + ih) * g.in[2] + iw : -1,
                 (kd * g.k[1] + kh) * g.k[2] + kw);
            }
}

/** y = conv(x, w) + b, optional ReLU. */
inline Vec
convFwd (const Geo& g, const Vec& x, const Vec& w, const Vec* b, bool relu)
{
  Vec y (static_cast<std::size_t> (g.n * g.o * g.osz ()), 0.0);
  for (std::int64_t n = 0; n < g.n; ++n)
    for (std::int64_t o = 0; o < g.o; ++o) {
      double* yo = &y[static_cast<std::size_t> ((n * g.o + o) * g.osz ())];
      for (std::int64_t c = 0; c < g.c; ++c) {
        const double* xc = &x[static_cast<std::size_t> ((n * g.c + c) * g.isz ())];
        const double* wc = &w[static_cast<std::size_t> ((o * g.c + c) * g.ksz ())];
        forWindow (g, [&] (std::int64_t oi, std::int64_t ii, std::int64_t ki) {
          if (ii >= 0)
            yo[oi] += xc[ii] * wc[ki];
        });
      }
      for (std::int64_t i = 0; i < g.osz (); ++i) {
        if (b)
          yo[i] += (*b)[static_cast<std::size_t> (o)];
        if (relu && yo[i] < 0)
          yo[i] = 0;
      }
    }
  return y;
}

/** Gradients of conv given y (for the fused ReLU mask) and dy. */
inline void
convBwd (const Geo& g, const Vec& x, const Vec& w, const Vec& y, const Vec& dy0, bool relu, Vec& dx, Vec& dw, Vec& db)
{
  Vec dy = dy0;
  if (relu)
    for (std::size_t i = 0; i < dy.size (); ++i)
      dy[i] = y[i] > 0 ? dy[i] : 0.0;
  dx.assign (x.size (), 0.0);
  dw.assign (w.size (), 0.0);
  db.assign (static_cast<std::size_t> (g.o), 0.0);
  for (std::int64_t n = 0; n < g.n; ++n)
    for (std::int64_t o = 0; o < g.o; ++o) {
      const double* dyo = &dy[static_cast<std::size_t> ((n * g.o + o) * g.osz ())];
      for (std::int64_t i = 0; i < g.osz (); ++i)
        db[static_cast<std::size_t> (o)] += dyo[i];
      for (std::int64_t c = 0; c < g.c; ++c) {
        const std::size_t xo = static_cast<std::size_t> ((n * g.c + c) * g.isz ());
        const std::size_t wo = static_cast<std::size_t> ((o * g.c + c) * g.ksz ());
        forWindow (g, [&] (std::int64_t oi, std::int64_t ii, std::int64_t ki) {
          if (ii < 0)
            return;
          dx[xo + static_cast<std::size_t> (ii)] += dyo[oi] * w[wo + static_cast<std::size_t> (ki)];
          dw[wo + static_cast<std::size_t> (ki)] += dyo[oi] * x[xo + static_cast<std::size_t> (ii)];
        });
      }
    }
}

/** Max pooling (padding never wins); arg receives the input index of each max. */
inline Vec
poolFwd (const Geo& g, const Vec& x, std::vector<std::int64_t>* arg = nullptr)
{
  const std::int64_t planes = g.n * g.c;
  Vec y (static_cast<std::size_t> (planes * g.osz ()), -std::numeric_limits<double>::infinity ());
  if (arg)
    arg->assign (y.size (), -1);
  for (std::int64_t pl = 0; pl < planes; ++pl) {
    const double* xp = &x[static_cast<std::size_t> (pl * g.isz ())];
    forWindow (g, [&] (std::int64_t oi, std::int64_t ii, std::int64_t) {
      const std::size_t o = static_cast<std::size_t> (pl * g.osz () + oi);
      if (ii >= 0 && xp[ii] > y[o]) {
        y[o] = xp[ii];
        if (arg)
          (*arg)[o] = pl * g.isz () + ii;
      }
    });
  }
  return y;
}

/** Gradient of max pooling. */
inline Vec
poolBwd (const Geo& g, const Vec& x, const Vec& dy)
{
  std::vector<std::int64_t> arg;
  poolFwd (g, x, &arg);
  Vec dx (x.size (), 0.0);
  for (std::size_t o = 0; o < dy.size (); ++o)
    if (arg[o] >= 0)
      dx[static_cast<std::size_t> (arg[o])] += dy[o];
  return dx;
}

/** y[N,O] = x[N,K] w[O,K]^T + b. */
inline Vec
ipFwd (std::int64_t N, std::int64_t K, std::int64_t O, const Vec& x, const Vec& w, const Vec* b, bool relu)
{
  Vec y (static_cast<std::size_t> (N * O), 0.0);
  for (std::int64_t n = 0; n < N; ++n)
    for (std::int64_t o = 0; o < O; ++o) {
      double s = b ? (*b)[static_cast<std::size_t> (o)] : 0.0;
      for (std::int64_t k = 0; k < K; ++k)
        s += x[static_cast<std::size_t> (n * K + k)] * w[static_cast<std::size_t> (o * K + k)];
      y[static_cast<std::size_t> (n * O + o)] = relu && s < 0 ? 0 : s;
    }
  return y;
}

/** Fast R-CNN ROI max pooling on [N, C, H, W] with rois [R, 5]. */
inline Vec
roiFwd (std::int64_t N, std::int64_t C, std::int64_t H, std::int64_t W, const Vec& x, const Vec& rois,
        std::int64_t ph, std::int64_t pw, double scale, std::vector<std::int64_t>* arg = nullptr)
{
  (void)N;
  const std::int64_t R = static_cast<std::int64_t> (rois.size () / 5);
  Vec y (static_cast<std::size_t> (R * C * ph * pw), 0.0);
  if (arg)
    arg->assign (y.size (), -1);
  for (std::int64_t r = 0; r < R; ++r) {
    const double* roi = &rois[static_cast<std::size_t> (r * 5)];
    const auto b = static_cast<std::int64_t> (roi[0]);
    // round half away from zero, as Fast R-CNN's round()
    const auto rnd = [] (double v) { return static_cast<std::int64_t> (std::round (v)); };
    const std::int64_t x1 = rnd (roi[1] * scale), y1 = rnd (roi[2] * scale), x2 = rnd (roi[3] * scale),
                       y2 = rnd (roi[4] * scale);
    const double rh = static_cast<double> (std::max<std::int64_t> (y2 - y1 + 1, 1));
    const double rw = static_cast<double> (std::max<std::int64_t> (x2 - x1 + 1, 1));
    for (std::int64_t c = 0; c < C; ++c)
      for (std::int64_t i = 0; i < ph; ++i)
        for (std::int64_t j = 0; j < pw; ++j) {
          const std::int64_t hs = std::clamp<std::int64_t> (static_cast<std::int64_t> (std::floor (i * rh / ph)) + y1, 0, H);
          const std::int64_t he = std::clamp<std::int64_t> (static_cast<std::int64_t> (std::ceil ((i + 1) * rh / ph)) + y1, 0, H);
          const std::int64_t ws = std::clamp<std::int64_t> (static_cast<std::int64_t> (std::floor (j * rw / pw)) + x1, 0, W);
          const std::int64_t we = std::clamp<std::int64_t> (static_cast<std::int64_t> (std::ceil ((j + 1) * rw / pw)) + x1, 0, W);
          const std::size_t o = static_cast<std::size_t> (((r * C + c) * ph + i) * pw + j);
          double best = -std::numeric_limits<double>::infinity ();
          std::int64_t a = -1;
          for (std::int64_t yy = hs; yy < he; ++yy)
            for (std::int64_t xx = ws; xx < we; ++xx) {
              const std::int64_t idx = ((b * C + c) * H + yy) * W + xx;
              if (x[static_cast<std::size_t> (idx)] > best) {
                best = x[static_cast<std::size_t> (idx)];
                a = idx;
              }
            }
          y[o] = a < 0 ? 0.0 : best;
          if (arg)
            (*arg)[o] = a;
        }
  }
  return y;
}

/** Softmax log loss over axis 1 of [N, C, S], labels [N*S] (ignore -1), weights (optional); normalised by the
 *  count of non-ignored labels. */
inline double
softmaxLoss (std::int64_t N, std::int64_t C, std::int64_t S, const Vec& x, const Vec& lab, const Vec* wt,
             Vec* dx = nullptr, double top_diff = 1.0)
{
  double loss = 0, count = 0;
  if (dx)
    dx->assign (x.size (), 0.0);
  for (std::int64_t n = 0; n < N; ++n)
    for (std::int64_t s = 0; s < S; ++s) {
      const double l = lab[static_cast<std::size_t> (n * S + s)];
      if (l == -1)
        continue;
      count += 1;
    }
  for (std::int64_t n = 0; n < N; ++n)
    for (std::int64_t s = 0; s < S; ++s) {
      const double l = lab[static_cast<std::size_t> (n * S + s)];
      if (l == -1)
        continue;
      const double w = wt ? (*wt)[static_cast<std::size_t> (n * S + s)] : 1.0;
      double m = -std::numeric_limits<double>::infinity ();
      for (std::int64_t c = 0; c < C; ++c)
        m = std::max (m, x[static_cast<std::size_t> ((n * C + c) * S + s)]);
      double z = 0;
      for (std::int64_t c = 0; c < C; ++c)
        z += std::exp (x[static_cast<std::size_t> ((n * C + c) * S + s)] - m);
      const auto li = static_cast<std::int64_t> (l);
      loss -= w * (x[static_cast<std::size_t> ((n * C + li) * S + s)] - m - std::log (z));
      if (dx)
        for (std::int64_t c = 0; c < C; ++c) {
          const std::size_t i = static_cast<std::size_t> ((n * C + c) * S + s);
          (*dx)[i] = top_diff / count * w * (std::exp (x[i] - m) / z - (c == li ? 1.0 : 0.0));
        }
    }
  return count > 0 ? loss / count : 0.0;
}

/** Smooth L1 (sigma) of pred - target with optional weights, normalised by \a norm. */
inline double
smoothL1 (const Vec& a, const Vec& b, const Vec* wt, double sigma, double norm, Vec* da = nullptr, Vec* dbv = nullptr,
          double top_diff = 1.0)
{
  const double s2 = sigma * sigma;
  double loss = 0;
  if (da)
    da->assign (a.size (), 0.0);
  if (dbv)
    dbv->assign (a.size (), 0.0);
  for (std::size_t i = 0; i < a.size (); ++i) {
    const double w = wt ? (*wt)[i] : 1.0;
    const double d = a[i] - b[i];
    loss += w * (std::abs (d) < 1 / s2 ? 0.5 * s2 * d * d : std::abs (d) - 0.5 / s2);
    const double g = w * (std::abs (d) < 1 / s2 ? s2 * d : (d > 0 ? 1.0 : -1.0)) * top_diff / norm;
    if (da)
      (*da)[i] = g;
    if (dbv)
      (*dbv)[i] = -g;
  }
  return loss / norm;
}

// ------------------------------------------------------------------------------------------------------------
/** A layer under test: its spec, bottom shapes and values, and a float64 reference of its forward pass over
 *  (bottoms, params). Gradients of the reference come from finite differences of refForward, its analytic
 *  gradients from refBackward (optional: without it only the finite differences are used). */
struct Case
{
  LayerSpec spec;
  std::vector<Shape> bottom_shapes;
  std::vector<Vec> bottoms;
  std::vector<bool> grad;             ///< which bottoms are differentiable (and get propagate_down)
  std::vector<Vec> params;            ///< parameter values (filled randomly by the harness when empty)
  std::function<std::vector<Vec> (const std::vector<Vec>& bottoms, const std::vector<Vec>& params)> refForward;
  /** analytic gradients: (bottoms, params, top diffs) -> (bottom diffs, param diffs) */
  std::function<void (const std::vector<Vec>&, const std::vector<Vec>&, const std::vector<Vec>&, std::vector<Vec>&,
                      std::vector<Vec>&)>
      refBackward;
  double fwd_tol = 2e-5;  ///< float layer vs float64 reference, relative to the largest |value|
  double bwd_tol = 2e-4;  ///< float layer gradients vs float64 analytic gradients
  double fd_tol = 1e-4;   ///< float64 analytic vs central differences (relative)
  int fd_samples = 30;    ///< coordinates checked by finite differences per tensor
};

inline double
maxAbs (const Vec& v)
{
  double m = 0;
  for (double x : v)
    m = std::max (m, std::abs (x));
  return m;
}

inline Vec
toDouble (const Tensor& t)
{
  const auto f = t.toVector ();
  return Vec (f.begin (), f.end ());
}

inline Tensor
toTensor (const Shape& s, const Vec& v)
{
  std::vector<float> f (v.begin (), v.end ());
  return Tensor::fromVector (s, f);
}

/** Round a vector to float precision (so float layer and float64 reference see the same inputs). */
inline Vec
roundToFloat (const Vec& v)
{
  Vec r (v.size ());
  for (std::size_t i = 0; i < v.size (); ++i)
    r[i] = static_cast<double> (static_cast<float> (v[i]));
  return r;
}

/** Expect |a - b| <= tol * max(max|b|, floor) element-wise. */
inline void
expectClose (const Vec& a, const Vec& b, double tol, const std::string& what, double floor = 1e-6)
{
  ASSERT_EQ (a.size (), b.size ()) << what;
  const double scale = std::max (maxAbs (b), floor);
  std::size_t bad = 0;
  double worst = 0;
  std::size_t worst_i = 0;
  for (std::size_t i = 0; i < a.size (); ++i) {
    const double e = std::abs (a[i] - b[i]) / scale;
    if (e > worst) {
      worst = e;
      worst_i = i;
    }
    bad += e > tol;
  }
  EXPECT_EQ (bad, 0u) << what << ": worst relative error " << worst << " at " << worst_i << " (" << a[worst_i]
                      << " vs " << b[worst_i] << ", scale " << scale << ")";
}

/** Run the whole check for \a c on \a backend: forward vs reference, float backward vs float64 analytic backward,
 *  float64 analytic vs central differences. Random top diffs from \a rng. */
inline void
checkLayer (Case& c, Backend& backend, std::mt19937_64& rng, Phase phase = Phase::Train)
{
  SCOPED_TRACE (c.spec.name + " (" + c.spec.type + ")");
  std::normal_distribution<double> nd (0.0, 1.0);
  Layer::Ptr layer = backend.createLayer (c.spec);
  layer->setPhase (phase);
  std::vector<Blob> bl (c.bottom_shapes.size ());
  std::vector<Blob*> bottom;
  for (std::size_t i = 0; i < bl.size (); ++i) {
    c.bottoms[i] = roundToFloat (c.bottoms[i]);
    bl[i].name = "b" + std::to_string (i);
    bl[i].data = toTensor (c.bottom_shapes[i], c.bottoms[i]);
    bl[i].diff = Tensor (c.bottom_shapes[i]);
    bottom.push_back (&bl[i]);
  }
  std::vector<Blob> tl (c.spec.tops.size ());
  std::vector<Blob*> top;
  for (auto& t : tl)
    top.push_back (&t);
  layer->reshape (bottom, top);
  auto params = layer->params ();
  if (c.params.empty ())
    for (auto& p : params) {
      Vec v (static_cast<std::size_t> (p.blob->data.numel ()));
      for (auto& x : v)
        x = 0.5 * nd (rng);
      c.params.push_back (v);
    }
  ASSERT_EQ (c.params.size (), params.size ());
  for (std::size_t i = 0; i < params.size (); ++i) {
    c.params[i] = roundToFloat (c.params[i]);
    params[i].blob->data.copyFrom (toTensor (params[i].blob->data.shape (), c.params[i]));
    params[i].blob->diff.zero ();
  }
  layer->forward (bottom, top);
  const auto want = c.refForward (c.bottoms, c.params);
  ASSERT_EQ (want.size (), top.size ());
  for (std::size_t t = 0; t < top.size (); ++t)
    expectClose (toDouble (top[t]->data), want[t], c.fwd_tol, "forward top " + std::to_string (t));
  if (phase != Phase::Train)
    return;

  // backward with random top diffs (losses: a loss weight)
  std::vector<Vec> tdiff (top.size ());
  for (std::size_t t = 0; t < top.size (); ++t) {
    tdiff[t].resize (want[t].size ());
    for (auto& x : tdiff[t])
      x = layer->isLoss () ? 0.75 : nd (rng);
    tdiff[t] = roundToFloat (tdiff[t]);
    top[t]->diff = toTensor (top[t]->data.shape (), tdiff[t]);
  }
  std::vector<bool> pd = c.grad;
  for (auto& b : bl)
    b.diff.fill (12345.f); // must be overwritten where propagated
  layer->backward (top, pd, bottom);

  // objective L = sum_t <tdiff_t, top_t(bottoms, params)>
  auto objective = [&] (const std::vector<Vec>& b, const std::vector<Vec>& p) {
    const auto y = c.refForward (b, p);
    double s = 0;
    for (std::size_t t = 0; t < y.size (); ++t)
      for (std::size_t i = 0; i < y[t].size (); ++i)
        s += tdiff[t][i] * y[t][i];
    return s;
  };
  std::vector<Vec> dbot, dpar;
  if (c.refBackward)
    c.refBackward (c.bottoms, c.params, tdiff, dbot, dpar);

  // central differences of the float64 reference
  auto fdCheck = [&] (bool is_param, std::size_t which, const Vec& analytic, const std::string& what) {
    std::vector<Vec> b = c.bottoms, p = c.params;
    Vec& v = is_param ? p[which] : b[which];
    std::uniform_int_distribution<std::size_t> pick (0, v.size () - 1);
    const int n = std::min<int> (c.fd_samples, static_cast<int> (v.size ()));
    const double scale = std::max (maxAbs (analytic), 1e-8);
    for (int s = 0; s < n; ++s) {
      const std::size_t i = static_cast<int> (v.size ()) <= c.fd_samples ? static_cast<std::size_t> (s) : pick (rng);
      const double h = 1e-6 * std::max (1.0, std::abs (v[i]));
      const double x0 = v[i];
      v[i] = x0 + h;
      const double fp = objective (b, p);
      v[i] = x0 - h;
      const double fm = objective (b, p);
      v[i] = x0;
      const double fd = (fp - fm) / (2 * h);
      EXPECT_LE (std::abs (fd - analytic[i]), c.fd_tol * std::max (std::abs (fd), scale))
          << what << "[" << i << "]: finite difference " << fd << " vs analytic " << analytic[i];
    }
  };

  for (std::size_t i = 0; i < bl.size (); ++i) {
    if (!c.grad[i])
      continue;
    const Vec got = toDouble (bl[i].diff);
    if (c.refBackward) {
      ASSERT_GT (dbot.size (), i);
      expectClose (got, dbot[i], c.bwd_tol, "bottom diff " + std::to_string (i));
      fdCheck (false, i, dbot[i], "reference d/dbottom" + std::to_string (i));
    }
    else
      fdCheck (false, i, got, "float layer d/dbottom" + std::to_string (i));
  }
  for (std::size_t i = 0; i < params.size (); ++i) {
    const Vec got = toDouble (params[i].blob->diff);
    if (c.refBackward) {
      ASSERT_GT (dpar.size (), i);
      expectClose (got, dpar[i], c.bwd_tol, "param diff " + params[i].blob->name);
      fdCheck (true, i, dpar[i], "reference d/d" + params[i].blob->name);
    }
    else
      fdCheck (true, i, got, "float layer d/d" + params[i].blob->name);
  }
}

/** Uniform random vector in [lo, hi). */
inline Vec
randVec (std::mt19937_64& rng, std::size_t n, double lo = -1, double hi = 1)
{
  std::uniform_real_distribution<double> u (lo, hi);
  Vec v (n);
  for (auto& x : v)
    x = u (rng);
  return v;
}

} // namespace ref
} // namespace dss
} // namespace pcl
