/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>

#include <vector>

namespace pcl {
namespace dss {

/** \brief Greedy 3D non-maximum suppression.
 *
 * Visits boxes by descending score (ties: lower index first) and keeps a box unless its 3D IoU with an already
 * kept box exceeds \a threshold. Stops after \a top_k kept boxes (top_k < 0: no limit).
 * When every box is axis-aligned (yaw a multiple of 90 degrees, as RPN anchors in the room frame are), a fast path
 * computes IoU from the bounds directly.
 * \return indices into \a boxes of the kept boxes, best first
 */
std::vector<int>
nms3d (const std::vector<OrientedBox3D>& boxes, float threshold, int top_k = -1);

/** \brief NMS separately per label (per-class NMS of the post-processing); returns indices sorted by score. */
std::vector<int>
nms3dPerClass (const std::vector<OrientedBox3D>& boxes, float threshold, int top_k_per_class = -1);

} // namespace dss
} // namespace pcl
