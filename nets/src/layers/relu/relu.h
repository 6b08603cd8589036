/*
 * pcl_dss: ReLU: its parameter and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "layers/layer_args.h"

#include <pcl/dss/nets/layer.h>

#include <vector>

namespace pcl {
namespace dss {
namespace layers {

/** \brief ReLU (leaky with "negative_slope"): one bottom, one top of its shape. */
class ReLUBase : public Layer
{
public:
  explicit ReLUBase (LayerSpec spec);

protected:
  /** \brief Check the bottom and top counts (the top is not sized). */
  void
  checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) const;
  float slope_ = 0.f;
};

/** \brief The CPU implementation. */
Layer::Ptr
makeReLUCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeReLUCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
