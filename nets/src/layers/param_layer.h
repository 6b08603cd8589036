/*
 * pcl_dss: ParamLayerBase, the weight and bias of Conv and InnerProduct (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/layer.h>

#include <cstdint>

namespace pcl {
namespace dss {
namespace layers {

/** \brief Layer with a Conv / InnerProduct weight and bias (shared parsing and parameter handling). */
class ParamLayerBase : public Layer
{
public:
  explicit ParamLayerBase (LayerSpec spec);
  std::vector<Param>
  params () override;

protected:
  /** \brief Create (first call) or check the parameter blobs. */
  void
  setupParams (const Shape& weight_shape);
  std::int64_t num_output_ = 0;
  bool bias_ = true;
  bool relu_ = false;
  Blob weight_, bias_blob_;
  float lr_mult_[2] = {1.f, 2.f};
  float decay_mult_[2] = {1.f, 0.f};
};

} // namespace layers
} // namespace dss
} // namespace pcl
