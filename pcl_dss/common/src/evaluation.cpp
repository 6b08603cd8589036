/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/common/iou.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>

namespace pcl {
namespace dss {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN ();

void
checkSameImageCount (const BoxesPerImage& a, const BoxesPerImage& b, const char* where)
{
  if (a.size () != b.size ())
    DSS_THROW (InvalidInput, where,
               "detections cover " + std::to_string (a.size ()) + " images but ground truth "
                   + std::to_string (b.size ()));
}

void
checkIouThreshold (float t, const char* where)
{
  if (!(t >= 0.f && t <= 1.f))
    DSS_THROW (InvalidInput, where, "IoU threshold must lie in [0, 1]");
}

/** VOC 2010+ "all points" AP: area under the monotone (right-to-left maximum) precision envelope. */
float
vocAP (const std::vector<float>& precision, const std::vector<float>& recall)
{
  const std::size_t n = precision.size ();
  std::vector<double> mrec (n + 2), mpre (n + 2);
  mrec[0] = 0.0;
  mpre[0] = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mrec[i + 1] = recall[i];
    mpre[i + 1] = precision[i];
  }
  mrec[n + 1] = 1.0;
  mpre[n + 1] = 0.0;
  for (std::size_t i = n + 1; i-- > 0;)
    mpre[i] = std::max (mpre[i], mpre[i + 1]);
  double ap = 0.0;
  for (std::size_t i = 1; i < n + 2; ++i)
    if (mrec[i] != mrec[i - 1])
      ap += (mrec[i] - mrec[i - 1]) * mpre[i];
  return static_cast<float> (ap);
}

} // namespace

APResult
averagePrecision (const BoxesPerImage& detections, const BoxesPerImage& ground_truth, int label, float iou_threshold)
{
  static const char* where = "pcl::dss::averagePrecision";
  checkSameImageCount (detections, ground_truth, where);
  checkIouThreshold (iou_threshold, where);
  APResult r;
  r.label = label;

  struct Det
  {
    float score;
    int image, index;
  };
  std::vector<Det> dets;
  std::vector<std::vector<int>> gt_of_image (ground_truth.size ());
  for (std::size_t im = 0; im < detections.size (); ++im) {
    for (std::size_t k = 0; k < detections[im].size (); ++k) {
      const OrientedBox3D& d = detections[im][k];
      if (d.label != label)
        continue;
      if (!std::isfinite (d.score))
        DSS_THROW (InvalidInput, where,
                   "image " + std::to_string (im) + ", detection " + std::to_string (k) + ": non-finite score");
      dets.push_back ({d.score, static_cast<int> (im), static_cast<int> (k)});
    }
    for (std::size_t k = 0; k < ground_truth[im].size (); ++k)
      if (ground_truth[im][k].label == label)
        gt_of_image[im].push_back (static_cast<int> (k));
    r.num_gt += static_cast<int> (gt_of_image[im].size ());
  }
  r.num_det = static_cast<int> (dets.size ());
  std::stable_sort (dets.begin (), dets.end (), [] (const Det& a, const Det& b) { return a.score > b.score; });

  std::vector<std::vector<char>> matched (ground_truth.size ());
  for (std::size_t im = 0; im < ground_truth.size (); ++im)
    matched[im].assign (gt_of_image[im].size (), 0);

  r.precision.reserve (dets.size ());
  r.recall.reserve (dets.size ());
  int tp = 0, fp = 0;
  for (const Det& d : dets) {
    const OrientedBox3D& db = detections[d.image][d.index];
    const std::vector<int>& gts = gt_of_image[d.image];
    // the best-overlapping ground truth of the image, taken or not (the VOC / SUN RGB-D toolbox rule): a detection
    // whose best match is already taken is a false positive even if another ground truth overlaps it enough
    float best = 0.f;
    int best_k = -1;
    for (std::size_t k = 0; k < gts.size (); ++k) {
      const float o = iou3d (db, ground_truth[d.image][gts[k]]);
      if (o > best) {
        best = o;
        best_k = static_cast<int> (k);
      }
    }
    if (best_k >= 0 && best >= iou_threshold && !matched[d.image][best_k]) {
      matched[d.image][best_k] = 1;
      ++tp;
    } else
      ++fp;
    r.precision.push_back (static_cast<float> (tp) / static_cast<float> (tp + fp));
    r.recall.push_back (r.num_gt > 0 ? static_cast<float> (tp) / static_cast<float> (r.num_gt) : kNaN);
  }
  r.ap = r.num_gt > 0 ? vocAP (r.precision, r.recall) : kNaN;
  return r;
}

