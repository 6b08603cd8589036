/*
 * pcl_dss: tests of pcl/dss/common/evaluation.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/common/iou.h>

#include "common_test_utils.h"
#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

using namespace pcl::dss;

namespace {

OrientedBox3D
cube (float x, float y, int label, float score = 0.f, float half = 0.5f)
{
  return OrientedBox3D::fromYaw (Eigen::Vector3f (x, y, 0.f), 0.f, Eigen::Vector3f::Constant (half), label, score);
}

/** An independent AP by the SUN RGB-D toolbox's rule (and VOC's): detections in (score descending, image, index)
 * order; each finds, among ALL ground truth of its image and label, the one of highest IoU (first on ties); it is a
 * true positive when that IoU is positive, at least \a thr and that ground truth was not claimed before; AP = (1 /
 * n_gt) * sum over true positives of the best precision at or after that rank (the area under the monotone
 * envelope, each true positive adding 1 / n_gt of recall). Double precision throughout. */
double
referenceAP (const BoxesPerImage& det, const BoxesPerImage& gt, int label, float thr)
{
  struct D
  {
    float s;
    int im, k;
  };
  std::vector<D> d;
  int n_gt = 0;
  for (std::size_t im = 0; im < det.size (); ++im) {
    for (std::size_t k = 0; k < det[im].size (); ++k)
      if (det[im][k].label == label)
        d.push_back ({det[im][k].score, static_cast<int> (im), static_cast<int> (k)});
    for (const auto& g : gt[im])
      n_gt += g.label == label;
  }
  if (n_gt == 0)
    return std::nan ("");
  std::sort (d.begin (), d.end (), [] (const D& a, const D& b) {
    if (a.s != b.s)
      return a.s > b.s;
    if (a.im != b.im)
      return a.im < b.im;
    return a.k < b.k;
  });
  std::vector<std::vector<bool>> claimed (gt.size ());
  for (std::size_t im = 0; im < gt.size (); ++im)
    claimed[im].assign (gt[im].size (), false);
  std::vector<int> is_tp;
  for (const D& x : d) {
    double best = 0.0;
    int bk = -1;
    for (std::size_t k = 0; k < gt[x.im].size (); ++k) {
      if (gt[x.im][k].label != label)
        continue;
      const double o = iou3d (det[x.im][x.k], gt[x.im][k]);
      if (o > best) {
        best = o;
        bk = static_cast<int> (k);
      }
    }
    const bool tp = bk >= 0 && best > 0.0 && best >= thr && !claimed[x.im][bk];
    if (tp)
      claimed[x.im][bk] = true;
    is_tp.push_back (tp);
  }
  std::vector<double> prec (d.size ());
  int tp = 0;
  for (std::size_t i = 0; i < d.size (); ++i) {
    tp += is_tp[i];
    prec[i] = static_cast<double> (tp) / static_cast<double> (i + 1);
  }
  double ap = 0.0;
  for (std::size_t i = 0; i < d.size (); ++i)
    if (is_tp[i])
      ap += *std::max_element (prec.begin () + i, prec.end ()) / n_gt;
  return ap;
}

} // namespace

// Worked by hand: 2 ground-truth chairs; detections by score: hit, miss, hit.
// precision 1, 1/2, 2/3 at recall 1/2, 1/2, 1; envelope 1 up to recall 1/2, 2/3 after: AP = 1/2 + 1/2 * 2/3 = 5/6.
TEST (AveragePrecision, HandExample)
{
  BoxesPerImage gt = {{cube (0, 0, 5), cube (3, 0, 5)}};
  BoxesPerImage det = {{cube (0.05f, 0, 5, 0.9f), cube (10, 10, 5, 0.8f), cube (3, 0.1f, 5, 0.7f)}};
  const APResult r = averagePrecision (det, gt, 5);
  EXPECT_EQ (r.label, 5);
  EXPECT_EQ (r.num_gt, 2);
  EXPECT_EQ (r.num_det, 3);
  ASSERT_EQ (r.precision.size (), 3u);
  EXPECT_FLOAT_EQ (r.precision[0], 1.f);
  EXPECT_FLOAT_EQ (r.precision[1], 0.5f);
  EXPECT_FLOAT_EQ (r.precision[2], 2.f / 3.f);
  EXPECT_FLOAT_EQ (r.recall[0], 0.5f);
  EXPECT_FLOAT_EQ (r.recall[1], 0.5f);
  EXPECT_FLOAT_EQ (r.recall[2], 1.f);
  EXPECT_NEAR (r.ap, 5.0 / 6.0, 1e-6);
  // a duplicate of the first hit is a false positive; a detection of another label changes nothing
  det[0].push_back (cube (0, 0.05f, 5, 0.85f));
  det[0].push_back (cube (0, 0, 7, 0.95f));
  const APResult d = averagePrecision (det, gt, 5);
  EXPECT_EQ (d.num_det, 4);
  // order: hit (1/1), duplicate (1/2), miss (1/3), hit (2/4): AP = 1/2 * 1 + 1/2 * 1/2
  EXPECT_NEAR (d.ap, 0.75, 1e-6);
  // threshold: a hit of IoU 1/3 counts at 0.25, not at 0.5
  BoxesPerImage half = {{cube (0.5f, 0, 5, 1.f)}};
  BoxesPerImage one = {{cube (0, 0, 5)}};
  EXPECT_NEAR (averagePrecision (half, one, 5, 0.25f).ap, 1.f, 1e-6);
  EXPECT_NEAR (averagePrecision (half, one, 5, 0.5f).ap, 0.f, 1e-6);
}

