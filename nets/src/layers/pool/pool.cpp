/*
 * pcl_dss: Pool (max pooling): spec parsing and shape inference (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/pool/pool.h"
#include "layers/window_geometry.h"
#include "param_utils.h"
#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

PoolBase::PoolBase (LayerSpec spec) : Layer (std::move (spec))
{
  const auto& p = spec_.params;
  const std::string w = where ("Pool::Pool");
  const std::string method = param::getString (p, "method", "max", w);
  if (method != "max")
    throw InvalidInput (w + "only \"max\" pooling is implemented, not \"" + method + "\"");
  win_ = WindowParams::parse (p, windowRank (p), true, w);
  spatial_ = static_cast<int> (win_.kernel.size ());
  for (std::size_t i = 0; i < win_.kernel.size (); ++i)
    if (win_.pad[i] >= win_.kernel[i])
      throw InvalidInput (w + "\"pad\" must be smaller than \"kernel\"");
}

void
PoolBase::reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("Pool::reshape");
  param::checkCounts (bottom, top, 1, 1, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  checkWindowRank (s, spatial_, "window", w);
  n_ = s[0];
  c_ = s[1];
  if (n_ < 1 || c_ < 1)
    throw InvalidInput (w + "empty input " + shapeToString (s));
  const int off = 3 - spatial_;
  Shape out{n_, c_};
  windowAxes (win_, s, in_, k_, s_, p_);
  for (int i = 0; i < spatial_; ++i) {
    const auto ui = static_cast<std::size_t> (i);
    if (s[2 + ui] + 2 * win_.pad[ui] < win_.kernel[ui])
      throw InvalidInput (w + "input " + shapeToString (s) + " is smaller than the window");
    out_[off + i] = win_.outSize (ui, s[2 + ui]);
    out.push_back (out_[off + i]);
  }
  in_shape_ = s;
  top[0]->data.resize (out);
}

} // namespace layers
} // namespace dss
} // namespace pcl
