/*
 * pcl_dss: Conv: spec parsing, shape inference and parameter blobs (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "layers/layer_args.h"
#include "layers/param_layer.h"

#include <cstdint>
#include <vector>

namespace pcl {
namespace dss {
namespace layers {

/** \brief Conv geometry common to its implementations. Spatial axes are padded to 3 (2D: depth 1). */
class ConvBase : public ParamLayerBase
{
public:
  explicit ConvBase (LayerSpec spec);
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override;
  double
  flops () const override;

protected:
  WindowParams win_;
  int spatial_ = 3;
  std::int64_t n_ = 0, c_ = 0;
  std::int64_t in_[3] = {1, 1, 1}, out_[3] = {1, 1, 1}, k_[3] = {1, 1, 1}, s_[3] = {1, 1, 1}, p_[3] = {0, 0, 0};
  Shape in_shape_;
};

/** \brief The CPU implementation (oneDNN when built with it, else plain loops). */
Layer::Ptr
makeConvCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The oneDNN implementation (builds with DSS_NETS_WITH_ONEDNN only). */
Layer::Ptr
makeConvOneDnn (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeConvCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
