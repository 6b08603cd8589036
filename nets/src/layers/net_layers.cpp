/*
 * pcl_dss: Input / Data and Reshape, the layers a Net makes itself.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/net_layers.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

#include <utility>

namespace pcl {
namespace dss {
namespace layers {

InputLayer::InputLayer (LayerSpec spec) : Layer (std::move (spec))
{
  const std::string w = where ("Input::Input");
  if (spec_.tops.size () != 1 || !spec_.bottoms.empty ())
    throw InvalidInput (w + "needs exactly one top and no bottoms");
  if (!spec_.params.contains ("shape") || !spec_.params.at ("shape").is_array () || spec_.params.at ("shape").empty ())
    throw InvalidInput (w + "needs \"shape\": [N, C, ...]");
  for (const auto& d : spec_.params.at ("shape")) {
    if (!d.is_number_integer () || d.get<std::int64_t> () < 1 || d.get<std::int64_t> () > (1ll << 31))
      throw InvalidInput (w + "\"shape\" must hold positive integers");
    shape_.push_back (d.get<std::int64_t> ());
  }
  shapeNumel (shape_);
}

void
InputLayer::setShape (const Shape& s)
{
  for (auto d : s)
    if (d < 1)
      throw InvalidInput (where ("Net::reshapeInput") + "shape " + shapeToString (s) + " has a dimension < 1");
  shapeNumel (s);
  shape_ = s;
}

namespace {

/** Reshape: a view of the bottom (data, and diff while training) with Caffe's 0 / -1 rules. */
class ReshapeLayer : public Layer
{
public:
  explicit ReshapeLayer (LayerSpec spec) : Layer (std::move (spec))
  {
    const std::string w = where ("Reshape::Reshape");
    if (!spec_.params.contains ("shape") || !spec_.params.at ("shape").is_array ()
        || spec_.params.at ("shape").empty ())
      throw InvalidInput (w + "needs \"shape\" (0 = copy the input's dimension, -1 = inferred)");
    int infer = 0;
    for (const auto& d : spec_.params.at ("shape")) {
      if (!d.is_number_integer () || d.get<std::int64_t> () < -1 || d.get<std::int64_t> () > (1ll << 40))
        throw InvalidInput (w + "\"shape\" must hold integers >= -1");
      spec_shape_.push_back (d.get<std::int64_t> ());
      infer += spec_shape_.back () == -1;
    }
    if (infer > 1)
      throw InvalidInput (w + "\"shape\" may hold at most one -1");
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("Reshape::reshape");
    param::checkCounts (bottom, top, 1, 1, 1, w);
    const Shape& in = bottom[0]->data.shape ();
    Shape out;
    std::int64_t known = 1;
    int infer_at = -1;
    for (std::size_t i = 0; i < spec_shape_.size (); ++i) {
      std::int64_t d = spec_shape_[i];
      if (d == 0) {
        if (i >= in.size ())
          throw InvalidInput (w + "0 at axis " + std::to_string (i) + " but the input " + shapeToString (in)
                              + " has no such axis");
        d = in[i];
      }
      if (d == -1)
        infer_at = static_cast<int> (i);
      else
        known *= d;
      out.push_back (d);
    }
    const std::int64_t n = bottom[0]->data.numel ();
    if (infer_at >= 0) {
      if (known == 0 || n % known != 0)
        throw InvalidInput (w + "cannot reshape " + shapeToString (in) + " to " + shapeToString (spec_shape_));
      out[static_cast<std::size_t> (infer_at)] = n / known;
    }
    if (shapeNumel (out) != n)
      throw InvalidInput (w + "cannot reshape " + shapeToString (in) + " to " + shapeToString (out)
                          + " (element counts differ)");
    top[0]->data.resize (out);
  }
  int
  aliasedBottom () const override
  {
    return 0;
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const Shape s = top[0]->data.shape ();
    top[0]->data = bottom[0]->data.view (s);
    if (!bottom[0]->diff.empty ())
      top[0]->diff = bottom[0]->diff.view (s);
  }
  void
  backward (const std::vector<Blob*>&, const std::vector<bool>&, const std::vector<Blob*>&) override
  {} // the top's diff is a view of the bottom's

private:
  Shape spec_shape_;
};

} // namespace

Layer::Ptr
makeReshapeLayer (const LayerSpec& spec)
{
  return std::make_shared<ReshapeLayer> (spec);
}

bool
isInputType (const std::string& t)
{
  return t == "Input" || t == "Data";
}

} // namespace layers
} // namespace dss
} // namespace pcl
