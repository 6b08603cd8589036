/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/class_size_stats_json.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

namespace {

using nlohmann::json;

constexpr int kMaxDepth = 64;

/** The double nearest the shortest text of \a v (0.456, not 0.45600000023841858): nlohmann writes it as that text,
 * and it reads back as \a v. */
double
floatAsShortestDouble (float v)
{
  char buf[64];
  const auto r = std::to_chars (buf, buf + sizeof (buf), v);
  double d = 0.0;
  std::from_chars (buf, r.ptr, d);
  return d;
}

/** \a d rounded to the nearest float, or NaN where that is no finite float. The largest float's shortest text
 * (3.4028235e+38) lies above it: values up to half a step beyond it round down to it, as parsing a float does. */
float
toFiniteFloat (double d)
{
  const double fmax = std::numeric_limits<float>::max ();
  const double limit = std::ldexp (2.0 - std::ldexp (1.0, -24), 127); // fmax + half its step
  if (!(std::fabs (d) < limit))
    return std::numeric_limits<float>::quiet_NaN ();
  if (std::fabs (d) > fmax)
    return static_cast<float> (std::copysign (fmax, d));
  return static_cast<float> (d);
}

nlohmann::ordered_json
numberList (const float* v, int n)
{
  nlohmann::ordered_json a = nlohmann::ordered_json::array ();
  for (int k = 0; k < n; ++k)
    a.push_back (floatAsShortestDouble (v[k]));
  return a;
}

/** A problem the parser callback finds (it knows no position, so the message names the member). */
struct StructureError
{
  std::string message;
};

/** Parses \a text with nlohmann, rejecting what it would accept silently: a member given twice (nlohmann keeps the
 * last) and nesting deeper than kMaxDepth. */
json
parseStrict (const std::string& text, const std::string& source)
{
  struct Level
  {
    bool object;
    std::string key; // the member being read (objects)
    std::set<std::string> keys;
  };
  std::vector<Level> levels;
  auto path = [&levels] () {
    std::string p;
    for (const Level& l : levels)
      if (l.object)
        p += (p.empty () ? "" : ".") + l.key;
    return p;
  };
  const json::parser_callback_t check = [&] (int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
    case json::parse_event_t::object_start:
    case json::parse_event_t::array_start:
      if (depth > kMaxDepth)
        throw StructureError{"nested more than " + std::to_string (kMaxDepth) + " deep"};
      levels.push_back (Level{event == json::parse_event_t::object_start, {}, {}});
      break;
    case json::parse_event_t::object_end:
    case json::parse_event_t::array_end:
      levels.pop_back ();
      break;
    case json::parse_event_t::key: {
      Level& l = levels.back ();
      l.key = parsed.get<std::string> ();
      if (!l.keys.insert (l.key).second)
        throw StructureError{"member \"" + path () + "\" given twice"};
      break;
    }
    case json::parse_event_t::value:
      break;
    }
    return true;
  };
  try {
    return json::parse (text, check);
  } catch (const StructureError& e) {
    throw IOError (source, "not valid JSON: " + e.message);
  } catch (const json::exception& e) {
    // "[json.exception.parse_error.101] parse error at line 1, column 5: ..." -> "line 1, column 5: ..."
    std::string m = e.what ();
    const std::size_t tag = m.find ("] ");
    if (tag != std::string::npos)
      m.erase (0, tag + 2);
    const std::string at = "parse error at ";
    if (m.rfind (at, 0) == 0)
      m.erase (0, at.size ());
    throw IOError (source, "not valid JSON: " + m);
  }
}

} // namespace

std::string
classSizeStatsToJSON (const ClassSizeStats& stats)
{
  nlohmann::ordered_json j;
  const float p[2] = {stats.lowPercentile (), stats.highPercentile ()};
  j["percentiles"] = numberList (p, 2);
  j["features"] = sizeFeatureNames ();
  j["classes"] = nlohmann::ordered_json::object ();
  for (int c = 1; c <= kNumClasses; ++c) {
    const ClassSizeRange& r = stats.range (c);
    if (r.count == 0)
      continue;
    nlohmann::ordered_json e;
    e["count"] = r.count;
    e["low"] = numberList (r.low.data (), kNumSizeFeatures);
    e["high"] = numberList (r.high.data (), kNumSizeFeatures);
    j["classes"][className (c)] = e;
  }
  return j.dump (2) + "\n";
}

