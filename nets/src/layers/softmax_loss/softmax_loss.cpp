/*
 * pcl_dss: SoftmaxWithLoss: parameters and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/softmax_loss/softmax_loss.h"
#include "param_utils.h"
#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

SoftmaxLossBase::SoftmaxLossBase (LayerSpec spec) : LossBase (std::move (spec))
{
  const std::string w = where ("SoftmaxWithLoss::SoftmaxWithLoss");
  axis_ = static_cast<int> (param::getInt (spec_.params, "axis", 1, 0, 8, w));
  ignore_ = static_cast<int> (param::getInt (spec_.params, "ignore_label", -1, -1000000, 1000000, w));
  norm_ = parseLossNormalization (spec_.params, "valid", w);
}

void
SoftmaxLossBase::checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("SoftmaxWithLoss::reshape");
  if (top.empty () || top.size () > 2)
    throw InvalidInput (w + "needs 1 or 2 tops (loss [, prob])");
  if (bottom.size () < 2 || bottom.size () > 3)
    throw InvalidInput (w + "needs bottoms scores, labels [, weights]");
  const Shape& s = bottom[0]->data.shape ();
  if (static_cast<int> (s.size ()) <= axis_)
    throw InvalidInput (w + "scores " + shapeToString (s) + " have no axis " + std::to_string (axis_));
  outer_ = 1;
  inner_ = 1;
  for (int i = 0; i < axis_; ++i)
    outer_ *= s[static_cast<std::size_t> (i)];
  for (std::size_t i = static_cast<std::size_t> (axis_) + 1; i < s.size (); ++i)
    inner_ *= s[i];
  classes_ = s[static_cast<std::size_t> (axis_)];
  if (bottom[1]->data.numel () != outer_ * inner_)
    throw InvalidInput (w + "labels " + shapeToString (bottom[1]->data.shape ()) + " do not match scores "
                        + shapeToString (s) + " (need " + std::to_string (outer_ * inner_) + " labels)");
  if (bottom.size () == 3 && bottom[2]->data.numel () != outer_ * inner_)
    throw InvalidInput (w + "weights " + shapeToString (bottom[2]->data.shape ()) + " do not match the labels");
}

} // namespace layers
} // namespace dss
} // namespace pcl
