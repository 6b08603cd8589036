/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/classes.h>

#include <array>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Outputs of the object recognition network per proposal: background and the 19 classes. */
constexpr int kNumOrnClasses = kNumClasses + 1;

/** \brief Number of size features of a box (see \ref boxSizeFeatures). */
constexpr int kNumSizeFeatures = 5;

/** \brief Names of the size features, in the order of \ref boxSizeFeatures. */
const std::array<std::string, kNumSizeFeatures>&
sizeFeatureNames ();

/** \brief Size and aspect ratios of a box, independent of which horizontal axis comes first: the longer horizontal
 * full size l, the shorter one s, the height h (m), then the aspect ratios s / l and h / l. */
std::array<float, kNumSizeFeatures>
boxSizeFeatures (const OrientedBox3D& box);

/** \brief The range of the size features of one class: low and high percentile of the training boxes. */
struct ClassSizeRange
{
  int count = 0; ///< training boxes of the class; 0: no range (every box of the class passes)
  std::array<float, kNumSizeFeatures> low{};
  std::array<float, kNumSizeFeatures> high{};
};

/** \brief Per-class ranges of box size and aspect ratios (the paper's size pruning, DESIGN.md): the 1st and 99th
 * percentiles over the ground-truth boxes of the training set, stored with the model as JSON.
 *
 * Percentiles interpolate linearly between the sorted values (position p / 100 * (n - 1), numpy's default). A box
 * passes when every feature lies in [low, high] (bounds included); a class without training boxes passes every box.
 */
class ClassSizeStats
{
public:
  /** \brief No ranges: every box passes. */
  ClassSizeStats ();

  /** \brief The ranges of labels 1..19 over \a boxes (boxes of label 0, "other", are left out).
   * Throws InvalidInput for a label outside 0..19, a box whose sizes are not finite and > 0, or percentiles outside
   * 0 <= low <= high <= 100. */
  static ClassSizeStats
  fromBoxes (const OrientedBox3DVector& boxes, float low_percentile = 1.f, float high_percentile = 99.f);

  /** \brief Range of \a label (1..19; throws InvalidInput otherwise). */
  const ClassSizeRange&
  range (int label) const;

  /** \brief Replaces the range of \a label (1..19); throws InvalidInput for a bad label, a negative count, or
   * bounds that are not finite with low <= high. */
  void
  setRange (int label, const ClassSizeRange& range);

  /** \brief True if \a box lies in the range of the class \a label (label 0 or a class without range: true). */
  bool
  contains (const OrientedBox3D& box, int label) const;

  float
  lowPercentile () const
  {
    return low_percentile_;
  }
  float
  highPercentile () const
  {
    return high_percentile_;
  }

  /** \brief JSON text: {"percentiles": [low, high], "features": [...], "classes": {name: {"count", "low",
   * "high"}}}; classes without boxes are left out. */
  std::string
  toJson () const;

  /** \brief Parses the text of \ref toJson. \a source names the text in errors. Throws IOError
   * "source: problem" naming the field for malformed JSON, a missing or mistyped field, an unknown class, wrong
   * array lengths or bounds that are not finite with low <= high. */
  static ClassSizeStats
  fromJson (const std::string& text, const std::string& source = "<json>");

  /** \brief Writes \ref toJson to \a path atomically. */
  void
  save (const std::string& path) const;

  /** \brief Reads a file written by \ref save (errors as \ref fromJson, naming \a path). */
  static ClassSizeStats
  load (const std::string& path);

private:
  std::array<ClassSizeRange, kNumClasses + 1> ranges_;
  float low_percentile_ = 1.f;
  float high_percentile_ = 99.f;
};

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
