/*
 * pcl_dss: Concat on the CPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/concat/concat.h"
#include "param_utils.h"
#include <cstring>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class ConcatLayer : public layers::ConcatBase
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

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeConcatCpu (const LayerSpec& spec, const cpu::LayerArgs&)
{
  return std::make_shared<cpu::ConcatLayer> (spec);
}

} // namespace layers
} // namespace dss
} // namespace pcl
