/*
 * pcl_dss: Concat: parameters and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "layers/layer_args.h"

#include <cstdint>
#include <pcl/dss/nets/layer.h>

#include <vector>

namespace pcl {
namespace dss {
namespace layers {

/** \brief Concat parameters and shape checks common to its implementations: bottoms equal but along \a axis_
 * (negative counts from the end). */
class ConcatBase : public Layer
{
public:
  explicit ConcatBase (LayerSpec spec);

protected:
  /** \brief Check the bottoms and tops, set ax_ (the axis, non-negative) and return the top's shape (the top is not
   * sized). */
  Shape
  concatShape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top);
  int axis_ = 1, ax_ = 1;
};

/** \brief The CPU implementation. */
Layer::Ptr
makeConcatCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeConcatCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
