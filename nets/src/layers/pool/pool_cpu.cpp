/*
 * pcl_dss: max Pool as straightforward loops (the CPU backend without oneDNN).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/pool/pool.h"
#include <algorithm>
#include <limits>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class NaivePool : public layers::PoolBase
{
public:
  using layers::PoolBase::PoolBase;

  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const float* x = cfp (bottom[0]->data);
    float* y = fp (top[0]->data);
    const std::int64_t ID = in_[0], IH = in_[1], IW = in_[2], OD = out_[0], OH = out_[1], OW = out_[2];
    const std::int64_t isz = ID * IH * IW, osz = OD * OH * OW;
    argmax_.resize (static_cast<std::size_t> (top[0]->data.numel ()));
    std::int64_t* am = argmax_.data ();
#pragma omp parallel for schedule(static)
    for (std::int64_t nc = 0; nc < n_ * c_; ++nc) {
      const float* xp = x + nc * isz;
      for (std::int64_t od = 0; od < OD; ++od)
        for (std::int64_t oh = 0; oh < OH; ++oh)
          for (std::int64_t ow = 0; ow < OW; ++ow) {
            float best = -std::numeric_limits<float>::infinity ();
            std::int64_t arg = -1;
            for (std::int64_t kd = 0; kd < k_[0]; ++kd) {
              const std::int64_t id = od * s_[0] - p_[0] + kd;
              if (id < 0 || id >= ID)
                continue;
              for (std::int64_t kh = 0; kh < k_[1]; ++kh) {
                const std::int64_t ih = oh * s_[1] - p_[1] + kh;
                if (ih < 0 || ih >= IH)
                  continue;
                for (std::int64_t kw = 0; kw < k_[2]; ++kw) {
                  const std::int64_t iw = ow * s_[2] - p_[2] + kw;
                  if (iw < 0 || iw >= IW)
                    continue;
                  const std::int64_t i = (id * IH + ih) * IW + iw;
                  if (arg < 0 || xp[i] > best) {
                    best = xp[i];
                    arg = i;
                  }
                }
              }
            }
            const std::int64_t o = nc * osz + (od * OH + oh) * OW + ow;
            y[o] = best;
            am[o] = arg;
          }
    }
  }

  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    const float* dy = cfp (top[0]->diff);
    float* dx = fp (bottom[0]->diff);
    const std::int64_t isz = in_[0] * in_[1] * in_[2], osz = out_[0] * out_[1] * out_[2];
    const std::int64_t* am = argmax_.data ();
#pragma omp parallel for schedule(static)
    for (std::int64_t nc = 0; nc < n_ * c_; ++nc) {
      float* dxp = dx + nc * isz;
      std::fill (dxp, dxp + isz, 0.f);
      for (std::int64_t o = 0; o < osz; ++o) {
        const std::int64_t a = am[nc * osz + o];
        if (a >= 0)
          dxp[a] += dy[nc * osz + o];
      }
    }
  }

private:
  std::vector<std::int64_t> argmax_;
};

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makePoolCpu (const LayerSpec& spec, const cpu::LayerArgs& args)
{
#ifdef DSS_NETS_WITH_ONEDNN
  return makePoolOneDnn (spec, args);
#else
  (void)args;
  return std::make_shared<cpu::NaivePool> (spec);
#endif
}

} // namespace layers
} // namespace dss
} // namespace pcl