std::vector<APResult>
evaluateDetections (const BoxesPerImage& detections, const BoxesPerImage& ground_truth, float iou_threshold)
{
  checkSameImageCount (detections, ground_truth, "pcl::dss::evaluateDetections");
  std::vector<APResult> out (kNumClasses + 1);
  out[0].label = 0;
  out[0].ap = kNaN;
  for (int l = 1; l <= kNumClasses; ++l)
    out[l] = averagePrecision (detections, ground_truth, l, iou_threshold);
  return out;
}

float
meanAP (const std::vector<APResult>& results)
{
  double s = 0.0;
  int n = 0;
  for (const APResult& r : results)
    if (r.label >= 1 && r.label <= kNumClasses && std::isfinite (r.ap)) {
      s += r.ap;
      ++n;
    }
  return n > 0 ? static_cast<float> (s / n) : kNaN;
}

ProposalStats
evaluateProposals (const BoxesPerImage& proposals, const BoxesPerImage& ground_truth, float iou_threshold,
                   int max_proposals, bool all_labels)
{
  static const char* where = "pcl::dss::evaluateProposals";
  checkSameImageCount (proposals, ground_truth, where);
  checkIouThreshold (iou_threshold, where);
  ProposalStats s;
  s.class_num_gt.assign (kNumClasses + 1, 0);
  std::vector<double> class_sum (kNumClasses + 1, 0.0);
  std::vector<int> class_hits (kNumClasses + 1, 0);
  double sum = 0.0, used_total = 0.0;
  int hits = 0;
  for (std::size_t im = 0; im < ground_truth.size (); ++im) {
    const std::size_t used
        = max_proposals < 0 ? proposals[im].size () : std::min<std::size_t> (proposals[im].size (), max_proposals);
    used_total += static_cast<double> (used);
    OrientedBox3DVector gts;
    for (std::size_t k = 0; k < ground_truth[im].size (); ++k) {
      const int l = ground_truth[im][k].label;
      if (l < 0 || l > kNumClasses)
        DSS_THROW (InvalidInput, where,
                   "image " + std::to_string (im) + ", ground truth " + std::to_string (k) + ": label "
                       + std::to_string (l) + " outside 0.." + std::to_string (kNumClasses));
      if (l != 0 || all_labels)
        gts.push_back (ground_truth[im][k]);
    }
    if (gts.empty ())
      continue;
    Eigen::MatrixXf m;
    if (used > 0)
      m = iou3dMatrix (gts, OrientedBox3DVector (proposals[im].begin (), proposals[im].begin () + used));
    for (std::size_t k = 0; k < gts.size (); ++k) {
      const float best = used > 0 ? m.row (k).maxCoeff () : 0.f;
      const int l = gts[k].label;
      s.best_iou.push_back (best);
      ++s.num_gt;
      ++s.class_num_gt[l];
      sum += best;
      class_sum[l] += best;
      if (best >= iou_threshold) {
        ++hits;
        ++class_hits[l];
      }
    }
  }
  s.mean_proposals = ground_truth.empty () ? 0.f : static_cast<float> (used_total / ground_truth.size ());
  s.recall = s.num_gt > 0 ? static_cast<float> (hits) / s.num_gt : kNaN;
  s.abo = s.num_gt > 0 ? static_cast<float> (sum / s.num_gt) : kNaN;
  s.class_recall.assign (kNumClasses + 1, kNaN);
  s.class_abo.assign (kNumClasses + 1, kNaN);
  for (int l = 0; l <= kNumClasses; ++l)
    if (s.class_num_gt[l] > 0) {
      s.class_recall[l] = static_cast<float> (class_hits[l]) / s.class_num_gt[l];
      s.class_abo[l] = static_cast<float> (class_sum[l] / s.class_num_gt[l]);
    }
  return s;
}

