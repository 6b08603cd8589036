/*
 * pcl_dss: ReLU: its parameter and shape checks.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/relu/relu.h"
#include "param_utils.h"
#include <utility>

namespace pcl {
namespace dss {
namespace layers {

ReLUBase::ReLUBase (LayerSpec spec) : Layer (std::move (spec))
{
  slope_ = param::getFloat (spec_.params, "negative_slope", 0.f, where ("ReLU::ReLU"));
}

void
ReLUBase::checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) const
{
  param::checkCounts (bottom, top, 1, 1, 1, where ("ReLU::reshape"));
}

} // namespace layers
} // namespace dss
} // namespace pcl
