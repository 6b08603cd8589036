/*
 * pcl_dss: Conv: spec parsing, shape inference and parameter blobs (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/conv/conv.h"
#include "param_utils.h"
#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

ConvBase::ConvBase (LayerSpec spec) : ParamLayerBase (std::move (spec))
{
  const auto& p = spec_.params;
  int rank = 3;
  if (p.contains ("kernel") && p.at ("kernel").is_array ())
    rank = static_cast<int> (p.at ("kernel").size ());
  win_ = WindowParams::parse (p, rank, false, where ("Conv::Conv"));
  spatial_ = static_cast<int> (win_.kernel.size ());
}

void
ConvBase::reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  const std::string w = where ("Conv::reshape");
  param::checkCounts (bottom, top, 1, 1, 1, w);
  const Shape& s = bottom[0]->data.shape ();
  if (static_cast<int> (s.size ()) != spatial_ + 2)
    throw InvalidInput (w + "input " + shapeToString (s) + " does not fit a " + std::to_string (spatial_)
                        + "D kernel (need rank " + std::to_string (spatial_ + 2) + ")");
  n_ = s[0];
  c_ = s[1];
  const int off = 3 - spatial_;
  Shape out{n_, num_output_};
  Shape wshape{num_output_, c_};
  for (int i = 0; i < 3; ++i) {
    in_[i] = 1, k_[i] = 1, s_[i] = 1, p_[i] = 0;
  }
  for (int i = 0; i < spatial_; ++i) {
    const auto ui = static_cast<std::size_t> (i);
    in_[off + i] = s[2 + ui];
    k_[off + i] = win_.kernel[ui];
    s_[off + i] = win_.stride[ui];
    p_[off + i] = win_.pad[ui];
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
