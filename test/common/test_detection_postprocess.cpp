/*
 * pcl_dss: tests of pcl/dss/common/detection_postprocess.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/detection_postprocess.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>

#include "common_test_utils.h"
#include "dss_test_utils.h"
#include "postprocess_test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>

using namespace pcl::dss;

namespace {

constexpr int C = kNumOrnClasses;

/** The whole post-processing by its definition: softmax in long double, the decoded box from yaw / cos / sin,
 * the penalty, then the O(n^2) greedy NMS per class with iou3d and the cap. */
struct RefDet
{
  int label, proposal;
  float score;
  OrientedBox3D box;
};

std::vector<RefDet>
referencePostprocess (const OrientedBox3DVector& props, const std::vector<float>& scores,
                      const std::vector<float>& offsets, const BoxRegressionNormalization& norm,
                      const ClassSizeStats& sizes, const DetectionPostprocessOptions& o)
{
  std::vector<RefDet> all;
  for (std::size_t i = 0; i < props.size (); ++i) {
    long double m = -1e300L, z = 0.0L;
    for (int c = 0; c < C; ++c)
      m = std::max<long double> (m, scores[i * C + c]);
    for (int c = 0; c < C; ++c)
      z += std::exp (static_cast<long double> (scores[i * C + c]) - m);
    const OrientedBox3D& p = props[i];
    const float yaw = p.yaw (), cy = std::cos (yaw), sy = std::sin (yaw);
    for (int c = 1; c < C; ++c) {
      float t[6];
      for (int k = 0; k < 6; ++k)
        t[k] = offsets[(i * C + c) * 6 + k] * norm.stddev[6 * c + k] + norm.mean[6 * c + k];
      // local offsets scaled by the half sizes, rotated by the yaw into the upright frame
      const float lx = t[0] * p.half_size.x (), ly = t[1] * p.half_size.y (), lz = t[2] * p.half_size.z ();
      Eigen::Vector3f centre = p.centroid + Eigen::Vector3f (cy * lx - sy * ly, sy * lx + cy * ly, lz);
      Eigen::Vector3f half;
      for (int k = 0; k < 3; ++k)
        half[k] = p.half_size[k] * std::exp (std::min (o.max_log_size, std::max (-o.max_log_size, t[3 + k])));
      RefDet d;
      d.label = c;
      d.proposal = static_cast<int> (i);
      d.box = OrientedBox3D::fromYaw (centre, yaw, half, c);
      d.score = static_cast<float> (std::exp (static_cast<long double> (scores[i * C + c]) - m) / z);
      const ClassSizeRange& r = sizes.range (c);
      const auto f = test::referenceFeatures (d.box);
      bool inside = true;
      for (int k = 0; k < 5; ++k)
        inside = inside && (r.count == 0 || (f[k] >= r.low[k] && f[k] <= r.high[k]));
      if (!inside)
        d.score -= o.size_penalty;
      d.box.score = d.score;
      all.push_back (d);
    }
  }
  std::vector<RefDet> keep;
  for (int c = 1; c < C; ++c) {
    std::vector<RefDet> cls;
    for (const RefDet& d : all)
      if (d.label == c)
        cls.push_back (d);
    std::stable_sort (cls.begin (), cls.end (), [] (const RefDet& a, const RefDet& b) { return a.score > b.score; });
    int kept = 0;
    std::vector<RefDet> mine;
    for (const RefDet& d : cls) {
      if (kept == o.max_per_class)
        break;
      bool ok = true;
      for (const RefDet& k : mine)
        ok = ok && !(iou3d (k.box, d.box) > o.nms_iou);
      if (ok) {
        mine.push_back (d);
        ++kept;
      }
    }
    keep.insert (keep.end (), mine.begin (), mine.end ());
  }
  return keep;
}

struct RandomOutputs
{
  OrientedBox3DVector proposals;
  std::vector<float> scores, offsets;
};

RandomOutputs
randomOutputs (std::mt19937& rng, int n)
{
  RandomOutputs r;
  std::normal_distribution<float> g (0.f, 1.f);
  for (int i = 0; i < n; ++i)
    r.proposals.push_back (test::randomBox (rng, 1.5f, 0.5f, 0.1f, 0.8f));
  for (int i = 0; i < n * C; ++i)
    r.scores.push_back (3.f * g (rng));
  for (int i = 0; i < n * C * 6; ++i)
    r.offsets.push_back (0.5f * g (rng));
  return r;
}

BoxRegressionNormalization
randomNormalization (std::mt19937& rng)
{
  std::uniform_real_distribution<float> um (-0.1f, 0.1f), us (0.05f, 0.5f);
  BoxRegressionNormalization n;
  for (int i = 0; i < C * 6; ++i) {
    n.mean.push_back (um (rng));
    n.stddev.push_back (us (rng));
  }
  return n;
}

} // namespace

