/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/box.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl {
namespace dss {

/** \brief The RPN heads' outputs of one image, in the layout of rpn_targets.h (RpnLevelTargets): per level,
 * \a score [2 A, P] softmax probabilities (channel a background, A + a object for the level's a-th type) and
 * \a bbox [6 A, P] offsets (channel 6 a + k), 2 A P and 6 A P floats. Index 0 is level 1, index 1 level 2. */
struct RpnHeadOutputs
{
  const float* score[2] = {nullptr, nullptr};
  const float* bbox[2] = {nullptr, nullptr};
};

/** \brief Options of the proposal decoding (DESIGN.md: NMS 0.35 per anchor type, top 150 each, top 2000). */
struct RpnProposalOptions
{
  float nms_iou = 0.35f;    ///< 3D NMS threshold within each anchor type
  int top_per_type = 150;   ///< boxes kept per anchor type after NMS (< 0: all)
  int top_total = 2000;     ///< proposals kept over all types, by score (< 0: all)
  float max_log_size = 4.f; ///< log size offsets are clamped to [-max, max] (an untrained head must not overflow)
  int threads = 0;          ///< OpenMP threads over the anchor types, <= 0: all cores
};

/** \brief Proposals of one image, best first. */
struct RpnProposals
{
  OrientedBox3DVector boxes;        ///< upright frame, axes along the room (yaw = room yaw); score = object probability
  std::vector<std::int64_t> anchor; ///< the anchor each box was regressed from (AnchorSet index layout)
};

/** \brief Decodes the RPN heads into proposals: every non-empty anchor regressed by its offsets
 * (AnchorSet::decode), 3D NMS per anchor type keeping the top \a top_per_type, then the top \a top_total over all
 * types by object probability (ties: the lower anchor index first). NMS runs in the room frame, where the boxes are
 * axis-aligned (IoU does not change with the frame); the boxes returned are in the upright frame.
 * \param non_empty one flag per anchor (findEmptyAnchors), or empty: every anchor is a candidate
 * Throws InvalidInput for a missing head, a mask of the wrong size or a non-finite score or offset (naming the
 * level, type and position). */
RpnProposals
decodeRpnProposals (const AnchorSet& anchors, const RpnHeadOutputs& heads, const std::vector<std::uint8_t>& non_empty,
                    float room_yaw, const RpnProposalOptions& options = RpnProposalOptions ());

} // namespace dss
} // namespace pcl