ClassSizeStats
classSizeStatsFromJSON (const std::string& text, const std::string& source)
{
  const json j = parseStrict (text, source);
  auto fail = [&source] (const std::string& field, const std::string& problem) {
    throw IOError (source, "class size stats: '" + field + "' " + problem);
  };
  auto member = [&] (const json& parent, const char* key, const std::string& field) -> const json& {
    const auto it = parent.find (key);
    if (it == parent.end ())
      fail (field, "missing");
    return *it;
  };
  auto numbers = [&] (const json& parent, const char* key, const std::string& field, std::size_t n) {
    const json& a = member (parent, key, field);
    if (!a.is_array () || a.size () != n)
      fail (field, "must be an array of " + std::to_string (n) + " numbers");
    std::vector<float> out;
    for (const json& v : a) {
      if (!v.is_number ())
        fail (field, "must be an array of " + std::to_string (n) + " numbers");
      const float f = toFiniteFloat (v.get<double> ());
      if (!std::isfinite (f))
        fail (field, "holds a value that is not a finite float");
      out.push_back (f);
    }
    return out;
  };
  if (!j.is_object ())
    fail ("(top level)", "must be an object");
  ClassSizeStats s;
  const std::vector<float> p = numbers (j, "percentiles", "percentiles", 2);
  if (!(p[0] >= 0.f && p[0] <= p[1] && p[1] <= 100.f))
    fail ("percentiles", "must satisfy 0 <= low <= high <= 100");
  s.setPercentiles (p[0], p[1]);
  const json& feats = member (j, "features", "features");
  bool same = feats.is_array () && feats.size () == kNumSizeFeatures;
  for (int k = 0; same && k < kNumSizeFeatures; ++k)
    same = feats[k].is_string () && feats[k].get_ref<const std::string&> () == sizeFeatureNames ()[k];
  if (!same)
    fail ("features", "must list the size features of this version: long_side, short_side, height, "
                      "short_over_long, height_over_long");
  const json& classes = member (j, "classes", "classes");
  if (!classes.is_object ())
    fail ("classes", "must be an object");
  for (const auto& kv : classes.items ()) {
    const std::string field = "classes." + kv.key ();
    const int label = classLabel (kv.key ());
    if (label == 0 || className (label) != kv.key ())
      fail (field, "is not one of the 19 class names");
    const json& e = kv.value ();
    if (!e.is_object ())
      fail (field, "must be an object");
    // nlohmann reads a non-negative integer without fraction or exponent as unsigned
    const json& count = member (e, "count", field + ".count");
    if (!count.is_number_unsigned () || count.get<std::uint64_t> () < 1u || count.get<std::uint64_t> () > 2147483647u)
      fail (field + ".count", "must be an integer >= 1");
    ClassSizeRange r;
    r.count = static_cast<int> (count.get<std::uint64_t> ());
    const std::vector<float> lo = numbers (e, "low", field + ".low", kNumSizeFeatures);
    const std::vector<float> hi = numbers (e, "high", field + ".high", kNumSizeFeatures);
    std::copy (lo.begin (), lo.end (), r.low.begin ());
    std::copy (hi.begin (), hi.end (), r.high.begin ());
    for (int k = 0; k < kNumSizeFeatures; ++k)
      if (!(r.low[k] <= r.high[k]))
        fail (field, "needs low <= high for every feature");
    s.setRange (label, r);
  }
  return s;
}

void
saveClassSizeStats (const ClassSizeStats& stats, const std::string& path)
{
  atomicWriteString (path, classSizeStatsToJSON (stats));
}

ClassSizeStats
loadClassSizeStats (const std::string& path)
{
  return classSizeStatsFromJSON (readFileToString (path), path);
}

} // namespace dss
} // namespace pcl
