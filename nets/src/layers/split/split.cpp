/*
 * pcl_dss: Split: the views of its bottom and shape checks.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/split/split.h"
#include "param_utils.h"

namespace pcl {
namespace dss {
namespace layers {

void
SplitBase::forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top)
{
  for (Blob* t : top)
    t->data = bottom[0]->data.view (bottom[0]->data.shape ());
}

void
SplitBase::checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) const
{
  param::checkCounts (bottom, top, 1, 1, static_cast<int> (top.size ()), where ("Split::reshape"));
}

} // namespace layers
} // namespace dss
} // namespace pcl
