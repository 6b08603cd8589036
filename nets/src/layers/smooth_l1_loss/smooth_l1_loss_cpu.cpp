/*
 * pcl_dss: SmoothL1Loss on the CPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/smooth_l1_loss/smooth_l1_loss.h"
#include "param_utils.h"
#include <cmath>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class SmoothL1LossLayer : public layers::SmoothL1LossBase
{
public:
  explicit SmoothL1LossLayer (LayerSpec spec)
      : SmoothL1LossBase (std::move (spec)), sigma2_ (static_cast<double> (sigma_) * sigma_)
  {}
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
          throw InvalidInput (where ("SmoothL1Loss::forward") + "weight at " + std::to_string (i)
                              + " is negative or not finite");
    norm_value_ = layers::lossNormalizer (norm_, count, static_cast<double> (bottom[0]->data.dim (0)), wsum);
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
} // namespace cpu

namespace layers {

Layer::Ptr
makeSmoothL1LossCpu (const LayerSpec& spec, const cpu::LayerArgs&)
{
  return std::make_shared<cpu::SmoothL1LossLayer> (spec);
}

} // namespace layers
} // namespace dss
} // namespace pcl
