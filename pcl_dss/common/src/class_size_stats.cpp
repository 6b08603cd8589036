/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/class_size_stats.h>
#include <pcl/dss/common/error.h>

#include <algorithm>
#include <cmath>

namespace pcl {
namespace dss {

namespace {

void
checkLabel (int label, const char* where)
{
  if (label < 1 || label > kNumClasses)
    DSS_THROW (InvalidInput, where, "label " + std::to_string (label) + " outside 1.." + std::to_string (kNumClasses));
}

/** Percentile \a p (0..100) of sorted values, interpolated linearly at position p / 100 * (n - 1). */
float
percentileOfSorted (const std::vector<float>& v, float p)
{
  const double pos = static_cast<double> (p) / 100.0 * static_cast<double> (v.size () - 1);
  const std::size_t i = static_cast<std::size_t> (std::floor (pos));
  if (i + 1 >= v.size ())
    return v.back ();
  const double f = pos - static_cast<double> (i);
  return static_cast<float> (v[i] + f * (static_cast<double> (v[i + 1]) - v[i]));
}

void
checkPercentiles (float low, float high, const char* where)
{
  if (!(low >= 0.f && low <= high && high <= 100.f))
    DSS_THROW (InvalidInput, where, "percentiles must satisfy 0 <= low <= high <= 100");
}

bool
rangeIsValid (const ClassSizeRange& r)
{
  if (r.count < 0)
    return false;
  for (int f = 0; f < kNumSizeFeatures; ++f)
    if (!std::isfinite (r.low[f]) || !std::isfinite (r.high[f]) || r.low[f] > r.high[f])
      return false;
  return true;
}

} // namespace

const std::array<std::string, kNumSizeFeatures>&
sizeFeatureNames ()
{
  static const std::array<std::string, kNumSizeFeatures> names
      = {"long_side", "short_side", "height", "short_over_long", "height_over_long"};
  return names;
}

std::array<float, kNumSizeFeatures>
boxSizeFeatures (const OrientedBox3D& box)
{
  const Eigen::Vector3f s = box.size ();
  const float l = std::max (s.x (), s.y ()), w = std::min (s.x (), s.y ()), h = s.z ();
  return {l, w, h, w / l, h / l};
}

ClassSizeStats::ClassSizeStats () = default;

ClassSizeStats
ClassSizeStats::fromBoxes (const OrientedBox3DVector& boxes, float low_percentile, float high_percentile)
{
  static const char* where = "pcl::dss::ClassSizeStats::fromBoxes";
  checkPercentiles (low_percentile, high_percentile, where);
  std::array<std::array<std::vector<float>, kNumSizeFeatures>, kNumClasses + 1> values;
  for (std::size_t i = 0; i < boxes.size (); ++i) {
    const OrientedBox3D& b = boxes[i];
    if (b.label < 0 || b.label > kNumClasses)
      DSS_THROW (InvalidInput, where,
                 "box " + std::to_string (i) + ": label " + std::to_string (b.label) + " outside 0.."
                     + std::to_string (kNumClasses));
    if (b.label == 0)
      continue;
    if (!b.half_size.allFinite () || !(b.half_size.minCoeff () > 0.f))
      DSS_THROW (InvalidInput, where, "box " + std::to_string (i) + ": sizes must be finite and > 0");
    const auto f = boxSizeFeatures (b);
    for (int k = 0; k < kNumSizeFeatures; ++k)
      values[b.label][k].push_back (f[k]);
  }
  ClassSizeStats s;
  s.setPercentiles (low_percentile, high_percentile);
  for (int c = 1; c <= kNumClasses; ++c) {
    ClassSizeRange& r = s.ranges_[c];
    r.count = static_cast<int> (values[c][0].size ());
    if (r.count == 0)
      continue;
    for (int k = 0; k < kNumSizeFeatures; ++k) {
      std::vector<float>& v = values[c][k];
      std::sort (v.begin (), v.end ());
      r.low[k] = percentileOfSorted (v, low_percentile);
      r.high[k] = percentileOfSorted (v, high_percentile);
    }
  }
  return s;
}

const ClassSizeRange&
ClassSizeStats::range (int label) const
{
  checkLabel (label, "pcl::dss::ClassSizeStats::range");
  return ranges_[label];
}

void
ClassSizeStats::setRange (int label, const ClassSizeRange& range)
{
  static const char* where = "pcl::dss::ClassSizeStats::setRange";
  checkLabel (label, where);
  if (!rangeIsValid (range))
    DSS_THROW (InvalidInput, where, className (label) + ": count must be >= 0 and bounds finite with low <= high");
  ranges_[label] = range;
}

bool
ClassSizeStats::contains (const OrientedBox3D& box, int label) const
{
  if (label == 0)
    return true;
  const ClassSizeRange& r = range (label);
  if (r.count == 0)
    return true;
  const auto f = boxSizeFeatures (box);
  for (int k = 0; k < kNumSizeFeatures; ++k)
    if (!(f[k] >= r.low[k] && f[k] <= r.high[k]))
      return false;
  return true;
}

void
ClassSizeStats::setPercentiles (float low, float high)
{
  checkPercentiles (low, high, "pcl::dss::ClassSizeStats::setPercentiles");
  low_percentile_ = low;
  high_percentile_ = high;
}

} // namespace dss
} // namespace pcl