// The case that tells the toolbox rule from "best unmatched": ground truth A and B; the first detection takes A; the
// second overlaps A by 0.60 and B by 0.48. Its best match, A, is taken: a false positive (AP 0.5), not a true
// positive on B (AP 1.0).
TEST (AveragePrecision, BestMatchTakenIsAFalsePositive)
{
  // unit cubes (half 0.5) shifted by s along x have IoU (1 - s) / (1 + s): 0.60 at s = 0.25, 0.48 at s = 0.35135
  const float s_a = 0.25f, s_b = 0.52f / 1.48f;
  const float xb = s_a + s_b; // B sits s_b beyond the second detection, which sits s_a from A
  BoxesPerImage gt = {{cube (0, 0, 3), cube (xb, 0, 3)}};
  BoxesPerImage det = {{cube (0, 0, 3, 0.9f), cube (s_a, 0, 3, 0.8f)}};
  ASSERT_NEAR (iou3d (det[0][1], gt[0][0]), 0.60f, 1e-3);
  ASSERT_NEAR (iou3d (det[0][1], gt[0][1]), 0.48f, 1e-3);
  const APResult r = averagePrecision (det, gt, 3, 0.25f);
  ASSERT_EQ (r.precision.size (), 2u);
  EXPECT_FLOAT_EQ (r.precision[1], 0.5f); // the second detection is a false positive
  EXPECT_FLOAT_EQ (r.recall[1], 0.5f);
  EXPECT_NEAR (r.ap, 0.5, 1e-6);
  EXPECT_NEAR (r.ap, referenceAP (det, gt, 3, 0.25f), 1e-6);
  // with the scores swapped the shifted detection claims A first, and the exact one, whose best match is A, is the
  // false positive: the same AP, and the rule does not depend on which of the two is closer
  det[0][1].score = 0.95f;
  EXPECT_NEAR (averagePrecision (det, gt, 3, 0.25f).ap, 0.5, 1e-6);
}

TEST (AveragePrecision, NoOverlapIsNeverATruePositive)
{
  BoxesPerImage gt = {{cube (0, 0, 4)}};
  BoxesPerImage det = {{cube (10, 0, 4, 0.9f), cube (0, 0, 4, 0.5f)}};
  const APResult r = averagePrecision (det, gt, 4, 0.f); // even at threshold 0
  ASSERT_EQ (r.precision.size (), 2u);
  EXPECT_FLOAT_EQ (r.precision[0], 0.f);
  EXPECT_FLOAT_EQ (r.recall[1], 1.f);
  EXPECT_NEAR (r.ap, 0.5, 1e-6);
  EXPECT_NEAR (referenceAP (det, gt, 4, 0.f), 0.5, 1e-6);
}

