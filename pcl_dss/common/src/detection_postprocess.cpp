/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/detection_postprocess.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/nms.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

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

/** Exact text of a float (9 significant digits round-trip). */
double
exactFloat (float v)
{
  char buf[32];
  std::snprintf (buf, sizeof (buf), "%.9g", v);
  return std::strtod (buf, nullptr);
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
  nlohmann::ordered_json j;
  j["percentiles"] = {exactFloat (low_percentile_), exactFloat (high_percentile_)};
  j["features"] = sizeFeatureNames ();
  nlohmann::ordered_json classes = nlohmann::ordered_json::object ();
  for (int c = 1; c <= kNumClasses; ++c) {
    const ClassSizeRange& r = ranges_[c];
    if (r.count == 0)
      continue;
    nlohmann::ordered_json e;
    e["count"] = r.count;
    for (const char* key : {"low", "high"}) {
      const auto& a = key[0] == 'l' ? r.low : r.high;
      nlohmann::ordered_json arr = nlohmann::ordered_json::array ();
      for (float v : a)
        arr.push_back (exactFloat (v));
      e[key] = arr;
    }
    classes[className (c)] = e;
  }
  j["classes"] = classes;
  return j.dump (2) + "\n";
}

ClassSizeStats
ClassSizeStats::fromJson (const std::string& text, const std::string& source)
{
  nlohmann::json j;
  try {
    j = nlohmann::json::parse (text);
  } catch (const nlohmann::json::exception& e) {
    throw IOError (source, std::string ("not valid JSON: ") + e.what ());
  }
  auto fail = [&source] (const std::string& field, const std::string& problem) {
    throw IOError (source, "class size stats: '" + field + "' " + problem);
  };
  auto numbers = [&] (const nlohmann::json& parent, const std::string& key, const std::string& field, std::size_t n) {
    if (!parent.contains (key))
      fail (field, "missing");
    const nlohmann::json& a = parent[key];
    if (!a.is_array () || a.size () != n)
      fail (field, "must be an array of " + std::to_string (n) + " numbers");
    std::vector<float> out;
    for (const auto& v : a) {
      if (!v.is_number ())
        fail (field, "must be an array of " + std::to_string (n) + " numbers");
      const double d = v.get<double> ();
      if (!std::isfinite (d) || std::fabs (d) > 3.0e38)
        fail (field, "holds a value that is not a finite float");
      out.push_back (static_cast<float> (d));
    }
    return out;
  };
  if (!j.is_object ())
    fail ("(top level)", "must be an object");
  ClassSizeStats s;
  const std::vector<float> p = numbers (j, "percentiles", "percentiles", 2);
  if (!(p[0] >= 0.f && p[0] <= p[1] && p[1] <= 100.f))
    fail ("percentiles", "must satisfy 0 <= low <= high <= 100");
  s.low_percentile_ = p[0];
  s.high_percentile_ = p[1];
  if (!j.contains ("features"))
    fail ("features", "missing");
  const nlohmann::json& feats = j["features"];
  bool same = feats.is_array () && feats.size () == static_cast<std::size_t> (kNumSizeFeatures);
  for (int k = 0; same && k < kNumSizeFeatures; ++k)
    same = feats[k].is_string () && feats[k].get<std::string> () == sizeFeatureNames ()[k];
  if (!same)
    fail ("features", "must list the size features of this version: long_side, short_side, height, "
                      "short_over_long, height_over_long");
  if (!j.contains ("classes") || !j["classes"].is_object ())
    fail ("classes", j.contains ("classes") ? "must be an object" : "missing");
  for (const auto& kv : j["classes"].items ()) {
    const std::string field = "classes." + kv.key ();
    const int label = classLabel (kv.key ());
    if (label == 0 || className (label) != kv.key ())
      fail (field, "is not one of the 19 class names");
    const nlohmann::json& e = kv.value ();
    if (!e.is_object ())
      fail (field, "must be an object");
    if (!e.contains ("count") || !e["count"].is_number_integer () || e["count"].get<long long> () < 1
        || e["count"].get<long long> () > 2147483647LL)
      fail (field + ".count", "must be an integer >= 1");
    ClassSizeRange r;
    r.count = e["count"].get<int> ();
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

BoxRegressionNormalization
BoxRegressionNormalization::identity ()
{
  BoxRegressionNormalization n;
  n.mean.assign (kNumOrnClasses * 6, 0.f);
  n.stddev.assign (kNumOrnClasses * 6, 1.f);
  return n;
}

void
BoxRegressionNormalization::check (const char* where) const
{
  const std::size_t need = kNumOrnClasses * 6;
  if (mean.size () != need || stddev.size () != need)
    DSS_THROW (InvalidInput, where,
               "box regression normalisation needs " + std::to_string (need) + " means and stddevs (got "
                   + std::to_string (mean.size ()) + " and " + std::to_string (stddev.size ()) + ")");
  for (std::size_t i = 0; i < need; ++i)
    if (!std::isfinite (mean[i]) || !std::isfinite (stddev[i]) || !(stddev[i] > 0.f))
      DSS_THROW (InvalidInput, where,
                 "box regression normalisation of class " + std::to_string (i / 6) + ", offset "
                     + std::to_string (i % 6) + ": mean must be finite and stddev finite and > 0");
}

Detections
postprocessDetections (const OrientedBox3DVector& proposals, const std::vector<float>& scores,
                       const std::vector<float>& offsets, const BoxRegressionNormalization& normalization,
                       const ClassSizeStats& sizes, const DetectionPostprocessOptions& options)
{
  static const char* where = "pcl::dss::postprocessDetections";
  const std::size_t n = proposals.size ();
  if (scores.size () != n * kNumOrnClasses)
    DSS_THROW (InvalidInput, where,
               std::to_string (n) + " proposals need " + std::to_string (n * kNumOrnClasses) + " scores (got "
                   + std::to_string (scores.size ()) + ")");
  if (options.box_regression && offsets.size () != n * kNumOrnClasses * 6)
    DSS_THROW (InvalidInput, where,
               std::to_string (n) + " proposals need " + std::to_string (n * kNumOrnClasses * 6) + " box offsets (got "
                   + std::to_string (offsets.size ()) + ")");
  if (!(options.nms_iou >= 0.f && options.nms_iou <= 1.f))
    DSS_THROW (InvalidInput, where, "nms_iou must lie in [0, 1]");
  if (!std::isfinite (options.size_penalty) || options.size_penalty < 0.f)
    DSS_THROW (InvalidInput, where, "size_penalty must be finite and >= 0");
  if (!(options.max_log_size > 0.f) || !std::isfinite (options.max_log_size))
    DSS_THROW (InvalidInput, where, "max_log_size must be finite and > 0");
  if (options.box_regression)
    normalization.check (where);

  OrientedBox3DVector candidates;
  std::vector<int> source;
  candidates.reserve (n * kNumClasses);
  source.reserve (n * kNumClasses);
  std::array<double, kNumOrnClasses> prob;
  for (std::size_t i = 0; i < n; ++i) {
    const OrientedBox3D& p = proposals[i];
    if (!p.isValid () || !(p.half_size.minCoeff () > 0.f))
      DSS_THROW (InvalidInput, where,
                 "proposal " + std::to_string (i) + ": not a valid box (finite, orthonormal, sizes > 0)");
    const float* s = scores.data () + i * kNumOrnClasses;
    double smax = -HUGE_VAL;
    for (int c = 0; c < kNumOrnClasses; ++c) {
      if (!std::isfinite (s[c]))
        DSS_THROW (InvalidInput, where,
                   "proposal " + std::to_string (i) + ", class " + std::to_string (c) + ": non-finite score");
      smax = std::max (smax, static_cast<double> (s[c]));
    }
    if (options.apply_softmax) {
      double sum = 0.0;
      for (int c = 0; c < kNumOrnClasses; ++c)
        sum += prob[c] = std::exp (static_cast<double> (s[c]) - smax);
      for (int c = 0; c < kNumOrnClasses; ++c)
        prob[c] /= sum;
    } else
      for (int c = 0; c < kNumOrnClasses; ++c)
        prob[c] = s[c];
    for (int c = 1; c <= kNumClasses; ++c) {
      OrientedBox3D b = p;
      if (options.box_regression) {
        Eigen::Matrix<float, 6, 1> d;
        for (int k = 0; k < 6; ++k) {
          const float o = offsets[(i * kNumOrnClasses + c) * 6 + k];
          if (!std::isfinite (o))
            DSS_THROW (InvalidInput, where,
                       "proposal " + std::to_string (i) + ", class " + std::to_string (c) + ", offset "
                           + std::to_string (k) + ": not finite");
          d[k] = o * normalization.stddev[6 * c + k] + normalization.mean[6 * c + k];
        }
        d.tail<3> () = d.tail<3> ().cwiseMax (-options.max_log_size).cwiseMin (options.max_log_size);
        b = AnchorSet::decode (p, d);
        if (!b.centroid.allFinite ())
          DSS_THROW (InvalidInput, where,
                     "proposal " + std::to_string (i) + ", class " + std::to_string (c)
                         + ": the decoded box is not finite");
      }
      b.label = c;
      b.name = className (c);
      b.score = static_cast<float> (prob[c]);
      if (options.size_pruning && !sizes.contains (b, c))
        b.score -= options.size_penalty;
      candidates.push_back (std::move (b));
      source.push_back (static_cast<int> (i));
    }
  }
  Detections out;
  for (int k : nms3dPerClass (candidates, options.nms_iou, options.max_per_class)) {
    out.boxes.push_back (candidates[k]);
    out.proposal.push_back (source[k]);
  }
  return out;
}

} // namespace dss
} // namespace pcl