std::vector<float>
recallCurve (const std::vector<float>& best_iou, const std::vector<float>& thresholds)
{
  std::vector<float> sorted (best_iou);
  for (float v : sorted)
    if (std::isnan (v))
      DSS_THROW (InvalidInput, "pcl::dss::recallCurve", "best IoU value is NaN");
  std::sort (sorted.begin (), sorted.end ());
  std::vector<float> out;
  out.reserve (thresholds.size ());
  for (float t : thresholds) {
    if (sorted.empty () || std::isnan (t)) {
      out.push_back (kNaN);
      continue;
    }
    // share of values >= t
    const auto it = std::lower_bound (sorted.begin (), sorted.end (), t);
    out.push_back (static_cast<float> (sorted.end () - it) / static_cast<float> (sorted.size ()));
  }
  return out;
}

std::string
formatClassTable (const std::vector<std::string>& row_names, const std::vector<std::vector<float>>& values,
                  const std::string& last_column)
{
  static const char* where = "pcl::dss::formatClassTable";
  if (row_names.size () != values.size ())
    DSS_THROW (InvalidInput, where,
               std::to_string (row_names.size ()) + " row names for " + std::to_string (values.size ()) + " rows");
  std::size_t name_w = 6;
  for (const std::string& n : row_names)
    name_w = std::max (name_w, n.size ());
  std::vector<std::string> heads (classNames ().begin () + 1, classNames ().end ());
  heads.push_back (last_column);
  std::vector<std::size_t> w (heads.size ());
  for (std::size_t c = 0; c < heads.size (); ++c)
    w[c] = std::max<std::size_t> (5, heads[c].size ());

  std::ostringstream os;
  auto pad = [&os] (const std::string& s, std::size_t width, bool right) {
    if (!right)
      os << s;
    for (std::size_t i = s.size (); i < width; ++i)
      os << ' ';
    if (right)
      os << s;
  };
  pad ("method", name_w, false);
  for (std::size_t c = 0; c < heads.size (); ++c) {
    os << ' ';
    pad (heads[c], w[c], true);
  }
  os << '\n';
  for (std::size_t r = 0; r < values.size (); ++r) {
    const std::vector<float>& v = values[r];
    if (v.size () != static_cast<std::size_t> (kNumClasses) && v.size () != static_cast<std::size_t> (kNumClasses + 1))
      DSS_THROW (InvalidInput, where,
                 "row " + std::to_string (r) + " has " + std::to_string (v.size ()) + " values (need "
                     + std::to_string (kNumClasses) + ", or " + std::to_string (kNumClasses + 1)
                     + " with the last column)");
    std::vector<float> cells (v.begin (), v.begin () + kNumClasses);
    if (v.size () == static_cast<std::size_t> (kNumClasses + 1))
      cells.push_back (v[kNumClasses]);
    else { // last column = mean of the finite class values
      double s = 0.0;
      int n = 0;
      for (float x : cells)
        if (std::isfinite (x)) {
          s += x;
          ++n;
        }
      cells.push_back (n > 0 ? static_cast<float> (s / n) : kNaN);
    }
    pad (row_names[r], name_w, false);
    for (std::size_t c = 0; c < cells.size (); ++c) {
      os << ' ';
      if (std::isfinite (cells[c])) {
        char buf[32];
        std::snprintf (buf, sizeof (buf), "%.1f", 100.0 * cells[c]);
        pad (buf, w[c], true);
      } else
        pad ("-", w[c], true);
    }
    os << '\n';
  }
  return os.str ();
}

} // namespace dss
} // namespace pcl