TEST (AveragePrecision, NoGroundTruthIsNaNAndExcludedFromMeanAP)
{
  BoxesPerImage gt = {{cube (0, 0, 1)}, {}};
  BoxesPerImage det = {{cube (0, 0, 1, 0.5f), cube (0, 0, 2, 0.9f)}, {cube (5, 5, 2, 0.4f)}};
  const APResult none = averagePrecision (det, gt, 2);
  EXPECT_EQ (none.num_gt, 0);
  EXPECT_EQ (none.num_det, 2);
  EXPECT_TRUE (std::isnan (none.ap));
  EXPECT_TRUE (std::isnan (none.recall[0])); // recall is undefined without ground truth
  EXPECT_FLOAT_EQ (none.precision[1], 0.f);
  // ground truth but no detection: AP 0, empty curve
  BoxesPerImage gt3 = {{cube (0, 0, 3)}, {}};
  const APResult miss = averagePrecision (det, gt3, 3);
  EXPECT_EQ (miss.ap, 0.f);
  EXPECT_TRUE (miss.precision.empty ());
  // mAP over the classes that have ground truth: label 1 (AP 1) only
  const auto all = evaluateDetections (det, gt);
  ASSERT_EQ (all.size (), 20u);
  EXPECT_NEAR (all[1].ap, 1.f, 1e-6);
  for (int l = 2; l <= 19; ++l)
    EXPECT_TRUE (std::isnan (all[l].ap)) << l;
  EXPECT_NEAR (meanAP (all), 1.f, 1e-6);
  EXPECT_TRUE (std::isnan (meanAP (evaluateDetections ({{}}, {{}}))));
  EXPECT_TRUE (std::isnan (meanAP ({})));
}

TEST (AveragePrecision, AgreesWithReferenceOnRandomScenes)
{
  std::mt19937 rng (pcl::dss::test::testSeed (41));
  std::uniform_real_distribution<float> u (0.f, 1.f), jit (-0.3f, 0.3f);
  std::uniform_int_distribution<int> ngt (0, 4), nfp (0, 5), lab (1, 3), lvl (0, 5);
  for (int trial = 0; trial < 50; ++trial) {
    BoxesPerImage gt (6), det (6);
    for (int im = 0; im < 6; ++im) {
      const int n = ngt (rng);
      for (int k = 0; k < n; ++k) {
        OrientedBox3D g = pcl::dss::test::randomBox (rng, 3.f, 0.5f, 0.2f, 0.6f);
        g.label = lab (rng);
        gt[im].push_back (g);
        // 0..2 jittered detections of it (duplicates), sometimes with the wrong label
        const int copies = static_cast<int> (3 * u (rng));
        for (int c = 0; c < copies; ++c) {
          OrientedBox3D d = g;
          d.centroid += Eigen::Vector3f (jit (rng), jit (rng), jit (rng));
          d.label = u (rng) < 0.8f ? g.label : lab (rng);
          d.score = trial % 2 ? lvl (rng) / 5.f : u (rng); // odd trials: many ties
          det[im].push_back (d);
        }
      }
      const int f = nfp (rng);
      for (int k = 0; k < f; ++k) {
        OrientedBox3D d = pcl::dss::test::randomBox (rng, 3.f, 0.5f, 0.2f, 0.6f);
        d.label = lab (rng);
        d.score = trial % 2 ? lvl (rng) / 5.f : u (rng);
        det[im].push_back (d);
      }
    }
    for (int label = 1; label <= 3; ++label)
      for (float thr : {0.25f, 0.5f}) {
        const double ref = referenceAP (det, gt, label, thr);
        const APResult r = averagePrecision (det, gt, label, thr);
        if (std::isnan (ref))
          EXPECT_TRUE (std::isnan (r.ap));
        else
          EXPECT_NEAR (r.ap, ref, 1e-5) << "trial " << trial << " label " << label << " thr " << thr;
        // recall is non-decreasing and ends at tp / n_gt, precision in [0, 1]
        for (std::size_t i = 1; i < r.recall.size (); ++i)
          if (r.num_gt > 0) {
            EXPECT_GE (r.recall[i], r.recall[i - 1]);
          }
        for (float p : r.precision) {
          EXPECT_GE (p, 0.f);
          EXPECT_LE (p, 1.f);
        }
      }
  }
}

TEST (AveragePrecision, InvalidInput)
{
  BoxesPerImage gt = {{cube (0, 0, 1)}};
  BoxesPerImage det = {{cube (0, 0, 1, std::nanf (""))}};
  EXPECT_THROW (averagePrecision (det, gt, 1), InvalidInput);
  EXPECT_THROW (averagePrecision ({}, gt, 1), InvalidInput); // image counts differ
  EXPECT_THROW (averagePrecision (gt, gt, 1, 1.5f), InvalidInput);
  EXPECT_THROW (evaluateDetections ({{}, {}}, gt), InvalidInput);
}

