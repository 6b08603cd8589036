/*
 * pcl_dss: the "normalization" parameter of the loss layers and its divisor.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/loss_layer.h"
#include "param_utils.h"

namespace pcl {
namespace dss {
namespace layers {

LossNormalization
parseLossNormalization (const nlohmann::json& params, const char* dflt, const std::string& w)
{
  const std::string s = param::getString (params, "normalization", dflt, w);
  if (s == "valid")
    return LossNormalization::Valid;
  if (s == "batch")
    return LossNormalization::Batch;
  if (s == "weights")
    return LossNormalization::Weights;
  if (s == "none")
    return LossNormalization::None;
  throw InvalidInput (w + "unknown \"normalization\" '" + s + "' (valid, batch, weights, none)");
}

double
lossNormalizer (LossNormalization norm, double valid, double batch, double weights)
{
  switch (norm) {
  case LossNormalization::Valid:
    return valid;
  case LossNormalization::Batch:
    return batch;
  case LossNormalization::Weights:
    return weights;
  case LossNormalization::None:
    return 1.0;
  }
  return 1.0;
}

} // namespace layers
} // namespace dss
} // namespace pcl
