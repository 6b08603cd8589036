/*
 * pcl_dss: InnerProduct: shape inference and parameter blobs (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/inner_product/inner_product.h"
#include "param_utils.h"
#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

InnerProductBase::InnerProductBase (LayerSpec spec) : ParamLayerBase (std::move (spec)) {}

void
InnerProductBase::reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("InnerProduct::reshape");
  param::checkCounts (bottom, top, 1, 1, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  if (s.size () < 2)
    throw InvalidInput (w + "input " + shapeToString (s) + " needs at least 2 dimensions");
  n_ = s[0];
  k_ = shapeNumel (s) / std::max<std::int64_t> (n_, 1);
  if (n_ < 1 || k_ < 1)
    throw InvalidInput (w + "empty input " + shapeToString (s));
  setupParams ({num_output_, k_});
  in_shape_ = s;
  top[0]->data.resize ({n_, num_output_});
}

} // namespace layers
} // namespace dss
} // namespace pcl
