/*
 * pcl_dss: Conv: spec parsing, shape inference and parameter blobs (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/conv/conv.h"
#include "layers/window_geometry.h"
#include "param_utils.h"
#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

ConvBase::ConvBase (LayerSpec spec) : ParamLayerBase (std::move (spec))
{
  const auto& p = spec_.params;
  win_ = WindowParams::parse (p, windowRank (p), false, where ("Conv::Conv"));
  spatial_ = static_cast<int> (win_.kernel.size ());
}

void
ConvBase::reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("Conv::reshape");
  param::checkCounts (bottom, top, 1, 1, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  checkWindowRank (s, spatial_, "kernel", w);
  n_ = s[0];
  c_ = s[1];
  const int off = 3 - spatial_;
  Shape out{n_, num_output_};
  Shape wshape{num_output_, c_};
  windowAxes (win_, s, in_, k_, s_, p_);
  for (int i = 0; i < spatial_; ++i) {
    const auto ui = static_cast<std::size_t> (i);
    const std::int64_t o = win_.outSize (ui, s[2 + ui]);
    if (s[2 + ui] + 2 * win_.pad[ui] < win_.kernel[ui] || o < 1)
      throw InvalidInput (w + "input " + shapeToString (s) + " is smaller than the kernel");
    out_[off + i] = o;
    out.push_back (o);
    wshape.push_back (win_.kernel[ui]);
  }
  if (n_ < 1 || c_ < 1)
    throw InvalidInput (w + "empty input " + shapeToString (s));
  setupParams (wshape);
  in_shape_ = s;
  top[0]->data.resize (out);
}

double
ConvBase::flops () const
{
  const double outs = static_cast<double> (n_) * static_cast<double> (num_output_) * static_cast<double> (out_[0])
                      * static_cast<double> (out_[1]) * static_cast<double> (out_[2]);
  return 2.0 * outs * static_cast<double> (c_ * k_[0] * k_[1] * k_[2]);
}

} // namespace layers
} // namespace dss
} // namespace pcl
