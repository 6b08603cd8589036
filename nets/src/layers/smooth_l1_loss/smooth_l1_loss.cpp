/*
 * pcl_dss: SmoothL1Loss: parameters and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/smooth_l1_loss/smooth_l1_loss.h"
#include "param_utils.h"
#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

SmoothL1LossBase::SmoothL1LossBase (LayerSpec spec) : LossBase (std::move (spec))
{
  const std::string w = where ("SmoothL1Loss::SmoothL1Loss");
  sigma_ = param::getFloat (spec_.params, "sigma", 1.f, w);
  if (!(sigma_ > 0.f) || !std::isfinite (sigma_))
    throw InvalidInput (w + "\"sigma\" must be positive");
  norm_ = parseLossNormalization (spec_.params, "batch", w);
}

void
SmoothL1LossBase::checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("SmoothL1Loss::reshape");
  param::checkCounts (bottom, top, 2, 3, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  for (std::size_t b = 1; b < bottom.size (); ++b)
    if (bottom[b]->data.numel () != bottom[0]->data.numel ())
      throw InvalidInput (w + "input " + std::to_string (b) + " " + shapeToString (bottom[b]->data.shape ())
                          + " does not match predictions " + shapeToString (s));
  if (s.empty ())
    throw InvalidInput (w + "empty predictions");
}

} // namespace layers
} // namespace dss
} // namespace pcl
