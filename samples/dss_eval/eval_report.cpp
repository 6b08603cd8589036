/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "eval_report.h"

#include <pcl/dss/common/error.h>

#include "tool_support.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace pcl {
namespace dss {
namespace eval {

namespace {

std::string
thresholdText (float t)
{
  char buf[16];
  std::snprintf (buf, sizeof (buf), "%g", t);
  return buf;
}

/** A finite value as the double nearest its shortest float text (0.456, not 0.45600000023841858), or null. */
nlohmann::ordered_json
numberOrNull (float v)
{
  if (!std::isfinite (v))
    return nlohmann::ordered_json ();
  char buf[64];
  const auto r = std::to_chars (buf, buf + sizeof (buf), v);
  double d = 0.0;
  std::from_chars (buf, r.ptr, d);
  return d;
}

} // namespace

MethodSpec
parseMethodSpec (const std::string& arg)
{
  const std::size_t eq = arg.find ('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size ())
    throw InvalidInput ("--method " + arg + ": expected NAME=FOLDER");
  return {arg.substr (0, eq), arg.substr (eq + 1)};
}

GroundTruthSummary
summarizeGroundTruth (const BoxesPerImage& ground_truth)
{
  GroundTruthSummary s;
  for (const OrientedBox3DVector& frame : ground_truth)
    for (const OrientedBox3D& b : frame) {
      if (b.label >= 1 && b.label <= kNumClasses) {
        ++s.per_class[static_cast<std::size_t> (b.label)];
        ++s.total;
      } else {
        ++s.other;
        ++s.other_names[b.name.empty () ? "(unnamed)" : b.name];
      }
    }
  return s;
}

void
evaluateMethods (std::vector<MethodResult>& methods, const BoxesPerImage& ground_truth, int threads)
{
  const std::size_t nt = kIouThresholds.size (), per_method = nt * kNumClasses;
  for (MethodResult& m : methods) {
    m.ap.assign (nt, std::vector<APResult> (kNumClasses + 1));
    for (auto& row : m.ap) {
      row[0].label = 0;
      row[0].ap = std::numeric_limits<float>::quiet_NaN ();
    }
  }
  tools::parallelFor (methods.size () * per_method, threads, [&] (std::size_t job) {
    MethodResult& m = methods[job / per_method];
    const std::size_t t = (job % per_method) / kNumClasses;
    const int label = static_cast<int> (job % kNumClasses) + 1;
    m.ap[t][static_cast<std::size_t> (label)] = averagePrecision (m.detections, ground_truth, label, kIouThresholds[t]);
  });
}

std::vector<float>
apPerLabel (const MethodResult& m, std::size_t t)
{
  std::vector<float> v (kNumClasses + 1, std::numeric_limits<float>::quiet_NaN ());
  for (int l = 1; l <= kNumClasses; ++l)
    v[static_cast<std::size_t> (l)] = m.ap.at (t).at (static_cast<std::size_t> (l)).ap;
  return v;
}

std::string
formatReport (const std::string& input, std::size_t num_frames, const GroundTruthSummary& gt,
              const std::vector<MethodResult>& methods)
{
  std::ostringstream os;
  os << "Detection AP on " << num_frames << " frame(s) of " << input << ": " << gt.total
     << " ground-truth boxes of the 19 classes";
  if (gt.other > 0)
    os << " (" << gt.other << " of other classes not evaluated)";
  os << '\n';
  std::vector<std::string> names;
  for (const MethodResult& m : methods)
    names.push_back (m.spec.name);
  for (const ClassLayout& layout : classLayouts ())
    for (std::size_t t = 0; t < kIouThresholds.size (); ++t) {
      std::vector<std::vector<float>> rows;
      for (const MethodResult& m : methods)
        rows.push_back (apPerLabel (m, t));
      os << "\nAP at 3D IoU " << thresholdText (kIouThresholds[t]) << ", " << layout.title << '\n'
         << formatLayoutTable (layout, names, rows, "mAP");
    }
  os << "\nground truth per class:";
  for (int l = 1; l <= kNumClasses; ++l)
    if (gt.per_class[static_cast<std::size_t> (l)] > 0)
      os << ' ' << className (l) << ' ' << gt.per_class[static_cast<std::size_t> (l)];
  os << "\ndetections per method:";
  for (const MethodResult& m : methods) {
    os << ' ' << m.spec.name << ' ' << m.num_detections;
    if (!m.missing.empty ())
      os << " (" << m.missing.size () << " frame(s) without a file)";
  }
  os << '\n';
  return os.str ();
}

nlohmann::ordered_json
reportJson (const std::string& input, const std::vector<std::string>& frames, const GroundTruthSummary& gt,
            const std::vector<MethodResult>& methods)
{
  using ojson = nlohmann::ordered_json;
  ojson j;
  j["format"] = "pcl_dss.evaluation";
  j["version"] = 1;
  j["input"] = input;
  j["frames"] = frames;
  j["iou_thresholds"] = ojson::array ();
  for (float t : kIouThresholds)
    j["iou_thresholds"].push_back (numberOrNull (t));
  ojson layouts = ojson::object ();
  for (const ClassLayout& layout : classLayouts ()) {
    ojson names = ojson::array ();
    for (int l : layout.labels)
      names.push_back (className (l));
    layouts[layout.name] = names;
  }
  j["layouts"] = layouts;
  ojson g = ojson::object ();
  for (int l = 1; l <= kNumClasses; ++l)
    g[className (l)] = gt.per_class[static_cast<std::size_t> (l)];
  j["ground_truth"]
      = {{"boxes", gt.total}, {"per_class", g}, {"other_boxes", gt.other}, {"other_names", gt.other_names}};
  j["methods"] = ojson::array ();
  for (const MethodResult& m : methods) {
    ojson r;
    r["name"] = m.spec.name;
    r["folder"] = m.spec.folder;
    r["detections"] = m.num_detections;
    r["other_detections"] = m.other_detections;
    r["frames_without_file"] = m.missing;
    r["results"] = ojson::array ();
    for (std::size_t t = 0; t < kIouThresholds.size (); ++t) {
      ojson res;
      res["iou"] = numberOrNull (kIouThresholds[t]);
      const std::vector<float> ap = apPerLabel (m, t);
      ojson maps = ojson::object ();
      for (const ClassLayout& layout : classLayouts ())
        maps[layout.name] = numberOrNull (layoutMean (layout, ap));
      res["map"] = maps;
      ojson pc = ojson::object ();
      for (int l = 1; l <= kNumClasses; ++l) {
        const APResult& a = m.ap[t][static_cast<std::size_t> (l)];
        pc[className (l)] = {{"ap", numberOrNull (a.ap)}, {"num_gt", a.num_gt}, {"num_det", a.num_det}};
      }
      res["per_class"] = pc;
      r["results"].push_back (res);
    }
    j["methods"].push_back (r);
  }
  return j;
}

} // namespace eval
} // namespace dss
} // namespace pcl
