/*
 * pcl_dss: ParamLayerBase: parsing of num_output / bias / relu / lr and decay multipliers, the parameter blobs.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/param_layer.h"
#include "param_utils.h"

namespace pcl {
namespace dss {
namespace layers {

ParamLayerBase::ParamLayerBase (LayerSpec spec) : Layer (std::move (spec))
{
  const auto& p = spec_.params;
  const std::string w = where ("Layer::Layer");
  num_output_ = param::getInt (p, "num_output", -1, 1, 1 << 24, w);
  if (num_output_ < 1)
    throw InvalidInput (w + "\"num_output\" is required");
  bias_ = param::getBool (p, "bias", true, w);
  relu_ = param::getBool (p, "relu", false, w);
  param::getPair (p, "lr_mult", lr_mult_, w);
  param::getPair (p, "decay_mult", decay_mult_, w);
  weight_.name = spec_.name + ".weight";
  bias_blob_.name = spec_.name + ".bias";
}

std::vector<Param>
ParamLayerBase::params ()
{
  std::vector<Param> out;
  if (!weight_.data.empty ())
    out.push_back ({&weight_, lr_mult_[0], decay_mult_[0]});
  if (bias_ && !bias_blob_.data.empty ())
    out.push_back ({&bias_blob_, lr_mult_[1], decay_mult_[1]});
  return out;
}

void
ParamLayerBase::setupParams (const Shape& weight_shape)
{
  if (weight_.data.empty ()) {
    weight_.data.resize (weight_shape);
    weight_.diff.resize (weight_shape);
    weight_.data.zero ();
    weight_.diff.zero ();
    if (bias_) {
      bias_blob_.data.resize ({num_output_});
      bias_blob_.diff.resize ({num_output_});
      bias_blob_.data.zero ();
      bias_blob_.diff.zero ();
    }
  } else if (weight_.data.shape () != weight_shape) {
    throw InvalidInput (where ("Layer::reshape") + "input needs weights " + shapeToString (weight_shape)
                        + " but the layer has " + shapeToString (weight_.data.shape ()));
  }
}

} // namespace layers
} // namespace dss
} // namespace pcl
