/*
 * pcl_dss: ReLU on the CPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/relu/relu.h"

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class ReLULayer : public layers::ReLUBase
{
public:
  using ReLUBase::ReLUBase;
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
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
};

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeReLUCpu (const LayerSpec& spec, const cpu::LayerArgs&)
{
  return std::make_shared<cpu::ReLULayer> (spec);
}

} // namespace layers
} // namespace dss
} // namespace pcl
