/*
 * pcl_dss: SoftmaxWithLoss on the CPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/softmax_loss/softmax_loss.h"
#include "param_utils.h"
#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class SoftmaxWithLossLayer : public layers::SoftmaxLossBase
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
        throw InvalidInput (where ("SoftmaxWithLoss::forward") + "label " + std::to_string (l) + " at "
                            + std::to_string (i) + " is not a class in [0, " + std::to_string (C)
                            + ") or the ignore label");
      if (wt && !(std::isfinite (wt[i]) && wt[i] >= 0.f))
        throw InvalidInput (where ("SoftmaxWithLoss::forward") + "weight at " + std::to_string (i)
                            + " is negative or not finite");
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
    norm_value_ = layers::lossNormalizer (norm_, count, static_cast<double> (outer_), wsum);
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

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeSoftmaxWithLossCpu (const LayerSpec& spec, const cpu::LayerArgs&)
{
  return std::make_shared<cpu::SoftmaxWithLossLayer> (spec);
}

} // namespace layers
} // namespace dss
} // namespace pcl
