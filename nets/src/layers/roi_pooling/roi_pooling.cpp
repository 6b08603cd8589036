/*
 * pcl_dss: ROIPooling: parameters and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/roi_pooling/roi_pooling.h"
#include "param_utils.h"
#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

ROIPoolingBase::ROIPoolingBase (LayerSpec spec) : Layer (std::move (spec))
{
  const std::string w = where ("ROIPooling::ROIPooling");
  ph_ = param::getInt (spec_.params, "pooled_h", 7, 1, 4096, w);
  pw_ = param::getInt (spec_.params, "pooled_w", 7, 1, 4096, w);
  scale_ = param::getFloat (spec_.params, "spatial_scale", 1.f / 16.f, w);
  if (!(scale_ > 0.f) || !std::isfinite (scale_))
    throw InvalidInput (w + "\"spatial_scale\" must be positive");
}

Shape
ROIPoolingBase::pooledShape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("ROIPooling::reshape");
  param::checkCounts (bottom, top, 2, 2, 1, w);
  const Shape& f = bottom[0]->data.shape ();
  const Shape& r = bottom[1]->data.shape ();
  if (f.size () != 4)
    throw InvalidInput (w + "features must be [N, C, H, W], got " + shapeToString (f));
  if (r.size () != 2 || r[1] != 5)
    throw InvalidInput (w + "rois must be [R, 5] (batch, x1, y1, x2, y2), got " + shapeToString (r));
  return {r[0], f[1], ph_, pw_};
}

} // namespace layers
} // namespace dss
} // namespace pcl
