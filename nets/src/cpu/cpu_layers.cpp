/*
 * pcl_dss: CPU layers that are plain loops on every build (ReLU, Dropout, Concat, Split, ROIPooling, the losses)
 * and the geometry shared by the oneDNN and the naive Conv / Pool / InnerProduct.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_layers.h"
#include "param_utils.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>

namespace pcl {
namespace dss {
namespace cpu {

void*
Workspace::get (int slot, std::size_t bytes)
{
  if (slot < 0)
    DSS_THROW (InvalidInput, "pcl::dss::cpu::Workspace::get", "negative slot");
  if (static_cast<std::size_t> (slot) >= slots_.size ())
    slots_.resize (static_cast<std::size_t> (slot) + 1);
  auto& s = slots_[static_cast<std::size_t> (slot)];
  if (!s || s->bytes () < bytes) {
    s.reset ();
    s = std::make_unique<Storage> (std::max<std::size_t> (bytes, 64), Device::CPU);
  }
  return s->ptr ();
}

std::size_t
Workspace::bytes () const
{
  std::size_t b = 0;
  for (const auto& s : slots_)
    if (s)
      b += s->bytes ();
  return b;
}

void
Workspace::clear ()
{
  slots_.clear ();
}

void
reluMask (const float* y, const float* dy, float* out, std::int64_t n)
{
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i)
    out[i] = y[i] > 0.f ? dy[i] : 0.f;
}

// ------------------------------------------------------------------------------------------------------------
ParamLayerBase::ParamLayerBase (LayerSpec spec) : Layer (std::move (spec))
{
  const auto& p = spec_.params;
  const std::string w = where ("Layer::Layer");
  num_output_ = param::getInt (p, "num_output", -1, 1, 1 << 24, w);
  if (num_output_ < 1)
    throw InvalidInput (w + "\"num_output\" is required");
  bias_ = param::getBool (p, "bias", true, w);
  relu_ = param::getBool (p, "relu", false, w);
  param::getPair (p, "lr_mult", lr_mult_, w);
  param::getPair (p, "decay_mult", decay_mult_, w);
  weight_.name = spec_.name + ".weight";
  bias_blob_.name = spec_.name + ".bias";
}

std::vector<Param>
ParamLayerBase::params ()
{
  std::vector<Param> out;
  if (!weight_.data.empty ())
    out.push_back ({&weight_, lr_mult_[0], decay_mult_[0]});
  if (bias_ && !bias_blob_.data.empty ())
    out.push_back ({&bias_blob_, lr_mult_[1], decay_mult_[1]});
  return out;
}

void
ParamLayerBase::setupParams (const Shape& weight_shape)
{
  if (weight_.data.empty ()) {
    weight_.data.resize (weight_shape);
    weight_.diff.resize (weight_shape);
    weight_.data.zero ();
    weight_.diff.zero ();
    if (bias_) {
      bias_blob_.data.resize ({num_output_});
      bias_blob_.diff.resize ({num_output_});
      bias_blob_.data.zero ();
      bias_blob_.diff.zero ();
    }
  }
  else if (weight_.data.shape () != weight_shape) {
    throw InvalidInput (where ("Layer::reshape") + "input needs weights " + shapeToString (weight_shape) +
                        " but the layer has " + shapeToString (weight_.data.shape ()));
  }
}

// ------------------------------------------------------------------------------------------------------------
ConvBase::ConvBase (LayerSpec spec) : ParamLayerBase (std::move (spec))
{
  const auto& p = spec_.params;
  int rank = 3;
  if (p.contains ("kernel") && p.at ("kernel").is_array ())
    rank = static_cast<int> (p.at ("kernel").size ());
  win_ = WindowParams::parse (p, rank, false, where ("Conv::Conv"));
  spatial_ = static_cast<int> (win_.kernel.size ());
}

void
ConvBase::reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("Conv::reshape");
  param::checkCounts (bottom, top, 1, 1, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  if (static_cast<int> (s.size ()) != spatial_ + 2)
    throw InvalidInput (w + "input " + shapeToString (s) + " does not fit a " + std::to_string (spatial_) +
                        "D kernel (need rank " + std::to_string (spatial_ + 2) + ")");
  n_ = s[0];
  c_ = s[1];
  const int off = 3 - spatial_;
  Shape out{n_, num_output_};
  Shape wshape{num_output_, c_};
  for (int i = 0; i < 3; ++i) {
    in_[i] = 1, k_[i] = 1, s_[i] = 1, p_[i] = 0;
  }
  for (int i = 0; i < spatial_; ++i) {
    const auto ui = static_cast<std::size_t> (i);
    in_[off + i] = s[2 + ui];
    k_[off + i] = win_.kernel[ui];
    s_[off + i] = win_.stride[ui];
    p_[off + i] = win_.pad[ui];
    const std::int64_t o = win_.outSize (ui, s[2 + ui]);
    if (s[2 + ui] + 2 * win_.pad[ui] < win_.kernel[ui] || o < 1)
      throw InvalidInput (w + "input " + shapeToString (s) + " is smaller than the kernel");
    out_[off + i] = o;
    out.push_back (o);
    wshape.push_back (win_.kernel[ui]);
  }
  if (n_ < 1 || c_ < 1)
    throw InvalidInput (w + "empty input " + shapeToString (s));
  setupParams (wshape);
  in_shape_ = s;
  top[0]->data.resize (out);
}

double
ConvBase::flops () const
{
  const double outs = static_cast<double> (n_) * static_cast<double> (num_output_) * static_cast<double> (out_[0]) *
                      static_cast<double> (out_[1]) * static_cast<double> (out_[2]);
  return 2.0 * outs * static_cast<double> (c_ * k_[0] * k_[1] * k_[2]);
}

// ------------------------------------------------------------------------------------------------------------
PoolBase::PoolBase (LayerSpec spec) : Layer (std::move (spec))
{
  const auto& p = spec_.params;
  const std::string w = where ("Pool::Pool");
  const std::string method = param::getString (p, "method", "max", w);
  if (method != "max")
    throw InvalidInput (w + "only \"max\" pooling is implemented, not \"" + method + "\"");
  int rank = 3;
  if (p.contains ("kernel") && p.at ("kernel").is_array ())
    rank = static_cast<int> (p.at ("kernel").size ());
  win_ = WindowParams::parse (p, rank, true, w);
  spatial_ = static_cast<int> (win_.kernel.size ());
  for (std::size_t i = 0; i < win_.kernel.size (); ++i)
    if (win_.pad[i] >= win_.kernel[i])
      throw InvalidInput (w + "\"pad\" must be smaller than \"kernel\"");
}

void
PoolBase::reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("Pool::reshape");
  param::checkCounts (bottom, top, 1, 1, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  if (static_cast<int> (s.size ()) != spatial_ + 2)
    throw InvalidInput (w + "input " + shapeToString (s) + " does not fit a " + std::to_string (spatial_) +
                        "D window (need rank " + std::to_string (spatial_ + 2) + ")");
  n_ = s[0];
  c_ = s[1];
  if (n_ < 1 || c_ < 1)
    throw InvalidInput (w + "empty input " + shapeToString (s));
  const int off = 3 - spatial_;
  Shape out{n_, c_};
  for (int i = 0; i < 3; ++i) {
    in_[i] = 1, k_[i] = 1, s_[i] = 1, p_[i] = 0;
  }
  for (int i = 0; i < spatial_; ++i) {
    const auto ui = static_cast<std::size_t> (i);
    in_[off + i] = s[2 + ui];
    k_[off + i] = win_.kernel[ui];
    s_[off + i] = win_.stride[ui];
    p_[off + i] = win_.pad[ui];
    if (s[2 + ui] + 2 * win_.pad[ui] < win_.kernel[ui])
      throw InvalidInput (w + "input " + shapeToString (s) + " is smaller than the window");
    out_[off + i] = win_.outSize (ui, s[2 + ui]);
    out.push_back (out_[off + i]);
  }
  in_shape_ = s;
  top[0]->data.resize (out);
}

// ------------------------------------------------------------------------------------------------------------
InnerProductBase::InnerProductBase (LayerSpec spec) : ParamLayerBase (std::move (spec)) {}

void
InnerProductBase::reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("InnerProduct::reshape");
  param::checkCounts (bottom, top, 1, 1, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  if (s.size () < 2)
    throw InvalidInput (w + "input " + shapeToString (s) + " needs at least 2 dimensions");
  n_ = s[0];
  k_ = shapeNumel (s) / std::max<std::int64_t> (n_, 1);
  if (n_ < 1 || k_ < 1)
    throw InvalidInput (w + "empty input " + shapeToString (s));
  setupParams ({num_output_, k_});
  in_shape_ = s;
  top[0]->data.resize ({n_, num_output_});
}

// ------------------------------------------------------------------------------------------------------------
LossNormalization
parseLossNormalization (const nlohmann::json& params, const char* dflt, const std::string& w)
{
  const std::string s = param::getString (params, "normalization", dflt, w);
  if (s == "valid")
    return LossNormalization::Valid;
  if (s == "batch")
    return LossNormalization::Batch;
  if (s == "weights")
    return LossNormalization::Weights;
  if (s == "none")
    return LossNormalization::None;
  throw InvalidInput (w + "unknown \"normalization\" '" + s + "' (valid, batch, weights, none)");
}

double
lossNormalizer (LossNormalization norm, double valid, double batch, double weights)
{
  switch (norm) {
  case LossNormalization::Valid:
    return valid;
  case LossNormalization::Batch:
    return batch;
  case LossNormalization::Weights:
    return weights;
  case LossNormalization::None:
    return 1.0;
  }
  return 1.0;
}

ROIPoolingBase::ROIPoolingBase (LayerSpec spec) : Layer (std::move (spec))
{
  const std::string w = where ("ROIPooling::ROIPooling");
  ph_ = param::getInt (spec_.params, "pooled_h", 7, 1, 4096, w);
  pw_ = param::getInt (spec_.params, "pooled_w", 7, 1, 4096, w);
  scale_ = param::getFloat (spec_.params, "spatial_scale", 1.f / 16.f, w);
  if (!(scale_ > 0.f) || !std::isfinite (scale_))
    throw InvalidInput (w + "\"spatial_scale\" must be positive");
}

Shape
ROIPoolingBase::pooledShape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("ROIPooling::reshape");
  param::checkCounts (bottom, top, 2, 2, 1, w);
  const Shape& f = bottom[0]->data.shape ();
  const Shape& r = bottom[1]->data.shape ();
  if (f.size () != 4)
    throw InvalidInput (w + "features must be [N, C, H, W], got " + shapeToString (f));
  if (r.size () != 2 || r[1] != 5)
    throw InvalidInput (w + "rois must be [R, 5] (batch, x1, y1, x2, y2), got " + shapeToString (r));
  return {r[0], f[1], ph_, pw_};
}

ConcatBase::ConcatBase (LayerSpec spec) : Layer (std::move (spec))
{
  axis_ = static_cast<int> (param::getInt (spec_.params, "axis", 1, -8, 8, where ("Concat::Concat")));
}

Shape
ConcatBase::concatShape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("Concat::reshape");
  param::checkCounts (bottom, top, 1, 64, 1, w);
  Shape s = bottom[0]->data.shape ();
  const int r = static_cast<int> (s.size ());
  ax_ = axis_ < 0 ? axis_ + r : axis_;
  if (ax_ < 0 || ax_ >= r)
    throw InvalidInput (w + "axis " + std::to_string (axis_) + " out of range for " + shapeToString (s));
  std::int64_t total = 0;
  for (const Blob* b : bottom) {
    const Shape& t = b->data.shape ();
    bool ok = t.size () == s.size ();
    for (std::size_t i = 0; ok && i < t.size (); ++i)
      ok = static_cast<int> (i) == ax_ || t[i] == s[i];
    if (!ok)
      throw InvalidInput (w + "inputs " + shapeToString (s) + " and " + shapeToString (t) +
                          " differ outside axis " + std::to_string (ax_));
    total += t[static_cast<std::size_t> (ax_)];
  }
  s[static_cast<std::size_t> (ax_)] = total;
  return s;
}

SoftmaxLossBase::SoftmaxLossBase (LayerSpec spec) : LossBase (std::move (spec))
{
  const std::string w = where ("SoftmaxWithLoss::SoftmaxWithLoss");
  axis_ = static_cast<int> (param::getInt (spec_.params, "axis", 1, 0, 8, w));
  ignore_ = static_cast<int> (param::getInt (spec_.params, "ignore_label", -1, -1000000, 1000000, w));
  norm_ = parseLossNormalization (spec_.params, "valid", w);
}

void
SoftmaxLossBase::checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("SoftmaxWithLoss::reshape");
  if (top.empty () || top.size () > 2)
    throw InvalidInput (w + "needs 1 or 2 tops (loss [, prob])");
  if (bottom.size () < 2 || bottom.size () > 3)
    throw InvalidInput (w + "needs bottoms scores, labels [, weights]");
  const Shape& s = bottom[0]->data.shape ();
  if (static_cast<int> (s.size ()) <= axis_)
    throw InvalidInput (w + "scores " + shapeToString (s) + " have no axis " + std::to_string (axis_));
  outer_ = 1;
  inner_ = 1;
  for (int i = 0; i < axis_; ++i)
    outer_ *= s[static_cast<std::size_t> (i)];
  for (std::size_t i = static_cast<std::size_t> (axis_) + 1; i < s.size (); ++i)
    inner_ *= s[i];
  classes_ = s[static_cast<std::size_t> (axis_)];
  if (bottom[1]->data.numel () != outer_ * inner_)
    throw InvalidInput (w + "labels " + shapeToString (bottom[1]->data.shape ()) + " do not match scores " +
                        shapeToString (s) + " (need " + std::to_string (outer_ * inner_) + " labels)");
  if (bottom.size () == 3 && bottom[2]->data.numel () != outer_ * inner_)
    throw InvalidInput (w + "weights " + shapeToString (bottom[2]->data.shape ()) + " do not match the labels");
}

SmoothL1LossBase::SmoothL1LossBase (LayerSpec spec) : LossBase (std::move (spec))
{
  const std::string w = where ("SmoothL1Loss::SmoothL1Loss");
  sigma_ = param::getFloat (spec_.params, "sigma", 1.f, w);
  if (!(sigma_ > 0.f) || !std::isfinite (sigma_))
    throw InvalidInput (w + "\"sigma\" must be positive");
  norm_ = parseLossNormalization (spec_.params, "batch", w);
}

void
SmoothL1LossBase::checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("SmoothL1Loss::reshape");
  param::checkCounts (bottom, top, 2, 3, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  for (std::size_t b = 1; b < bottom.size (); ++b)
    if (bottom[b]->data.numel () != bottom[0]->data.numel ())
      throw InvalidInput (w + "input " + std::to_string (b) + " " + shapeToString (bottom[b]->data.shape ()) +
                          " does not match predictions " + shapeToString (s));
  if (s.empty ())
    throw InvalidInput (w + "empty predictions");
}

// ------------------------------------------------------------------------------------------------------------
namespace {

class ReLULayer : public Layer
{
public:
  explicit ReLULayer (LayerSpec spec) : Layer (std::move (spec))
  {
    slope_ = param::getFloat (spec_.params, "negative_slope", 0.f, where ("ReLU::ReLU"));
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    param::checkCounts (bottom, top, 1, 1, 1, where ("ReLU::reshape"));
    top[0]->data.resize (bottom[0]->data.shape ());
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const float* x = cfp (bottom[0]->data);
    float* y = fp (top[0]->data);
    const std::int64_t n = top[0]->data.numel ();
    const float a = slope_;
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i)
      y[i] = x[i] > 0.f ? x[i] : a * x[i];
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    const float* x = cfp (bottom[0]->data);
    const float* dy = cfp (top[0]->diff);
    float* dx = fp (bottom[0]->diff);
    const std::int64_t n = top[0]->data.numel ();
    const float a = slope_;
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i)
      dx[i] = x[i] > 0.f ? dy[i] : a * dy[i];
  }

private:
  float slope_ = 0.f;
};

class DropoutLayer : public Layer
{
public:
  explicit DropoutLayer (LayerSpec spec) : Layer (std::move (spec))
  {
    const std::string w = where ("Dropout::Dropout");
    ratio_ = param::getFloat (spec_.params, "ratio", 0.5f, w);
    if (!(ratio_ >= 0.f && ratio_ < 1.f))
      throw InvalidInput (w + "\"ratio\" must be in [0, 1)");
    rng_.seed (static_cast<std::uint64_t> (param::getInt (spec_.params, "seed", 1, 0, std::numeric_limits<std::int64_t>::max (), w)));
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    param::checkCounts (bottom, top, 1, 1, 1, where ("Dropout::reshape"));
    top[0]->data.resize (bottom[0]->data.shape ());
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const float* x = cfp (bottom[0]->data);
    float* y = fp (top[0]->data);
    const std::int64_t n = top[0]->data.numel ();
    if (phase_ == Phase::Test || ratio_ == 0.f) {
      std::memcpy (y, x, static_cast<std::size_t> (n) * sizeof (float));
      return;
    }
    mask_.resize (static_cast<std::size_t> (n));
    const float scale = 1.f / (1.f - ratio_);
    // 32-bit uniform draws against a fixed threshold: one engine, sequential, so runs are reproducible
    const auto thr = static_cast<std::uint64_t> (static_cast<double> (ratio_) * 4294967296.0);
    for (std::int64_t i = 0; i < n; ++i) {
      const std::uint64_t r = rng_ () >> 32;
      mask_[static_cast<std::size_t> (i)] = r >= thr ? scale : 0.f;
    }
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i)
      y[i] = x[i] * mask_[static_cast<std::size_t> (i)];
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    const float* dy = cfp (top[0]->diff);
    float* dx = fp (bottom[0]->diff);
    const std::int64_t n = top[0]->data.numel ();
    if (phase_ == Phase::Test || ratio_ == 0.f || static_cast<std::int64_t> (mask_.size ()) != n) {
      std::memcpy (dx, dy, static_cast<std::size_t> (n) * sizeof (float));
      return;
    }
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i)
      dx[i] = dy[i] * mask_[static_cast<std::size_t> (i)];
  }
  void
  setSeed (std::uint64_t seed) override
  {
    rng_.seed (seed);
  }
  nlohmann::json
  state () const override
  {
    std::ostringstream o;
    o << rng_;
    return nlohmann::json{{"rng", o.str ()}};
  }
  void
  setState (const nlohmann::json& s) override
  {
    const std::string w = where ("Dropout::setState");
    if (!s.is_object () || !s.contains ("rng") || !s.at ("rng").is_string ())
      throw InvalidInput (w + "state has no \"rng\" string");
    std::istringstream in (s.at ("rng").get<std::string> ());
    std::mt19937_64 r;
    in >> r;
    if (in.fail ())
      throw InvalidInput (w + "malformed RNG state");
    rng_ = r;
  }

private:
  float ratio_ = 0.5f;
  std::mt19937_64 rng_;
  std::vector<float> mask_;
};

class ConcatLayer : public ConcatBase
{
public:
  explicit ConcatLayer (LayerSpec spec) : ConcatBase (std::move (spec)) {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    top[0]->data.resize (concatShape (bottom, top));
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    run (bottom, top, true);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    pd_ = pd;
    run (bottom, top, false);
  }

private:
  void
  run (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top, bool fwd)
  {
    const Shape& ts = top[0]->data.shape ();
    std::int64_t outer = 1, inner = 1;
    for (int i = 0; i < ax_; ++i)
      outer *= ts[static_cast<std::size_t> (i)];
    for (std::size_t i = static_cast<std::size_t> (ax_) + 1; i < ts.size (); ++i)
      inner *= ts[i];
    const std::int64_t tdim = ts[static_cast<std::size_t> (ax_)];
    std::int64_t off = 0;
    for (std::size_t b = 0; b < bottom.size (); ++b) {
      const std::int64_t bd = bottom[b]->data.dim (ax_);
      if (fwd || pd_[b]) {
        const std::int64_t chunk = bd * inner;
        float* t = fwd ? fp (top[0]->data) : fp (top[0]->diff);
        float* x = fwd ? fp (bottom[b]->data) : fp (bottom[b]->diff);
#pragma omp parallel for schedule(static)
        for (std::int64_t o = 0; o < outer; ++o) {
          float* tp = t + (o * tdim + off) * inner;
          float* xp = x + o * chunk;
          if (fwd)
            std::memcpy (tp, xp, static_cast<std::size_t> (chunk) * sizeof (float));
          else
            std::memcpy (xp, tp, static_cast<std::size_t> (chunk) * sizeof (float));
        }
      }
      off += bd;
    }
  }
  std::vector<bool> pd_;
};

class SplitLayer : public Layer
{
public:
  explicit SplitLayer (LayerSpec spec) : Layer (std::move (spec)) {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    param::checkCounts (bottom, top, 1, 1, static_cast<int> (top.size ()), where ("Split::reshape"));
    for (Blob* t : top)
      t->data.resize (bottom[0]->data.shape ());
  }
  int
  aliasedBottom () const override
  {
    return 0;
  }
  bool
  supportsNativeLayout () const override
  {
    return true; // the tops are views: whatever layout the bottom holds
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    for (Blob* t : top)
      t->data = bottom[0]->data.view (bottom[0]->data.shape ());
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    float* dx = fp (bottom[0]->diff);
    const std::int64_t n = bottom[0]->data.numel ();
    std::memcpy (dx, cfp (top[0]->diff), static_cast<std::size_t> (n) * sizeof (float));
    for (std::size_t t = 1; t < top.size (); ++t) {
      const float* dy = cfp (top[t]->diff);
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i)
        dx[i] += dy[i];
    }
  }
};

class ROIPoolingLayer : public ROIPoolingBase
{
public:
  explicit ROIPoolingLayer (LayerSpec spec) : ROIPoolingBase (std::move (spec)) {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    top[0]->data.resize (pooledShape (bottom, top));
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const Shape& f = bottom[0]->data.shape ();
    const std::int64_t N = f[0], C = f[1], H = f[2], W = f[3];
    const std::int64_t R = bottom[1]->data.dim (0);
    const float* x = cfp (bottom[0]->data);
    const float* rois = cfp (bottom[1]->data);
    float* y = fp (top[0]->data);
    argmax_.assign (static_cast<std::size_t> (top[0]->data.numel ()), -1);
    for (std::int64_t r = 0; r < R; ++r) {
      const float* roi = rois + r * 5;
      for (int i = 0; i < 5; ++i)
        if (!std::isfinite (roi[i]))
          throw InvalidInput (where ("ROIPooling::forward") + "roi " + std::to_string (r) + " is not finite");
      if (roi[0] < 0.f || roi[0] >= static_cast<float> (N) || roi[0] != std::floor (roi[0]))
        throw InvalidInput (where ("ROIPooling::forward") + "roi " + std::to_string (r) + " has batch index " +
                            std::to_string (roi[0]) + " outside [0, " + std::to_string (N) + ")");
    }
#pragma omp parallel for schedule(dynamic)
    for (std::int64_t r = 0; r < R; ++r) {
      const float* roi = rois + r * 5;
      const auto b = static_cast<std::int64_t> (roi[0]);
      const std::int64_t x1 = std::llround (roi[1] * scale_), y1 = std::llround (roi[2] * scale_);
      const std::int64_t x2 = std::llround (roi[3] * scale_), y2 = std::llround (roi[4] * scale_);
      const std::int64_t rh = std::max<std::int64_t> (y2 - y1 + 1, 1), rw = std::max<std::int64_t> (x2 - x1 + 1, 1);
      const double bh = static_cast<double> (rh) / static_cast<double> (ph_);
      const double bw = static_cast<double> (rw) / static_cast<double> (pw_);
      for (std::int64_t c = 0; c < C; ++c) {
        const float* xc = x + (b * C + c) * H * W;
        for (std::int64_t py = 0; py < ph_; ++py) {
          std::int64_t hs = static_cast<std::int64_t> (std::floor (static_cast<double> (py) * bh)) + y1;
          std::int64_t he = static_cast<std::int64_t> (std::ceil (static_cast<double> (py + 1) * bh)) + y1;
          hs = std::clamp<std::int64_t> (hs, 0, H);
          he = std::clamp<std::int64_t> (he, 0, H);
          for (std::int64_t px = 0; px < pw_; ++px) {
            std::int64_t ws = static_cast<std::int64_t> (std::floor (static_cast<double> (px) * bw)) + x1;
            std::int64_t we = static_cast<std::int64_t> (std::ceil (static_cast<double> (px + 1) * bw)) + x1;
            ws = std::clamp<std::int64_t> (ws, 0, W);
            we = std::clamp<std::int64_t> (we, 0, W);
            const std::int64_t o = ((r * C + c) * ph_ + py) * pw_ + px;
            float best = -std::numeric_limits<float>::infinity ();
            std::int64_t arg = -1;
            for (std::int64_t yy = hs; yy < he; ++yy)
              for (std::int64_t xx = ws; xx < we; ++xx)
                if (xc[yy * W + xx] > best) {
                  best = xc[yy * W + xx];
                  arg = yy * W + xx;
                }
            y[o] = arg < 0 ? 0.f : best;
            argmax_[static_cast<std::size_t> (o)] = arg;
          }
        }
      }
    }
    batch_.resize (static_cast<std::size_t> (R));
    for (std::int64_t r = 0; r < R; ++r)
      batch_[static_cast<std::size_t> (r)] = static_cast<std::int64_t> (rois[r * 5]);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (pd.size () > 1 && pd[1])
      bottom[1]->diff.zero (); // no gradient w.r.t. the box coordinates (as in Fast R-CNN)
    if (!pd[0])
      return;
    const Shape& f = bottom[0]->data.shape ();
    const std::int64_t C = f[1], H = f[2], W = f[3];
    const std::int64_t R = top[0]->data.dim (0);
    float* dx = fp (bottom[0]->diff);
    bottom[0]->diff.zero ();
    const float* dy = cfp (top[0]->diff);
    // parallel over channels: different rois may hit the same input cell, channels never collide
#pragma omp parallel for schedule(static)
    for (std::int64_t c = 0; c < C; ++c)
      for (std::int64_t r = 0; r < R; ++r) {
        float* dxc = dx + (batch_[static_cast<std::size_t> (r)] * C + c) * H * W;
        for (std::int64_t k = 0; k < ph_ * pw_; ++k) {
          const std::int64_t o = (r * C + c) * ph_ * pw_ + k;
          const std::int64_t a = argmax_[static_cast<std::size_t> (o)];
          if (a >= 0)
            dxc[a] += dy[o];
        }
      }
  }

private:
  std::vector<std::int64_t> argmax_, batch_;
};

class SoftmaxWithLossLayer : public SoftmaxLossBase
{
public:
  explicit SoftmaxWithLossLayer (LayerSpec spec) : SoftmaxLossBase (std::move (spec)) {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    top[0]->data.resize ({1});
    if (top.size () == 2)
      top[1]->data.resize (bottom[0]->data.shape ());
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const float* x = cfp (bottom[0]->data);
    const float* lab = cfp (bottom[1]->data);
    const float* wt = bottom.size () == 3 ? cfp (bottom[2]->data) : nullptr;
    const std::int64_t n = bottom[0]->data.numel ();
    prob_.resize (static_cast<std::size_t> (n));
    const std::int64_t C = classes_, I = inner_;
    for (std::int64_t i = 0; i < outer_ * inner_; ++i) {
      const float l = lab[i];
      const bool integral = std::isfinite (l) && l == std::floor (l) && std::abs (l) < 1e7f;
      const bool ok = integral && (static_cast<int> (l) == ignore_ || (l >= 0.f && l < static_cast<float> (C)));
      if (!ok)
        throw InvalidInput (where ("SoftmaxWithLoss::forward") + "label " + std::to_string (l) + " at " +
                            std::to_string (i) + " is not a class in [0, " + std::to_string (C) + ") or the ignore label");
      if (wt && !(std::isfinite (wt[i]) && wt[i] >= 0.f))
        throw InvalidInput (where ("SoftmaxWithLoss::forward") + "weight at " + std::to_string (i) +
                            " is negative or not finite");
    }
    double loss = 0.0, count = 0.0, wsum = 0.0;
#pragma omp parallel for reduction(+ : loss, count, wsum) schedule(static)
    for (std::int64_t o = 0; o < outer_; ++o)
      for (std::int64_t j = 0; j < I; ++j) {
        const float* xp = x + o * C * I + j;
        float* pp = prob_.data () + o * C * I + j;
        float m = xp[0];
        for (std::int64_t c = 1; c < C; ++c)
          m = std::max (m, xp[c * I]);
        double s = 0.0;
        for (std::int64_t c = 0; c < C; ++c) {
          pp[c * I] = std::exp (xp[c * I] - m);
          s += pp[c * I];
        }
        const float inv = static_cast<float> (1.0 / s);
        for (std::int64_t c = 0; c < C; ++c)
          pp[c * I] *= inv;
        const std::int64_t i = o * I + j;
        const float l = lab[i];
        if (static_cast<int> (l) == ignore_)
          continue;
        const double wi = wt ? wt[i] : 1.0;
        const auto li = static_cast<std::int64_t> (l);
        // log-softmax computed directly (stable): x_l - m - log(sum)
        loss -= wi * (static_cast<double> (xp[li * I]) - m - std::log (s));
        count += 1.0;
        wsum += wi;
      }
    norm_value_ = lossNormalizer (norm_, count, static_cast<double> (outer_), wsum);
    fp (top[0]->data)[0] = static_cast<float> (norm_value_ > 0 ? loss / norm_value_ : 0.0);
    if (top.size () == 2)
      std::memcpy (fp (top[1]->data), prob_.data (), static_cast<std::size_t> (n) * sizeof (float));
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    for (std::size_t b = 1; b < bottom.size (); ++b)
      if (pd[b])
        bottom[b]->diff.zero ();
    if (!pd[0])
      return;
    const float* lab = cfp (bottom[1]->data);
    const float* wt = bottom.size () == 3 ? cfp (bottom[2]->data) : nullptr;
    float* dx = fp (bottom[0]->diff);
    const float lw = cfp (top[0]->diff)[0];
    const double scale = norm_value_ > 0 ? lw / norm_value_ : 0.0;
    const std::int64_t C = classes_, I = inner_;
#pragma omp parallel for schedule(static)
    for (std::int64_t o = 0; o < outer_; ++o)
      for (std::int64_t j = 0; j < I; ++j) {
        const std::int64_t i = o * I + j;
        const float l = lab[i];
        const float* pp = prob_.data () + o * C * I + j;
        float* dp = dx + o * C * I + j;
        if (static_cast<int> (l) == ignore_) {
          for (std::int64_t c = 0; c < C; ++c)
            dp[c * I] = 0.f;
          continue;
        }
        const double f = scale * (wt ? wt[i] : 1.0);
        const auto li = static_cast<std::int64_t> (l);
        for (std::int64_t c = 0; c < C; ++c)
          dp[c * I] = static_cast<float> (f * (static_cast<double> (pp[c * I]) - (c == li ? 1.0 : 0.0)));
      }
  }

private:
  std::vector<float> prob_;
};

class SmoothL1LossLayer : public SmoothL1LossBase
{
public:
  explicit SmoothL1LossLayer (LayerSpec spec)
    : SmoothL1LossBase (std::move (spec)), sigma2_ (static_cast<double> (sigma_) * sigma_)
  {
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    top[0]->data.resize ({1});
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const float* a = cfp (bottom[0]->data);
    const float* b = cfp (bottom[1]->data);
    const float* wt = bottom.size () == 3 ? cfp (bottom[2]->data) : nullptr;
    const std::int64_t n = bottom[0]->data.numel ();
    double loss = 0.0, count = 0.0, wsum = 0.0;
    const double s2 = sigma2_;
#pragma omp parallel for reduction(+ : loss, count, wsum) schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      const double wi = wt ? wt[i] : 1.0;
      const double d = static_cast<double> (a[i]) - b[i];
      const double ad = std::abs (d);
      loss += wi * (ad < 1.0 / s2 ? 0.5 * s2 * d * d : ad - 0.5 / s2);
      wsum += wi;
      count += wi != 0.0 ? 1.0 : 0.0;
    }
    if (wt)
      for (std::int64_t i = 0; i < n; ++i)
        if (!(std::isfinite (wt[i]) && wt[i] >= 0.f))
          throw InvalidInput (where ("SmoothL1Loss::forward") + "weight at " + std::to_string (i) +
                              " is negative or not finite");
    norm_value_ = lossNormalizer (norm_, count, static_cast<double> (bottom[0]->data.dim (0)), wsum);
    fp (top[0]->data)[0] = static_cast<float> (norm_value_ > 0 ? loss / norm_value_ : 0.0);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (bottom.size () == 3 && pd[2])
      bottom[2]->diff.zero ();
    const float* a = cfp (bottom[0]->data);
    const float* b = cfp (bottom[1]->data);
    const float* wt = bottom.size () == 3 ? cfp (bottom[2]->data) : nullptr;
    const std::int64_t n = bottom[0]->data.numel ();
    const double scale = norm_value_ > 0 ? cfp (top[0]->diff)[0] / norm_value_ : 0.0;
    const double s2 = sigma2_;
    float* da = pd[0] ? fp (bottom[0]->diff) : nullptr;
    float* db = pd[1] ? fp (bottom[1]->diff) : nullptr;
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      const double d = static_cast<double> (a[i]) - b[i];
      const double g = (std::abs (d) < 1.0 / s2 ? s2 * d : (d > 0 ? 1.0 : -1.0)) * scale * (wt ? wt[i] : 1.0);
      if (da)
        da[i] = static_cast<float> (g);
      if (db)
        db[i] = static_cast<float> (-g);
    }
  }

private:
  double sigma2_ = 1.0;
};

} // namespace

Layer::Ptr
makeReLU (const LayerSpec& s)
{
  return std::make_shared<ReLULayer> (s);
}
Layer::Ptr
makeDropout (const LayerSpec& s)
{
  return std::make_shared<DropoutLayer> (s);
}
Layer::Ptr
makeConcat (const LayerSpec& s)
{
  return std::make_shared<ConcatLayer> (s);
}
Layer::Ptr
makeSplit (const LayerSpec& s)
{
  return std::make_shared<SplitLayer> (s);
}
Layer::Ptr
makeROIPooling (const LayerSpec& s)
{
  return std::make_shared<ROIPoolingLayer> (s);
}
Layer::Ptr
makeSoftmaxWithLoss (const LayerSpec& s)
{
  return std::make_shared<SoftmaxWithLossLayer> (s);
}
Layer::Ptr
makeSmoothL1Loss (const LayerSpec& s)
{
  return std::make_shared<SmoothL1LossLayer> (s);
}

} // namespace cpu
} // namespace dss
} // namespace pcl
