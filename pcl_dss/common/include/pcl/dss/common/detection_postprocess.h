/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/class_size_stats.h>
#include <pcl/dss/common/classes.h>

#include <vector>

namespace pcl {
namespace dss {

/** \brief Outputs of the object recognition network per proposal: background and the 19 classes. */
constexpr int kNumOrnClasses = kNumClasses + 1;

/** \brief Per-class normalisation of the box regression targets: the network predicts
 * (target - mean) / stddev for each class, target as AnchorSet::encode (proposal, ground truth). */
struct BoxRegressionNormalization
{
  std::vector<float> mean;   ///< kNumOrnClasses x 6, class-major (mean[6 c + k])
  std::vector<float> stddev; ///< kNumOrnClasses x 6, every value finite and > 0

  /** \brief mean 0, stddev 1 for every class (targets used as they are). */
  static BoxRegressionNormalization
  identity ();

  /** \brief Throws InvalidInput naming \a where for wrong sizes, non-finite values or a stddev <= 0. */
  void
  check (const char* where) const;
};

/** \brief Options of the detection post-processing (defaults: DESIGN.md). */
struct DetectionPostprocessOptions
{
  bool apply_softmax = true;  ///< scores are the network's logits (true) or probabilities already (false)
  bool box_regression = true; ///< false: each detection keeps its proposal's box (the paper's ablation)
  bool size_pruning = true;   ///< lower the score of boxes outside their class's size range
  float size_penalty = 2.f;   ///< subtracted from the score of a pruned box
  float nms_iou = 0.1f;       ///< per-class 3D NMS threshold
  int max_per_class = 300;    ///< boxes kept per class after NMS (< 0: all)
  float max_log_size = 4.f;   ///< de-normalised log size offsets are clamped to [-max, max]
};

/** \brief Detections of one image, best first. */
struct Detections
{
  OrientedBox3DVector boxes; ///< label 1..19, name, score (probability, minus the penalty where pruned)
  std::vector<int> proposal; ///< the proposal each box came from
};

/** \brief Turns the recognition network's outputs for \a proposals into detections.
 *
 * For every proposal i and class c in 1..19: score = softmax (scores[i])[c] (or scores[i * 20 + c] as given);
 * box = AnchorSet::decode (proposals[i], offsets[(i * 20 + c) * 6 + k] * stddev[6 c + k] + mean[6 c + k]) with
 * the log size offsets clamped; the score loses \a size_penalty when the box lies outside the class's range of
 * \a sizes. Then 3D NMS per class at \a nms_iou keeps at most \a max_per_class boxes a class.
 * \param scores proposals.size () x 20 logits (or probabilities), class 0 background
 * \param offsets proposals.size () x 20 x 6 normalised box offsets (class 0 unused)
 * Throws InvalidInput for arrays of the wrong size, a non-finite score or offset (naming the proposal and class),
 * an invalid proposal box, bad normalisation or options. */
Detections
postprocessDetections (const OrientedBox3DVector& proposals, const std::vector<float>& scores,
                       const std::vector<float>& offsets, const BoxRegressionNormalization& normalization,
                       const ClassSizeStats& sizes,
                       const DetectionPostprocessOptions& options = DetectionPostprocessOptions ());

} // namespace dss
} // namespace pcl
