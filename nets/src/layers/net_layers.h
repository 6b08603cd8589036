/*
 * pcl_dss: the layers a Net makes itself on any backend (device-neutral): Input / Data and Reshape (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/layer.h>

#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace layers {

/** Input / Data: a named blob the caller fills; shape from params "shape" or Net::reshapeInput. */
class InputLayer : public Layer
{
public:
  explicit InputLayer (LayerSpec spec);
  /** Use \a s from the next reshape on (Net::reshapeInput). */
  void
  setShape (const Shape& s);
  void
  reshape (const std::vector<Blob*>&, const std::vector<Blob*>& top) override
  {
    top[0]->data.resize (shape_);
  }
  void
  forward (const std::vector<Blob*>&, const std::vector<Blob*>&) override
  {}
  void
  backward (const std::vector<Blob*>&, const std::vector<bool>&, const std::vector<Blob*>&) override
  {}

private:
  Shape shape_;
};

/** \brief True for the input layer types ("Input", "Data"). */
bool
isInputType (const std::string& t);

/** \brief Reshape: a view of the bottom (data, and diff while training) with Caffe's 0 / -1 rules. */
Layer::Ptr
makeReshapeLayer (const LayerSpec& spec);

} // namespace layers
} // namespace dss
} // namespace pcl
