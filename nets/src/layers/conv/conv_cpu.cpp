/*
 * pcl_dss: Conv as straightforward loops (the CPU backend without oneDNN, as on the GPU machine).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/conv/conv.h"
#include <algorithm>
#include <cstring>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class NaiveConv : public layers::ConvBase
{
public:
  using layers::ConvBase::ConvBase;

  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const float* x = cfp (bottom[0]->data);
    const float* w = cfp (weight_.data);
    const float* b = bias_ ? cfp (bias_blob_.data) : nullptr;
    float* y = fp (top[0]->data);
    const std::int64_t O = num_output_, C = c_;
    const std::int64_t ID = in_[0], IH = in_[1], IW = in_[2], OD = out_[0], OH = out_[1], OW = out_[2];
    const std::int64_t KD = k_[0], KH = k_[1], KW = k_[2];
    const bool relu = relu_;
#pragma omp parallel for collapse(2) schedule(static)
    for (std::int64_t n = 0; n < n_; ++n)
      for (std::int64_t o = 0; o < O; ++o) {
        float* yo = y + (n * O + o) * OD * OH * OW;
        for (std::int64_t od = 0; od < OD; ++od)
          for (std::int64_t oh = 0; oh < OH; ++oh)
            for (std::int64_t ow = 0; ow < OW; ++ow) {
              float acc = b ? b[o] : 0.f;
              for (std::int64_t c = 0; c < C; ++c) {
                const float* xc = x + (n * C + c) * ID * IH * IW;
                const float* wc = w + (o * C + c) * KD * KH * KW;
                for (std::int64_t kd = 0; kd < KD; ++kd) {
                  const std::int64_t id = od * s_[0] - p_[0] + kd;
                  if (id < 0 || id >= ID)
                    continue;
                  for (std::int64_t kh = 0; kh < KH; ++kh) {
                    const std::int64_t ih = oh * s_[1] - p_[1] + kh;
                    if (ih < 0 || ih >= IH)
                      continue;
                    for (std::int64_t kw = 0; kw < KW; ++kw) {
                      const std::int64_t iw = ow * s_[2] - p_[2] + kw;
                      if (iw < 0 || iw >= IW)
                        continue;
                      acc += xc[(id * IH + ih) * IW + iw] * wc[(kd * KH + kh) * KW + kw];
                    }
                  }
                }
              }
              yo[(od * OH + oh) * OW + ow] = relu && acc < 0.f ? 0.f : acc;
            }
      }
  }

  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::int64_t O = num_output_, C = c_;
    const std::int64_t ID = in_[0], IH = in_[1], IW = in_[2], OD = out_[0], OH = out_[1], OW = out_[2];
    const std::int64_t KD = k_[0], KH = k_[1], KW = k_[2];
    const std::int64_t osz = OD * OH * OW, isz = ID * IH * IW, ksz = KD * KH * KW;
    const float* dy0 = cfp (top[0]->diff);
    std::vector<float> masked;
    const float* dy = dy0;
    if (relu_) {
      masked.resize (static_cast<std::size_t> (top[0]->data.numel ()));
      reluMask (cfp (top[0]->data), dy0, masked.data (), top[0]->data.numel ());
      dy = masked.data ();
    }
    const float* x = cfp (bottom[0]->data);
    const float* w = cfp (weight_.data);
    // parameter gradients (accumulated)
    float* dw = fp (weight_.diff);
#pragma omp parallel for collapse(2) schedule(static)
    for (std::int64_t o = 0; o < O; ++o)
      for (std::int64_t c = 0; c < C; ++c)
        for (std::int64_t kd = 0; kd < KD; ++kd)
          for (std::int64_t kh = 0; kh < KH; ++kh)
            for (std::int64_t kw = 0; kw < KW; ++kw) {
              double acc = 0.0;
              for (std::int64_t n = 0; n < n_; ++n) {
                const float* xc = x + (n * C + c) * isz;
                const float* dyo = dy + (n * O + o) * osz;
                for (std::int64_t od = 0; od < OD; ++od) {
                  const std::int64_t id = od * s_[0] - p_[0] + kd;
                  if (id < 0 || id >= ID)
                    continue;
                  for (std::int64_t oh = 0; oh < OH; ++oh) {
                    const std::int64_t ih = oh * s_[1] - p_[1] + kh;
                    if (ih < 0 || ih >= IH)
                      continue;
                    for (std::int64_t ow = 0; ow < OW; ++ow) {
                      const std::int64_t iw = ow * s_[2] - p_[2] + kw;
                      if (iw < 0 || iw >= IW)
                        continue;
                      acc += static_cast<double> (xc[(id * IH + ih) * IW + iw]) * dyo[(od * OH + oh) * OW + ow];
                    }
                  }
                }
              }
              dw[(o * C + c) * ksz + (kd * KH + kh) * KW + kw] += static_cast<float> (acc);
            }
    if (bias_) {
      float* db = fp (bias_blob_.diff);
      for (std::int64_t o = 0; o < O; ++o) {
        double acc = 0.0;
        for (std::int64_t n = 0; n < n_; ++n)
          for (std::int64_t i = 0; i < osz; ++i)
            acc += dy[(n * O + o) * osz + i];
        db[o] += static_cast<float> (acc);
      }
    }
    if (!pd[0])
      return;
    float* dx = fp (bottom[0]->diff);
#pragma omp parallel for collapse(2) schedule(static)
    for (std::int64_t n = 0; n < n_; ++n)
      for (std::int64_t c = 0; c < C; ++c) {
        float* dxc = dx + (n * C + c) * isz;
        std::fill (dxc, dxc + isz, 0.f);
        for (std::int64_t o = 0; o < O; ++o) {
          const float* wc = w + (o * C + c) * ksz;
          const float* dyo = dy + (n * O + o) * osz;
          for (std::int64_t od = 0; od < OD; ++od)
            for (std::int64_t oh = 0; oh < OH; ++oh)
              for (std::int64_t ow = 0; ow < OW; ++ow) {
                const float g = dyo[(od * OH + oh) * OW + ow];
                if (g == 0.f)
                  continue;
                for (std::int64_t kd = 0; kd < KD; ++kd) {
                  const std::int64_t id = od * s_[0] - p_[0] + kd;
                  if (id < 0 || id >= ID)
                    continue;
                  for (std::int64_t kh = 0; kh < KH; ++kh) {
                    const std::int64_t ih = oh * s_[1] - p_[1] + kh;
                    if (ih < 0 || ih >= IH)
                      continue;
                    for (std::int64_t kw = 0; kw < KW; ++kw) {
                      const std::int64_t iw = ow * s_[2] - p_[2] + kw;
                      if (iw < 0 || iw >= IW)
                        continue;
                      dxc[(id * IH + ih) * IW + iw] += g * wc[(kd * KH + kh) * KW + kw];
                    }
                  }
                }
              }
        }
      }
  }
};

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeConvCpu (const LayerSpec& spec, const cpu::LayerArgs& args)
{
#ifdef DSS_NETS_WITH_ONEDNN
  return makeConvOneDnn (spec, args);
#else
  (void)args;
  return std::make_shared<cpu::NaiveConv> (spec);
#endif
}

} // namespace layers
} // namespace dss
} // namespace pcl
