/*
 * pcl_dss: Split on the CPU (backward sums the top diffs).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/split/split.h"
#include <cstring>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class SplitLayer : public layers::SplitBase
{
public:
  using SplitBase::SplitBase;
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    for (Blob* t : top)
      t->data.resize (bottom[0]->data.shape ());
  }
  bool
  supportsNativeLayout () const override
  {
    return true; // the tops are views: whatever layout the bottom holds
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

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeSplitCpu (const LayerSpec& spec, const cpu::LayerArgs&)
{
  return std::make_shared<cpu::SplitLayer> (spec);
}

} // namespace layers
} // namespace dss
} // namespace pcl
