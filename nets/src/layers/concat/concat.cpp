/*
 * pcl_dss: Concat: parameters and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/concat/concat.h"
#include "param_utils.h"
#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

ConcatBase::ConcatBase (LayerSpec spec) : Layer (std::move (spec))
{
  axis_ = static_cast<int> (param::getInt (spec_.params, "axis", 1, -8, 8, where ("Concat::Concat")));
}

Shape
ConcatBase::concatShape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("Concat::reshape");
  param::checkCounts (bottom, top, 1, 64, 1, w);
  Shape s = bottom[0]->data.shape ();
  const int r = static_cast<int> (s.size ());
  ax_ = axis_ < 0 ? axis_ + r : axis_;
  if (ax_ < 0 || ax_ >= r)
    throw InvalidInput (w + "axis " + std::to_string (axis_) + " out of range for " + shapeToString (s));
  std::int64_t total = 0;
  for (const Blob* b : bottom) {
    const Shape& t = b->data.shape ();
    bool ok = t.size () == s.size ();
    for (std::size_t i = 0; ok && i < t.size (); ++i)
      ok = static_cast<int> (i) == ax_ || t[i] == s[i];
    if (!ok)
      throw InvalidInput (w + "inputs " + shapeToString (s) + " and " + shapeToString (t) + " differ outside axis "
                          + std::to_string (ax_));
    total += t[static_cast<std::size_t> (ax_)];
  }
  s[static_cast<std::size_t> (ax_)] = total;
  return s;
}

} // namespace layers
} // namespace dss
} // namespace pcl
