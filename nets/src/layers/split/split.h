/*
 * pcl_dss: Split: the views of its bottom and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "layers/layer_args.h"

#include <pcl/dss/nets/layer.h>

#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace layers {

/** \brief Split: one bottom, every top a view of it (forward is device-neutral); backward sums the top diffs. */
class SplitBase : public Layer
{
public:
  explicit SplitBase (LayerSpec spec) : Layer (std::move (spec)) {}
  int
  aliasedBottom () const override
  {
    return 0;
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override;

protected:
  /** \brief Check the bottom and top counts (the tops are not sized). */
  void
  checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) const;
};

/** \brief The CPU implementation. */
Layer::Ptr
makeSplitCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeSplitCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