TEST (PostprocessDetections, MatchesBruteForceReference)
{
  int pruned = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng (seed);
    const int n = 20 + 15 * static_cast<int> (seed);
    const RandomOutputs r = randomOutputs (rng, n);
    const BoxRegressionNormalization norm = randomNormalization (rng);
    const ClassSizeStats sizes = ClassSizeStats::fromBoxes (test::trainingBoxes (rng, 30), 5.f, 95.f);
    DetectionPostprocessOptions o;
    o.nms_iou = seed % 2 ? 0.1f : 0.3f;
    o.max_per_class = seed == 3 ? 7 : 300;
    const Detections d = postprocessDetections (r.proposals, r.scores, r.offsets, norm, sizes, o);
    std::vector<RefDet> ref = referencePostprocess (r.proposals, r.scores, r.offsets, norm, sizes, o);
    ASSERT_EQ (d.boxes.size (), ref.size ()) << "seed " << seed;
    ASSERT_EQ (d.proposal.size (), ref.size ());
    for (std::size_t k = 0; k + 1 < d.boxes.size (); ++k)
      EXPECT_GE (d.boxes[k].score, d.boxes[k + 1].score);
    // same set of (label, proposal), same boxes and scores
    for (const RefDet& e : ref) {
      pruned += e.score < 0.f ? 1 : 0;
      auto it = std::find_if (d.boxes.begin (), d.boxes.end (), [&] (const OrientedBox3D& b) {
        return b.label == e.label && d.proposal[&b - d.boxes.data ()] == e.proposal;
      });
      ASSERT_NE (it, d.boxes.end ()) << "seed " << seed << " label " << e.label << " proposal " << e.proposal;
      EXPECT_NEAR (it->score, e.score, 1e-5f);
      EXPECT_LT ((it->centroid - e.box.centroid).norm (), 1e-4f);
      EXPECT_LT ((it->half_size - e.box.half_size).norm (), 1e-4f);
      EXPECT_NEAR (iou3d (*it, e.box), 1.f, 1e-4f);
      EXPECT_EQ (it->name, className (e.label));
    }
    for (int c = 1; c <= kNumClasses; ++c)
      EXPECT_LE (
          std::count_if (d.boxes.begin (), d.boxes.end (), [c] (const OrientedBox3D& b) { return b.label == c; }),
          o.max_per_class);
  }
}

TEST (PostprocessDetections, SoftmaxPruningAndAblations)
{
  // one proposal, logits with class 5 the largest: probabilities as the softmax, the penalty applied exactly
  OrientedBox3DVector props (
      1, OrientedBox3D::fromYaw (Eigen::Vector3f (0, 2, 0), 0.3f, Eigen::Vector3f (0.3f, 0.25f, 0.4f)));
  std::vector<float> logits (C, 0.f);
  logits[5] = 2.f;
  logits[0] = 1.f;
  std::vector<float> offsets (C * 6, 0.f);
  offsets[5 * 6 + 0] = 1.f; // half a proposal width to the side in the box's axes (stddev 0.5)
  BoxRegressionNormalization norm = BoxRegressionNormalization::identity ();
  norm.stddev[5 * 6 + 0] = 0.5f;
  const double z = std::exp (2.0) + std::exp (1.0) + 18.0;
  DetectionPostprocessOptions o;
  const Detections d = postprocessDetections (props, logits, offsets, norm, ClassSizeStats (), o);
  ASSERT_EQ (d.boxes.size (), 19u);
  EXPECT_EQ (d.boxes[0].label, 5);
  EXPECT_NEAR (d.boxes[0].score, std::exp (2.0) / z, 1e-6);
  EXPECT_NEAR (d.boxes[1].score, 1.0 / z, 1e-6);
  const Eigen::Vector3f moved = props[0].centroid + 0.5f * 0.3f * Eigen::Vector3f (std::cos (0.3f), std::sin (0.3f), 0);
  EXPECT_LT ((d.boxes[0].centroid - moved).norm (), 1e-6f);
  // probabilities given as they are
  o.apply_softmax = false;
  std::vector<float> probs (C, 0.01f);
  probs[5] = 0.7f;
  EXPECT_FLOAT_EQ (postprocessDetections (props, probs, offsets, norm, ClassSizeStats (), o).boxes[0].score, 0.7f);
  // no box regression: the proposal's box, no offsets needed
  o.box_regression = false;
  const Detections nd = postprocessDetections (props, probs, {}, norm, ClassSizeStats (), o);
  EXPECT_LT ((nd.boxes[0].centroid - props[0].centroid).norm (), 1e-7f);
  // size pruning: a range that excludes the box costs exactly the penalty; switched off, nothing
  ClassSizeStats sizes;
  ClassSizeRange r;
  r.count = 10;
  r.low.fill (0.f);
  r.high.fill (0.1f);
  sizes.setRange (5, r);
  EXPECT_FLOAT_EQ (postprocessDetections (props, probs, {}, norm, sizes, o).boxes.back ().score, 0.7f - 2.f);
  o.size_penalty = 0.5f;
  const Detections pd = postprocessDetections (props, probs, {}, norm, sizes, o);
  EXPECT_EQ (pd.boxes[0].label, 5);
  EXPECT_FLOAT_EQ (pd.boxes[0].score, 0.2f);
  o.size_pruning = false;
  EXPECT_FLOAT_EQ (postprocessDetections (props, probs, {}, norm, sizes, o).boxes[0].score, 0.7f);
}

