/*
 * pcl_dss: LossBase and the loss normalisation shared by the loss layers (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/layer.h>

#include <string>
#include <utility>

namespace pcl {
namespace dss {
namespace layers {

/** \brief A loss layer: its normalisation and the divisor of the last forward pass. */
class LossBase : public Layer
{
public:
  explicit LossBase (LayerSpec spec) : Layer (std::move (spec)) {}
  bool
  isLoss () const override
  {
    return true;
  }

protected:
  LossNormalization norm_ = LossNormalization::Valid;
  double norm_value_ = 0.0;
};

/** \brief The "normalization" parameter of a loss layer (valid, batch, weights, none; \a dflt when absent); \a w
 * prefixes error messages. */
LossNormalization
parseLossNormalization (const nlohmann::json& params, const char* dflt, const std::string& w);

/** \brief What the summed loss is divided by under \a norm: the count of \a valid elements, the \a batch size, the
 * sum of the \a weights, or 1. */
double
lossNormalizer (LossNormalization norm, double valid, double batch, double weights);

} // namespace layers
} // namespace dss
} // namespace pcl
