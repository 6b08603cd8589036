/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/class_size_stats.h>
#include <pcl/dss/common/error.h>

#include "json_reader.h"

#include <algorithm>
#include <charconv>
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

/** The shortest text that reads back as the same float (to_chars: no locale). */
std::string
floatText (float v)
{
  char buf[64];
  const auto r = std::to_chars (buf, buf + sizeof (buf), v);
  return std::string (buf, r.ptr);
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
  if (!(low_percentile >= 0.f && low_percentile <= high_percentile && high_percentile <= 100.f))
    DSS_THROW (InvalidInput, where, "percentiles must satisfy 0 <= low <= high <= 100");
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
  s.low_percentile_ = low_percentile;
  s.high_percentile_ = high_percentile;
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

std::string
ClassSizeStats::toJson () const
{
  auto list = [] (const float* v, int n) {
    std::string s = "[";
    for (int k = 0; k < n; ++k)
      s += (k ? ", " : "") + floatText (v[k]);
    return s + "]";
  };
  const float p[2] = {low_percentile_, high_percentile_};
  std::string s = "{\n  \"percentiles\": " + list (p, 2) + ",\n  \"features\": [";
  for (int k = 0; k < kNumSizeFeatures; ++k)
    s += std::string (k ? ", " : "") + "\"" + sizeFeatureNames ()[k] + "\"";
  s += "],\n  \"classes\": {";
  bool first = true;
  for (int c = 1; c <= kNumClasses; ++c) {
    const ClassSizeRange& r = ranges_[c];
    if (r.count == 0)
      continue;
    s += std::string (first ? "" : ",") + "\n    \"" + className (c) + "\": {\"count\": " + std::to_string (r.count)
         + ", \"low\": " + list (r.low.data (), kNumSizeFeatures)
         + ", \"high\": " + list (r.high.data (), kNumSizeFeatures) + "}";
    first = false;
  }
  return s + (first ? "}\n}\n" : "\n  }\n}\n");
}

ClassSizeStats
ClassSizeStats::fromJson (const std::string& text, const std::string& source)
{
  using detail::JsonValue;
  const JsonValue j = detail::parseJson (text, source);
  auto fail = [&source] (const std::string& field, const std::string& problem) {
    throw IOError (source, "class size stats: '" + field + "' " + problem);
  };
  auto member = [&] (const JsonValue& parent, const std::string& key, const std::string& field) {
    const JsonValue* v = parent.find (key);
    if (!v)
      fail (field, "missing");
    return v;
  };
  auto numbers = [&] (const JsonValue& parent, const std::string& key, const std::string& field, std::size_t n) {
    const JsonValue* a = member (parent, key, field);
    std::vector<float> out;
    if (a->type != JsonValue::Type::ARRAY || a->array.size () != n)
      fail (field, "must be an array of " + std::to_string (n) + " numbers");
    for (const JsonValue& v : a->array) {
      if (v.type != JsonValue::Type::NUMBER)
        fail (field, "must be an array of " + std::to_string (n) + " numbers");
      if (!(std::fabs (v.number) <= 3.0e38))
        fail (field, "holds a value that is not a finite float");
      out.push_back (static_cast<float> (v.number));
    }
    return out;
  };
  if (j.type != JsonValue::Type::OBJECT)
    fail ("(top level)", "must be an object");
  ClassSizeStats s;
  const std::vector<float> p = numbers (j, "percentiles", "percentiles", 2);
  if (!(p[0] >= 0.f && p[0] <= p[1] && p[1] <= 100.f))
    fail ("percentiles", "must satisfy 0 <= low <= high <= 100");
  s.low_percentile_ = p[0];
  s.high_percentile_ = p[1];
  const JsonValue* feats = member (j, "features", "features");
  bool same = feats->type == JsonValue::Type::ARRAY && feats->array.size () == kNumSizeFeatures;
  for (int k = 0; same && k < kNumSizeFeatures; ++k)
    same = feats->array[k].type == JsonValue::Type::STRING && feats->array[k].string == sizeFeatureNames ()[k];
  if (!same)
    fail ("features", "must list the size features of this version: long_side, short_side, height, "
                      "short_over_long, height_over_long");
  const JsonValue* classes = member (j, "classes", "classes");
  if (classes->type != JsonValue::Type::OBJECT)
    fail ("classes", "must be an object");
  for (const auto& kv : classes->object) {
    const std::string field = "classes." + kv.first;
    const int label = classLabel (kv.first);
    if (label == 0 || className (label) != kv.first)
      fail (field, "is not one of the 19 class names");
    const JsonValue& e = kv.second;
    if (e.type != JsonValue::Type::OBJECT)
      fail (field, "must be an object");
    const JsonValue* count = member (e, "count", field + ".count");
    if (count->type != JsonValue::Type::NUMBER || !count->integer || !(count->number >= 1.0)
        || count->number > 2147483647.0)
      fail (field + ".count", "must be an integer >= 1");
    ClassSizeRange r;
    r.count = static_cast<int> (count->number);
    const std::vector<float> lo = numbers (e, "low", field + ".low", kNumSizeFeatures);
    const std::vector<float> hi = numbers (e, "high", field + ".high", kNumSizeFeatures);
    std::copy (lo.begin (), lo.end (), r.low.begin ());
    std::copy (hi.begin (), hi.end (), r.high.begin ());
    if (!rangeIsValid (r))
      fail (field, "needs low <= high for every feature");
    s.ranges_[label] = r;
  }
  return s;
}

void
ClassSizeStats::save (const std::string& path) const
{
  atomicWriteString (path, toJson ());
}

ClassSizeStats
ClassSizeStats::load (const std::string& path)
{
  return fromJson (readFileToString (path), path);
}

} // namespace dss
} // namespace pcl