// Constructed: unit cubes shifted by s along x have IoU (1 - s) / (1 + s).
TEST (EvaluateProposals, RecallAndABO)
{
  auto shifted_iou = [] (float s) { return (1.f - s) / (1.f + s); };
  BoxesPerImage gt = {{cube (0, 0, 5), cube (10, 0, 17), cube (20, 0, 0)}, {cube (0, 0, 5)}, {}};
  BoxesPerImage props = {{cube (20, 0, 0), cube (0.2f, 0, 0), cube (10.7f, 0, 0), cube (0.1f, 0, 0)},
                         {cube (50, 50, 0)},
                         {cube (0, 0, 0)}};
  const ProposalStats s = evaluateProposals (props, gt, 0.25f);
  EXPECT_EQ (s.num_gt, 3); // label 0 is ignored
  ASSERT_EQ (s.best_iou.size (), 3u);
  EXPECT_NEAR (s.best_iou[0], shifted_iou (0.1f), 1e-5);
  EXPECT_NEAR (s.best_iou[1], shifted_iou (0.7f), 1e-5);
  EXPECT_NEAR (s.best_iou[2], 0.f, 1e-6);
  EXPECT_NEAR (s.recall, 1.f / 3.f, 1e-6); // only the first reaches 0.25 (the 0.7 shift gives 0.18)
  EXPECT_NEAR (s.abo, (shifted_iou (0.1f) + shifted_iou (0.7f)) / 3.f, 1e-5);
  EXPECT_NEAR (s.mean_proposals, 6.f / 3.f, 1e-6);
  ASSERT_EQ (s.class_num_gt.size (), 20u);
  EXPECT_EQ (s.class_num_gt[5], 2);
  EXPECT_EQ (s.class_num_gt[17], 1);
  EXPECT_EQ (s.class_num_gt[0], 0);
  EXPECT_NEAR (s.class_recall[5], 0.5f, 1e-6);
  EXPECT_NEAR (s.class_recall[17], 0.f, 1e-6);
  EXPECT_NEAR (s.class_abo[5], shifted_iou (0.1f) / 2.f, 1e-5);
  EXPECT_TRUE (std::isnan (s.class_recall[1]));
  EXPECT_TRUE (std::isnan (s.class_abo[1]));
  // only the first 2 proposals of each image: the 0.1-shift proposal is cut off
  const ProposalStats s2 = evaluateProposals (props, gt, 0.25f, 2);
  EXPECT_NEAR (s2.best_iou[0], shifted_iou (0.2f), 1e-5);
  EXPECT_NEAR (s2.best_iou[1], 0.f, 1e-6);
  EXPECT_NEAR (s2.mean_proposals, 4.f / 3.f, 1e-6);
  // every label, background included: the label-0 box at x = 20 is found exactly
  const ProposalStats s3 = evaluateProposals (props, gt, 0.25f, 2000, true);
  EXPECT_EQ (s3.num_gt, 4);
  EXPECT_EQ (s3.class_num_gt[0], 1);
  EXPECT_NEAR (s3.class_recall[0], 1.f, 1e-6);
  EXPECT_NEAR (s3.recall, 2.f / 4.f, 1e-6);
  // nothing to find
  const ProposalStats e = evaluateProposals ({{}}, {{}});
  EXPECT_EQ (e.num_gt, 0);
  EXPECT_TRUE (std::isnan (e.recall));
  EXPECT_TRUE (std::isnan (e.abo));
  EXPECT_THROW (evaluateProposals ({{}}, {{cube (0, 0, 25)}}), InvalidInput); // label outside 0..19
  EXPECT_THROW (evaluateProposals ({}, gt), InvalidInput);
}

TEST (EvaluateProposals, MatchesBruteForceOnRandomScenes)
{
  std::mt19937 rng (pcl::dss::test::testSeed (42));
  std::uniform_int_distribution<int> lab (1, 19), np (0, 30);
  BoxesPerImage gt (5), props (5);
  for (int im = 0; im < 5; ++im) {
    for (int k = 0; k < 6; ++k) {
      OrientedBox3D g = pcl::dss::test::randomBox (rng, 1.5f, 0.5f, 0.2f, 0.8f);
      g.label = lab (rng);
      gt[im].push_back (g);
    }
    const int n = np (rng);
    for (int k = 0; k < n; ++k)
      props[im].push_back (pcl::dss::test::randomBox (rng, 1.5f, 0.5f, 0.2f, 0.8f));
  }
  for (int maxp : {5, 2000}) {
    const ProposalStats s = evaluateProposals (props, gt, 0.25f, maxp);
    int i = 0, hits = 0;
    double sum = 0.0;
    for (int im = 0; im < 5; ++im)
      for (const auto& g : gt[im]) {
        float best = 0.f;
        for (int k = 0; k < std::min<int> (maxp, static_cast<int> (props[im].size ())); ++k)
          best = std::max (best, iou3d (g, props[im][k]));
        EXPECT_EQ (s.best_iou[i++], best);
        hits += best >= 0.25f;
        sum += best;
      }
    EXPECT_NEAR (s.recall, hits / 30.0, 1e-6);
    EXPECT_NEAR (s.abo, sum / 30.0, 1e-6);
  }
}

