/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/detection_postprocess.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/nms.h>

#include <algorithm>
#include <cmath>

namespace pcl {
namespace dss {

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
