/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/classes.h>

#include <array>
#include <string>

namespace pcl {
namespace dss {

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
 * percentiles over the ground-truth boxes of the training set. Stored with the model as JSON by pcl_dss_nets
 * (<pcl/dss/nets/class_size_stats_json.h>), since this library links Eigen only.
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

  /** \brief Sets the percentiles the ranges were taken at (what a stored model records); throws InvalidInput unless
   * 0 <= low <= high <= 100. */
  void
  setPercentiles (float low, float high);

private:
  std::array<ClassSizeRange, kNumClasses + 1> ranges_;
  float low_percentile_ = 1.f;
  float high_percentile_ = 99.f;
};

} // namespace dss
} // namespace pcl
