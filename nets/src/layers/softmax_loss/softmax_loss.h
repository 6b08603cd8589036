/*
 * pcl_dss: SoftmaxWithLoss: parameters and shape checks (device-neutral).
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

/** \brief SoftmaxWithLoss parameters and shape checks common to its implementations: bottoms scores, labels
 * [, weights], tops loss [, prob], softmax over \a axis_; normalisation "valid" by default. */
class SoftmaxLossBase : public LossBase
{
public:
  explicit SoftmaxLossBase (LayerSpec spec);

protected:
  /** \brief Check the bottoms and tops and set outer_, inner_ and classes_ (the tops are not sized). */
  void
  checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top);
  int axis_ = 1, ignore_ = -1;
  std::int64_t outer_ = 0, inner_ = 0, classes_ = 0;
};

/** \brief The CPU implementation. */
Layer::Ptr
makeSoftmaxWithLossCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeSoftmaxWithLossCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
