/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "dataset_json.h"

#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/synthetic/dataset_stats.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

namespace pcl {
namespace dss {
namespace dataset {

namespace {

using detail::ojson;
using detail::r6;
using detail::vec3;

DatasetStats::Summary
summarise (std::vector<double> v)
{
  DatasetStats::Summary s;
  s.n = static_cast<int> (v.size ());
  if (v.empty ())
    return s;
  std::sort (v.begin (), v.end ());
  double sum = 0;
  for (double x : v)
    sum += x;
  auto q = [&] (double f) { return v[static_cast<std::size_t> (std::floor (f * (v.size () - 1) + 0.5))]; };
  s.mean = sum / v.size ();
  s.min = v.front ();
  s.max = v.back ();
  s.p10 = q (0.1);
  s.median = q (0.5);
  s.p90 = q (0.9);
  return s;
}

/** footprint long side, short side, height */
Eigen::Vector3f
canonicalSize (const Eigen::Vector3f& s)
{
  return Eigen::Vector3f (std::max (s.x (), s.y ()), std::min (s.x (), s.y ()), s.z ());
}

std::string
fmt (const char* f, double a)
{
  char buf[64];
  std::snprintf (buf, sizeof (buf), f, a);
  return buf;
}

std::string
pct (double share)
{
  return share < 0 ? std::string ("  n/a") : fmt ("%4.1f%%", 100.0 * share);
}

std::string
sizeStr (const Eigen::Vector3f& s)
{
  char buf[64];
  std::snprintf (buf, sizeof (buf), "%.2f x %.2f x %.2f", s.x (), s.y (), s.z ());
  return buf;
}

std::string
summaryStr (const DatasetStats::Summary& s, bool percent)
{
  const double k = percent ? 100.0 : 1.0;
  const char* f = percent ? "%.1f%%" : "%.1f";
  return "mean " + fmt (f, k * s.mean) + ", min " + fmt (f, k * s.min) + ", p10 " + fmt (f, k * s.p10) + ", median "
         + fmt (f, k * s.median) + ", p90 " + fmt (f, k * s.p90) + ", max " + fmt (f, k * s.max);
}

} // namespace

// ---------------------------------------------------------------------------------------------------------------
float
bestAnchorIoU (const Eigen::Vector3f& size, int& type)
{
  static const std::vector<AnchorType> anchors = paperAnchorTypes ();
  const Eigen::Vector3f a = canonicalSize (size);
  float best = -1.f;
  type = -1;
  for (std::size_t t = 0; t < anchors.size (); ++t) {
    const Eigen::Vector3f b = canonicalSize (anchors[t].size);
    const float inter = std::min (a.x (), b.x ()) * std::min (a.y (), b.y ()) * std::min (a.z (), b.z ());
    const float iou = inter / (a.prod () + b.prod () - inter);
    if (iou > best) {
      best = iou;
      type = static_cast<int> (t);
    }
  }
  return best;
}

DatasetStats
computeStats (const std::vector<SceneRecord>& records)
{
  DatasetStats s;
  s.frames = static_cast<int> (records.size ());
  std::vector<double> per_frame, missing;
  std::map<std::string, int> types, sensors;
  std::array<std::vector<Eigen::Vector3f>, 20> sizes;
  std::array<std::vector<double>, 20> ious, points;
  std::array<std::array<int, 19>, 20> anchor_votes{};
  std::array<int, 20> occl{}, trunc{}, known{}, matched{};
  int all_occl = 0, all_trunc = 0, all_matched = 0;
  double all_iou = 0;
  int in_range = 0;
  for (const SceneRecord& r : records) {
    per_frame.push_back (static_cast<double> (r.objects.size ()));
    missing.push_back (r.missing_depth);
    in_range += r.objects.size () >= 5 && r.objects.size () <= 15;
    ++types[r.scene_type.empty () ? std::string ("(none)") : r.scene_type];
    ++sensors[r.sensor];
    for (const ObjectRecord& o : r.objects) {
      if (o.label < 1 || o.label > kNumClasses)
        continue;
      ++s.boxes;
      sizes[o.label].push_back (canonicalSize (o.size));
      int t = -1;
      const float iou = bestAnchorIoU (o.size, t);
      ious[o.label].push_back (iou);
      all_iou += iou;
      if (t >= 0)
        ++anchor_votes[o.label][t];
      if (iou >= 0.35f) {
        ++matched[o.label];
        ++all_matched;
      }
      if (o.occlusion >= 0.f) {
        ++known[o.label];
        ++s.known_visibility;
        occl[o.label] += o.occluded;
        trunc[o.label] += o.truncated;
        all_occl += o.occluded;
        all_trunc += o.truncated;
      }
      if (o.visible_points >= 0)
        points[o.label].push_back (o.visible_points);
    }
  }
  s.objects_per_frame = summarise (per_frame);
  s.missing_depth = summarise (missing);
  s.share_5_to_15 = s.frames ? static_cast<float> (in_range) / s.frames : 0.f;
  s.occluded = s.known_visibility ? static_cast<float> (all_occl) / s.known_visibility : -1.f;
  s.truncated = s.known_visibility ? static_cast<float> (all_trunc) / s.known_visibility : -1.f;
  s.anchor_match = s.boxes ? static_cast<float> (all_matched) / s.boxes : 0.f;
  s.mean_anchor_iou = s.boxes ? static_cast<float> (all_iou / s.boxes) : 0.f;
  for (int l = 1; l <= kNumClasses; ++l) {
    DatasetStats::ClassStats& c = s.classes[l];
    const auto& v = sizes[l];
    c.count = static_cast<int> (v.size ());
    if (v.empty ())
      continue;
    for (int a = 0; a < 3; ++a) {
      std::vector<double> x;
      for (const auto& e : v)
        x.push_back (e[a]);
      const DatasetStats::Summary sm = summarise (x);
      c.mean_size[a] = static_cast<float> (sm.mean);
      c.p10_size[a] = static_cast<float> (sm.p10);
      c.p90_size[a] = static_cast<float> (sm.p90);
    }
    c.best_anchor = static_cast<int> (std::max_element (anchor_votes[l].begin (), anchor_votes[l].end ())
                                      - anchor_votes[l].begin ());
    c.mean_anchor_iou = static_cast<float> (summarise (ious[l]).mean);
    c.anchor_match = static_cast<float> (matched[l]) / c.count;
    c.occluded = known[l] ? static_cast<float> (occl[l]) / known[l] : -1.f;
    c.truncated = known[l] ? static_cast<float> (trunc[l]) / known[l] : -1.f;
    c.median_points = points[l].empty () ? -1 : static_cast<int> (summarise (points[l]).median);
  }
  for (const auto& kv : types)
    s.scene_types.emplace_back (kv.first, kv.second);
  for (const auto& kv : sensors)
    s.sensors.emplace_back (kv.first, kv.second);
  return s;
}

std::string
formatStats (const DatasetStats& s, const std::string& title, const std::vector<SceneRecord>& real)
{
  static const std::vector<AnchorType> anchors = paperAnchorTypes ();
  std::ostringstream o;
  o << title << ": " << s.frames << " frames, " << s.boxes << " ground-truth boxes\n";
  o << "  labelled objects per frame: " << summaryStr (s.objects_per_frame, false)
    << "; frames with 5-15: " << pct (s.share_5_to_15) << "\n";
  o << "  occluded (occlusion > 0.25): " << pct (s.occluded)
    << "   truncated (truncation > 0.10): " << pct (s.truncated) << "   (" << s.known_visibility
    << " boxes with known visibility)\n";
  o << "  missing depth per frame: " << summaryStr (s.missing_depth, true) << "\n";
  if (!real.empty ()) {
    std::vector<SceneRecord> rr = real;
    const DatasetStats rs = computeStats (rr);
    o << "  real frames (" << real.size () << "): missing depth " << summaryStr (rs.missing_depth, true) << "\n";
    for (const SceneRecord& r : real)
      o << "    " << r.name << ": " << fmt ("%.1f%%", 100.0 * r.missing_depth) << " missing, " << r.objects.size ()
        << " boxes of the 19 classes\n";
  }
  o << "  scene types:";
  for (const auto& kv : s.scene_types)
    o << " " << kv.first << " " << kv.second;
  o << "\n  sensors:";
  for (const auto& kv : s.sensors)
    o << " " << kv.first << " " << kv.second;
  o << "\n  boxes whose best anchor (centred, aligned) reaches IoU 0.35: " << pct (s.anchor_match) << ", mean best IoU "
    << fmt ("%.2f", s.mean_anchor_iou) << "\n";
  o << "  class         count  share  size long x short x h, mean  [p10 .. p90]                  best anchor"
       "          IoU  >=.35  occl.  trunc.  pts\n";
  for (int l = 1; l <= kNumClasses; ++l) {
    const DatasetStats::ClassStats& c = s.classes[l];
    char line[512];
    if (c.count == 0) {
      std::snprintf (line, sizeof (line), "  %-12s %6d\n", className (l).c_str (), 0);
      o << line;
      continue;
    }
    const Eigen::Vector3f a = canonicalSize (anchors[c.best_anchor].size);
    std::snprintf (line, sizeof (line), "  %-12s %6d %5.1f%%  %-18s [%s .. %s]  #%-2d %-16s %.2f  %s  %s  %s  %d\n",
                   className (l).c_str (), c.count, 100.0 * c.count / std::max (1, s.boxes),
                   sizeStr (c.mean_size).c_str (), sizeStr (c.p10_size).c_str (), sizeStr (c.p90_size).c_str (),
                   c.best_anchor, sizeStr (a).c_str (), c.mean_anchor_iou, pct (c.anchor_match).c_str (),
                   pct (c.occluded).c_str (), pct (c.truncated).c_str (), c.median_points);
    o << line;
  }
  return o.str ();
}

std::string
statsJSON (const DatasetStats& s, const std::vector<SceneRecord>& real)
{
  auto summ = [] (const DatasetStats::Summary& m) {
    ojson j;
    j["n"] = m.n;
    j["mean"] = r6 (m.mean);
    j["min"] = r6 (m.min);
    j["p10"] = r6 (m.p10);
    j["median"] = r6 (m.median);
    j["p90"] = r6 (m.p90);
    j["max"] = r6 (m.max);
    return j;
  };
  ojson j;
  j["frames"] = s.frames;
  j["boxes"] = s.boxes;
  j["objects_per_frame"] = summ (s.objects_per_frame);
  j["share_5_to_15"] = r6 (s.share_5_to_15);
  j["occluded"] = r6 (s.occluded);
  j["truncated"] = r6 (s.truncated);
  j["missing_depth"] = summ (s.missing_depth);
  j["anchor_match_035"] = r6 (s.anchor_match);
  j["mean_best_anchor_iou"] = r6 (s.mean_anchor_iou);
  ojson cls = ojson::object ();
  for (int l = 1; l <= kNumClasses; ++l) {
    const DatasetStats::ClassStats& c = s.classes[l];
    ojson e;
    e["count"] = c.count;
    if (c.count > 0) {
      e["mean_size_long_short_h"] = vec3 (c.mean_size);
      e["p10_size"] = vec3 (c.p10_size);
      e["p90_size"] = vec3 (c.p90_size);
      e["best_anchor"] = c.best_anchor;
      e["mean_best_anchor_iou"] = r6 (c.mean_anchor_iou);
      e["anchor_match_035"] = r6 (c.anchor_match);
      e["occluded"] = r6 (c.occluded);
      e["truncated"] = r6 (c.truncated);
      e["median_visible_points"] = c.median_points;
    }
    cls[className (l)] = std::move (e);
  }
  j["classes"] = std::move (cls);
  ojson st = ojson::object (), se = ojson::object ();
  for (const auto& kv : s.scene_types)
    st[kv.first] = kv.second;
  for (const auto& kv : s.sensors)
    se[kv.first] = kv.second;
  j["scene_types"] = std::move (st);
  j["sensors"] = std::move (se);
  ojson rj = ojson::array ();
  for (const SceneRecord& r : real) {
    ojson e;
    e["frame"] = r.name;
    e["missing_depth"] = r6 (r.missing_depth);
    e["boxes"] = r.objects.size ();
    rj.push_back (std::move (e));
  }
  j["real_frames"] = std::move (rj);
  return j.dump (1) + "\n";
}

} // namespace dataset
} // namespace dss
} // namespace pcl