TEST (RecallCurve, MonotoneAndCounts)
{
  std::mt19937 rng (pcl::dss::test::testSeed (43));
  std::uniform_real_distribution<float> u (0.f, 1.f);
  std::vector<float> best (500);
  for (auto& b : best)
    b = u (rng) < 0.1f ? 0.f : u (rng);
  std::vector<float> thr;
  for (int i = 0; i <= 20; ++i)
    thr.push_back (i / 20.f);
  const auto c = recallCurve (best, thr);
  ASSERT_EQ (c.size (), thr.size ());
  for (std::size_t i = 0; i < thr.size (); ++i) {
    const auto n = std::count_if (best.begin (), best.end (), [&] (float b) { return b >= thr[i]; });
    EXPECT_FLOAT_EQ (c[i], static_cast<float> (n) / 500.f);
    if (i > 0) {
      EXPECT_LE (c[i], c[i - 1]);
    }
  }
  EXPECT_FLOAT_EQ (c.front (), 1.f); // every value is >= 0
  const auto e = recallCurve ({}, {0.25f});
  ASSERT_EQ (e.size (), 1u);
  EXPECT_TRUE (std::isnan (e[0]));
  EXPECT_THROW (recallCurve ({std::nanf ("")}, {0.5f}), InvalidInput);
}

TEST (FormatClassTable, Layout)
{
  std::vector<float> a (19), b (20, 0.5f);
  for (int i = 0; i < 19; ++i)
    a[i] = i / 19.f;
  a[3] = std::nanf (""); // no ground truth for "box"
  b[19] = 0.269f;        // explicit last column
  const std::string t = formatClassTable ({"DSS", "Sliding Shapes"}, {a, b});
  std::istringstream is (t);
  std::string head, r1, r2, extra;
  ASSERT_TRUE (std::getline (is, head));
  ASSERT_TRUE (std::getline (is, r1));
  ASSERT_TRUE (std::getline (is, r2));
  EXPECT_FALSE (std::getline (is, extra));
  auto words = [] (const std::string& line) {
    std::istringstream ws (line);
    std::vector<std::string> w;
    for (std::string x; ws >> x;)
      w.push_back (x);
    return w;
  };
  const auto h = words (head);
  ASSERT_EQ (h.size (), 21u);
  EXPECT_EQ (h[0], "method");
  for (int l = 1; l <= 19; ++l)
    EXPECT_EQ (h[l], className (l));
  EXPECT_EQ (h[20], "mAP");
  const auto w1 = words (r1);
  ASSERT_EQ (w1.size (), 21u);
  EXPECT_EQ (w1[0], "DSS");
  EXPECT_EQ (w1[4], "-");
  char buf[16];
  std::snprintf (buf, sizeof (buf), "%.1f", 100.0 * a[10]);
  EXPECT_EQ (w1[11], buf);
  double mean = 0.0;
  for (int i = 0; i < 19; ++i)
    if (i != 3)
      mean += a[i] / 18.0;
  std::snprintf (buf, sizeof (buf), "%.1f", 100.0 * mean);
  EXPECT_EQ (w1[20], buf);
  const auto w2 = words (r2);
  ASSERT_EQ (w2.size (), 22u); // "Sliding Shapes" is two words
  EXPECT_EQ (w2[2], "50.0");
  EXPECT_EQ (w2[21], "26.9");
  // columns line up: every line has the same length
  EXPECT_EQ (head.size (), r1.size ());
  EXPECT_EQ (head.size (), r2.size ());
  EXPECT_NE (formatClassTable ({"x"}, {a}, "recall").find ("recall"), std::string::npos);
  EXPECT_THROW (formatClassTable ({"x"}, {}), InvalidInput);
  EXPECT_THROW (formatClassTable ({"x"}, {std::vector<float> (5)}), InvalidInput);
}
