/*
 * pcl_dss: InnerProduct: shape inference and parameter blobs (device-neutral).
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

/** \brief InnerProduct geometry common to its implementations. */
class InnerProductBase : public ParamLayerBase
{
public:
  explicit InnerProductBase (LayerSpec spec);
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override;
  double
  flops () const override
  {
    return 2.0 * static_cast<double> (n_) * static_cast<double> (k_) * static_cast<double> (num_output_);
  }

protected:
  std::int64_t n_ = 0, k_ = 0;
  Shape in_shape_;
};

/** \brief The CPU implementation (oneDNN when built with it, else plain loops). */
Layer::Ptr
makeInnerProductCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The oneDNN implementation (builds with DSS_NETS_WITH_ONEDNN only). */
Layer::Ptr
makeInnerProductOneDnn (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeInnerProductCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
