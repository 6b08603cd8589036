/*
 * pcl_dss: SmoothL1Loss: parameters and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "layers/layer_args.h"
#include "layers/loss_layer.h"

#include <cstdint>
#include <vector>

namespace pcl {
namespace dss {
namespace layers {

/** \brief SmoothL1Loss parameters and shape checks common to its implementations: bottoms predictions, targets
 * [, weights] of equal size, top loss; normalisation "batch" by default. */
class SmoothL1LossBase : public LossBase
{
public:
  explicit SmoothL1LossBase (LayerSpec spec);

protected:
  /** \brief Check the bottoms and tops (the top is not sized). */
  void
  checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top);
  float sigma_ = 1.f;
};

/** \brief The CPU implementation. */
Layer::Ptr
makeSmoothL1LossCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeSmoothL1LossCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
