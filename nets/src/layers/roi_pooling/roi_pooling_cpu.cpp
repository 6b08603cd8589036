/*
 * pcl_dss: ROIPooling (Fast R-CNN max pooling of boxes) on the CPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/roi_pooling/roi_pooling.h"
#include "param_utils.h"
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class ROIPoolingLayer : public layers::ROIPoolingBase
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
        throw InvalidInput (where ("ROIPooling::forward") + "roi " + std::to_string (r) + " has batch index "
                            + std::to_string (roi[0]) + " outside [0, " + std::to_string (N) + ")");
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

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeROIPoolingCpu (const LayerSpec& spec, const cpu::LayerArgs&)
{
  return std::make_shared<cpu::ROIPoolingLayer> (spec);
}

} // namespace layers
} // namespace dss
} // namespace pcl