TEST (PostprocessDetections, NmsAndCapPerClass)
{
  // 400 identical-class proposals far apart: the cap keeps the best 300 of each class; two copies of one box:
  // NMS keeps one per class
  OrientedBox3DVector props;
  for (int i = 0; i < 400; ++i)
    props.push_back (OrientedBox3D::fromYaw (Eigen::Vector3f (static_cast<float> (i), 0, 0), 0.f,
                                             Eigen::Vector3f (0.2f, 0.2f, 0.2f)));
  std::vector<float> logits (props.size () * C, 0.f);
  for (int i = 0; i < 400; ++i)
    logits[i * C + 1] = 1.f + 0.001f * i;
  const Detections d = postprocessDetections (props, logits, std::vector<float> (props.size () * C * 6, 0.f),
                                              BoxRegressionNormalization::identity (), ClassSizeStats ());
  EXPECT_EQ (d.boxes.size (), 19u * 300u);
  std::vector<int> bathtubs;
  for (std::size_t k = 0; k < d.boxes.size (); ++k)
    if (d.boxes[k].label == 1)
      bathtubs.push_back (d.proposal[k]);
  ASSERT_EQ (bathtubs.size (), 300u);
  EXPECT_EQ (*std::min_element (bathtubs.begin (), bathtubs.end ()), 100); // the 100 lowest scores dropped
  OrientedBox3DVector two (2, props[0]);
  std::vector<float> l2 (2 * C, 0.f);
  l2[C + 3] = 1.f;
  const Detections t = postprocessDetections (two, l2, std::vector<float> (2 * C * 6, 0.f),
                                              BoxRegressionNormalization::identity (), ClassSizeStats ());
  ASSERT_EQ (t.boxes.size (), 19u);
  EXPECT_EQ (t.boxes[0].label, 3);
  EXPECT_EQ (t.proposal[0], 1);
}

TEST (PostprocessDetections, BadInput)
{
  std::mt19937 rng (2);
  RandomOutputs r = randomOutputs (rng, 4);
  const BoxRegressionNormalization id = BoxRegressionNormalization::identity ();
  const ClassSizeStats none;
  auto run = [&] (const RandomOutputs& x, const BoxRegressionNormalization& n,
                  const DetectionPostprocessOptions& o = DetectionPostprocessOptions ()) {
    postprocessDetections (x.proposals, x.scores, x.offsets, n, none, o);
  };
  RandomOutputs bad = r;
  bad.scores.pop_back ();
  test::expectThrowContains<InvalidInput> ([&] { run (bad, id); }, "4 proposals need 80 scores (got 79)");
  bad = r;
  bad.offsets.resize (4 * C * 6 + 6);
  test::expectThrowContains<InvalidInput> ([&] { run (bad, id); }, "need 480 box offsets (got 486)");
  bad = r;
  bad.scores[2 * C + 7] = std::numeric_limits<float>::quiet_NaN ();
  test::expectThrowContains<InvalidInput> ([&] { run (bad, id); }, "proposal 2, class 7: non-finite score");
  bad = r;
  bad.scores[1 * C] = std::numeric_limits<float>::infinity ();
  test::expectThrowContains<InvalidInput> ([&] { run (bad, id); }, "proposal 1, class 0: non-finite score");
  bad = r;
  bad.offsets[(3 * C + 19) * 6 + 4] = -std::numeric_limits<float>::infinity ();
  test::expectThrowContains<InvalidInput> ([&] { run (bad, id); }, "proposal 3, class 19, offset 4: not finite");
  bad = r;
  bad.proposals[1].half_size.y () = 0.f;
  test::expectThrowContains<InvalidInput> ([&] { run (bad, id); }, "proposal 1: not a valid box");
  BoxRegressionNormalization n = id;
  n.stddev[6 * 3 + 2] = 0.f;
  test::expectThrowContains<InvalidInput> ([&] { run (r, n); }, "class 3, offset 2");
  n = id;
  n.mean.pop_back ();
  test::expectThrowContains<InvalidInput> ([&] { run (r, n); }, "needs 120 means and stddevs");
  DetectionPostprocessOptions o;
  o.nms_iou = -0.1f;
  EXPECT_THROW (run (r, id, o), InvalidInput);
  o = DetectionPostprocessOptions ();
  o.size_penalty = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (run (r, id, o), InvalidInput);
  o = DetectionPostprocessOptions ();
  o.max_log_size = 0.f;
  EXPECT_THROW (run (r, id, o), InvalidInput);
  // huge size offsets are clamped, not an overflow
  bad = r;
  std::fill (bad.offsets.begin (), bad.offsets.end (), 1e30f);
  const Detections d = postprocessDetections (bad.proposals, bad.scores, bad.offsets, id, none);
  for (const OrientedBox3D& b : d.boxes)
    EXPECT_TRUE (b.half_size.allFinite ());
  // no proposals: no detections
  EXPECT_TRUE (postprocessDetections ({}, {}, {}, id, none).boxes.empty ());
}
