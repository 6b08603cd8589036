/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/box.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Thresholds of the RPN's label assignment (DESIGN.md). */
struct AnchorLabelOptions
{
  float positive_iou_level1 = 0.30f; ///< an anchor of level 1 is positive above this IoU
  float positive_iou_level2 = 0.35f; ///< an anchor of level 2 is positive above this IoU
  float negative_iou = 0.15f;        ///< negative below this IoU (both levels); in between: ignored
  /** Each ground truth's best anchor (over both levels) is made positive when its IoU exceeds this; the original
   * code used 0.25 (and only up to 0.35), the issue asks for every ground truth. */
  float best_anchor_min_iou = 0.f;
  int threads = 0; ///< OpenMP threads, <= 0: all cores
};

/** \brief Per-anchor labels in the \ref AnchorSet index layout. */
struct AnchorLabels
{
  static constexpr std::int8_t kIgnore = -1, kNegative = 0, kPositive = 1;
  std::vector<std::int8_t> label;        ///< kPositive, kNegative or kIgnore (empty anchors are always kIgnore)
  std::vector<float> max_iou;            ///< the anchor's highest IoU with a ground truth (0 for empty anchors)
  std::vector<std::int32_t> matched;     ///< ground truth of that IoU (first one on ties), -1 where it is 0
  std::vector<std::int64_t> best_anchor; ///< per ground truth: its best non-empty anchor, -1 if none overlaps it
  std::size_t num_positive[2] = {0, 0};  ///< per level (index level - 1)
  std::size_t num_negative[2] = {0, 0};
};

/** \brief Label assignment of the RPN.
 *
 * The exact 3D IoU (iou.h) of every non-empty anchor with every ground truth: positive above the level's threshold,
 * negative below \a negative_iou, ignored in between; each ground truth's best non-empty anchor over both levels
 * (ties: the lowest anchor index) is positive too, matched to the ground truth of its highest IoU as every anchor
 * is. Only anchors whose room-frame bounds overlap a ground truth's room-frame bounds are compared with it, which
 * is exact: the others have IoU 0.
 * \param non_empty one flag per anchor (see findEmptyAnchors), or empty: every anchor counts
 * \param gt ground-truth boxes in the upright frame (gravity-aligned, half sizes > 0)
 * \param room_yaw the room yaw the anchors are turned by
 */
AnchorLabels
assignAnchorLabels (const AnchorSet& anchors, const std::vector<std::uint8_t>& non_empty, const OrientedBox3DVector& gt,
                    float room_yaw, const AnchorLabelOptions& options = AnchorLabelOptions ());

/** \brief Grid-position index of the RPN heads: p = (ix * ny + iy) * nz + iz (the D, H, W of an NCDHW tensor of
 * [1, C, 53, 53, 26]; the anchor index of AnchorSet is type * P + p). */
inline std::size_t
headPosition (const AnchorSet& anchors, int ix, int iy, int iz)
{
  return (static_cast<std::size_t> (ix) * anchors.positions ().y () + iy) * anchors.positions ().z () + iz;
}

/** \brief Sampling of the RPN's training anchors. */
struct AnchorSampleOptions
{
  int anchors_per_image = 256;    ///< sampled anchors per image (fewer when there are not enough labelled ones)
  float positive_fraction = 0.5f; ///< at most this share positives (1:1), the rest negatives
  std::uint64_t seed = 0;         ///< the same seed gives the same sample
};

/** \brief Training targets of one RPN level in the layout of its heads, P = positions().prod () positions.
 *
 * For the a-th anchor type of the level (order of AnchorSet::typesOfLevel) at position p (\ref headPosition):
 * the heads give scores at channels a (background) and A + a (object) of score_l* [1, 2 A, ...] and offsets at
 * channels 6 a + k, k = (dx, dy, dz, log dw, log dd, log dh), of bbox_l* [1, 6 A, ...]. Here:
 * label[a * P + p] (1 object, 0 background), label_weight[a * P + p] (1 sampled, else 0),
 * bbox_target[(6 a + k) * P + p] (AnchorSet::encode of the anchor and its matched ground truth) and
 * bbox_weight[(6 a + k) * P + p] (1 for sampled positives, else 0; their targets elsewhere are 0). */
struct RpnLevelTargets
{
  int level = 0;
  int num_types = 0;
  std::size_t positions = 0;
  std::vector<float> label, label_weight, bbox_target, bbox_weight;
};

/** \brief Sampled targets of one image: both levels and the sampled anchor indices. */
struct RpnTargets
{
  RpnLevelTargets level[2];                       ///< level[0]: level 1, level[1]: level 2
  std::vector<std::int64_t> positives, negatives; ///< sampled anchor indices (AnchorSet layout), ascending
};

/** \brief Samples up to anchors_per_image anchors over both levels: min(positives, positive_fraction * n)
 * positives, the rest negatives (as many as there are), uniformly without replacement by a partial Fisher-Yates
 * shuffle on std::mt19937_64 (\a seed), and writes the targets of each level in its heads' layout.
 * \param gt the ground truths \a labels was computed with (upright frame) */
RpnTargets
sampleRpnTargets (const AnchorSet& anchors, const AnchorLabels& labels, const OrientedBox3DVector& gt, float room_yaw,
                  const AnchorSampleOptions& options = AnchorSampleOptions ());

/** \brief The same into \a out, reusing its arrays: when they already have this anchor set's sizes, only the
 * entries of the previous sample are cleared, so a trainer's per-image call does not zero the full arrays again. */
void
sampleRpnTargets (const AnchorSet& anchors, const AnchorLabels& labels, const OrientedBox3DVector& gt, float room_yaw,
                  const AnchorSampleOptions& options, RpnTargets& out);

} // namespace dss
} // namespace pcl
