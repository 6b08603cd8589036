/*
 * pcl_dss: tests of pcl/dss/common/rpn_targets.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/common/rpn_targets.h>

#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

using namespace pcl::dss;

namespace {

/** The paper's 19 types on a small grid (14 x 12 x 8 positions). */
AnchorSet
smallPaperSet ()
{
  return AnchorSet (paperAnchorTypes (), Eigen::Vector3f (-0.7f, 0.6f, -0.4f), 0.1f, Eigen::Vector3i (14, 12, 8));
}

/** Ground truths of anchor-like sizes around the grid (some crossing its edges), any yaw; every second one aligned
 * with the room. */
OrientedBox3DVector
randomGT (std::mt19937& rng, const AnchorSet& s, int n, float room_yaw)
{
  const Eigen::Vector3f lo = s.firstCenter (),
                        hi = s.center (s.positions ().x () - 1, s.positions ().y () - 1, s.positions ().z () - 1);
  std::uniform_real_distribution<float> u01 (-0.1f, 1.1f), uh (0.05f, 0.7f), uyaw (-3.14159f, 3.14159f);
  OrientedBox3DVector gt;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f c_room = lo + (hi - lo).cwiseProduct (Eigen::Vector3f (u01 (rng), u01 (rng), u01 (rng)));
    const float yaw = i % 2 == 0 ? room_yaw + 1.5707963f * (i % 4 == 0) : uyaw (rng);
    gt.push_back (OrientedBox3D::fromYaw (yawRotation (room_yaw) * c_room, yaw,
                                          Eigen::Vector3f (uh (rng), uh (rng), 0.5f * uh (rng) + 0.05f), 1 + i));
  }
  return gt;
}

std::vector<std::uint8_t>
randomMask (std::mt19937& rng, std::size_t n, double keep)
{
  std::bernoulli_distribution b (keep);
  std::vector<std::uint8_t> m (n);
  for (auto& v : m)
    v = b (rng) ? 1 : 0;
  return m;
}

} // namespace

// Labels, IoUs, matches and best anchors against the full brute force: iou3d of every non-empty anchor (as an
// upright box) with every ground truth, no bound.
TEST (AssignAnchorLabels, EqualsFullBruteForce)
{
  const AnchorSet s = smallPaperSet ();
  std::mt19937 rng (pcl::dss::test::testSeed (21));
  for (float room_yaw : {0.f, 0.37f}) {
    const OrientedBox3DVector gt = randomGT (rng, s, 8, room_yaw);
    const auto mask = randomMask (rng, s.numAnchors (), 0.6);
    const AnchorLabels L = assignAnchorLabels (s, mask, gt, room_yaw);
    ASSERT_EQ (L.label.size (), s.numAnchors ());
    // one thread gives the same as all of them
    AnchorLabelOptions one;
    one.threads = 1;
    const AnchorLabels L1 = assignAnchorLabels (s, mask, gt, room_yaw, one);
    EXPECT_EQ (L1.label, L.label);
    EXPECT_EQ (L1.max_iou, L.max_iou);
    EXPECT_EQ (L1.matched, L.matched);
    EXPECT_EQ (L1.best_anchor, L.best_anchor);
    std::vector<float> best (gt.size (), 0.f);
    std::vector<std::int64_t> best_idx (gt.size (), -1);
    constexpr float kTol = 1e-4f;
    std::size_t positives = 0, compared = 0;
    for (std::size_t i = 0; i < s.numAnchors (); ++i) {
      if (!mask[i]) {
        EXPECT_EQ (L.label[i], AnchorLabels::kIgnore);
        EXPECT_EQ (L.max_iou[i], 0.f);
        continue;
      }
      const OrientedBox3D a = s.box (i, room_yaw);
      float m = 0.f;
      int arg = -1;
      for (std::size_t k = 0; k < gt.size (); ++k) {
        const float v = iou3d (a, gt[k]);
        if (v > m) {
          m = v;
          arg = static_cast<int> (k);
        }
        if (v > best[k]) {
          best[k] = v;
          best_idx[k] = static_cast<std::int64_t> (i);
        }
      }
      ASSERT_NEAR (L.max_iou[i], m, kTol) << "anchor " << i;
      if (m > kTol) {
        // the match is the brute force's unless two ground truths are within rounding of each other
        if (L.matched[i] != arg) {
          EXPECT_NEAR (iou3d (a, gt[L.matched[i]]), m, kTol) << "anchor " << i;
        }
      } else if (m == 0.f) {
        EXPECT_EQ (L.matched[i], -1);
      }
      const float thr = s.types ()[i / s.positions ().prod ()].level == 1 ? 0.30f : 0.35f;
      std::int8_t expect = AnchorLabels::kIgnore;
      if (m > thr)
        expect = AnchorLabels::kPositive;
      else if (m < 0.15f)
        expect = AnchorLabels::kNegative;
      const bool near_threshold = std::abs (m - thr) < kTol || std::abs (m - 0.15f) < kTol;
      const bool is_best = std::find (L.best_anchor.begin (), L.best_anchor.end (), static_cast<std::int64_t> (i))
                           != L.best_anchor.end ();
      if (!near_threshold && !is_best) {
        EXPECT_EQ (L.label[i], expect) << "anchor " << i << " IoU " << m;
        ++compared;
      }
      positives += L.label[i] == AnchorLabels::kPositive;
    }
    EXPECT_GT (compared, s.numAnchors () / 2);
    EXPECT_GT (positives, 0u);
    // each ground truth's best anchor over both levels is positive
    ASSERT_EQ (L.best_anchor.size (), gt.size ());
    for (std::size_t k = 0; k < gt.size (); ++k) {
      if (best[k] == 0.f) {
        EXPECT_EQ (L.best_anchor[k], -1);
        continue;
      }
      ASSERT_GE (L.best_anchor[k], 0);
      EXPECT_NEAR (iou3d (s.box (L.best_anchor[k], room_yaw), gt[k]), best[k], kTol) << "gt " << k;
      if (L.best_anchor[k] != best_idx[k]) {
        EXPECT_NEAR (best[k], iou3d (s.box (best_idx[k], room_yaw), gt[k]), kTol);
      }
      EXPECT_EQ (L.label[L.best_anchor[k]], AnchorLabels::kPositive) << "gt " << k;
    }
    std::size_t np[2] = {0, 0}, nn[2] = {0, 0};
    for (std::size_t i = 0; i < s.numAnchors (); ++i) {
      const int lv = s.types ()[i / s.positions ().prod ()].level - 1;
      np[lv] += L.label[i] == AnchorLabels::kPositive;
      nn[lv] += L.label[i] == AnchorLabels::kNegative;
    }
    for (int lv = 0; lv < 2; ++lv) {
      EXPECT_EQ (L.num_positive[lv], np[lv]);
      EXPECT_EQ (L.num_negative[lv], nn[lv]);
    }
  }
}

// The level thresholds: an anchor of level 1 at IoU 1/3 is positive, one of level 2 ignored; the best-anchor rule
// honours its minimum IoU; an empty mask means every anchor.
TEST (AssignAnchorLabels, LevelThresholdsAndBestAnchorRule)
{
  const AnchorSet s = smallPaperSet ();
  const float yaw = 0.f;
  // type 0 (0.5 x 0.5 x 0.2, level 1) at (5, 5, 4): a box of the same footprint and 3 times its height gives 1/3
  const Eigen::Vector3f c = s.center (5, 5, 4);
  OrientedBox3DVector gt = {OrientedBox3D::fromYaw (c, 0.f, Eigen::Vector3f (0.25f, 0.25f, 0.3f))};
  AnchorLabels L = assignAnchorLabels (s, {}, gt, yaw);
  EXPECT_NEAR (L.max_iou[s.index (0, 5, 5, 4)], 1.f / 3.f, 1e-5f);
  EXPECT_EQ (L.label[s.index (0, 5, 5, 4)], AnchorLabels::kPositive);
  // type 4 (0.55 x 0.55 x 0.65, level 2) around a box with IoU in (0.30, 0.35]: ignored, not positive
  const Eigen::Vector3f h4 = 0.5f * s.types ()[4].size;
  gt = {OrientedBox3D::fromYaw (s.center (6, 6, 4), 0.f, Eigen::Vector3f (h4.x (), h4.y (), h4.z () * 3.f))};
  L = assignAnchorLabels (s, {}, gt, yaw);
  const std::size_t a4 = s.index (4, 6, 6, 4);
  EXPECT_NEAR (L.max_iou[a4], 1.f / 3.f, 1e-5f);
  EXPECT_NE (L.best_anchor[0], static_cast<std::int64_t> (a4)); // a taller anchor fits it better
  EXPECT_EQ (L.label[a4], AnchorLabels::kIgnore);
  // a ground truth no anchor fits well: only its best anchor is positive, unless the minimum forbids it
  gt = {OrientedBox3D::fromYaw (s.center (7, 5, 3), 0.3f, Eigen::Vector3f (0.03f, 0.03f, 0.03f))};
  L = assignAnchorLabels (s, {}, gt, yaw);
  ASSERT_GE (L.best_anchor[0], 0);
  EXPECT_LT (L.max_iou[L.best_anchor[0]], 0.15f);
  EXPECT_EQ (L.label[L.best_anchor[0]], AnchorLabels::kPositive);
  EXPECT_EQ (L.num_positive[0] + L.num_positive[1], 1u);
  AnchorLabelOptions o;
  o.best_anchor_min_iou = 0.25f;
  L = assignAnchorLabels (s, {}, gt, yaw, o);
  EXPECT_EQ (L.num_positive[0] + L.num_positive[1], 0u);
  // a ground truth far outside the grid overlaps no anchor
  gt = {OrientedBox3D::fromYaw (Eigen::Vector3f (1e20f, -1e20f, 0.f), 0.f, Eigen::Vector3f (0.3f, 0.3f, 0.3f))};
  L = assignAnchorLabels (s, {}, gt, yaw);
  EXPECT_EQ (L.best_anchor[0], -1);
  EXPECT_EQ (L.num_positive[0] + L.num_positive[1], 0u);
  // no ground truth: every non-empty anchor negative
  L = assignAnchorLabels (s, {}, {}, yaw);
  EXPECT_EQ (L.num_negative[0] + L.num_negative[1], s.numAnchors ());
  // bad input
  EXPECT_THROW (assignAnchorLabels (s, std::vector<std::uint8_t> (5, 1), gt, yaw), InvalidInput);
  EXPECT_THROW (assignAnchorLabels (s, {}, gt, NAN), InvalidInput);
  OrientedBox3DVector flat = {OrientedBox3D::fromYaw (c, 0.f, Eigen::Vector3f (0.2f, 0.f, 0.2f))};
  EXPECT_THROW (assignAnchorLabels (s, {}, flat, yaw), InvalidInput);
  o = AnchorLabelOptions ();
  o.negative_iou = 0.5f;
  EXPECT_THROW (assignAnchorLabels (s, {}, gt, yaw, o), InvalidInput);
}

namespace {

/** Hand-made labels: n_pos + n_neg evenly spaced anchors, the first n_pos positive (matched to ground truth 0 or
 * 1 in turn), the others negative; every other anchor ignored. */
AnchorLabels
handLabels (const AnchorSet& s, std::size_t n_pos, std::size_t n_neg)
{
  AnchorLabels L;
  L.label.assign (s.numAnchors (), AnchorLabels::kIgnore);
  L.max_iou.assign (s.numAnchors (), 0.f);
  L.matched.assign (s.numAnchors (), -1);
  const std::size_t step = s.numAnchors () / (n_pos + n_neg + 1);
  for (std::size_t k = 0; k < n_pos + n_neg; ++k) {
    const std::size_t i = k * step;
    L.label[i] = k < n_pos ? AnchorLabels::kPositive : AnchorLabels::kNegative;
    L.matched[i] = k < n_pos ? static_cast<std::int32_t> (k % 2) : -1;
  }
  return L;
}

} // namespace

// 256 anchors, at most half positives, padded with negatives; deterministic per seed; targets in the heads' layout.
TEST (SampleRpnTargets, CountsLayoutAndTargets)
{
  const AnchorSet s = smallPaperSet ();
  const float yaw = 0.25f;
  const OrientedBox3DVector gt = {
      OrientedBox3D::fromYaw (yawRotation (yaw) * s.center (4, 4, 3), yaw + 0.1f, Eigen::Vector3f (0.3f, 0.2f, 0.4f)),
      OrientedBox3D::fromYaw (yawRotation (yaw) * s.center (9, 7, 5), yaw, Eigen::Vector3f (0.5f, 0.6f, 0.3f))};
  const std::size_t P = s.positions ().prod ();
  RpnTargets reused;
  for (auto [n_pos, n_neg] : {std::pair<std::size_t, std::size_t> (300, 3000), {40, 3000}, {40, 100}, {0, 50}}) {
    const AnchorLabels L = handLabels (s, n_pos, n_neg);
    AnchorSampleOptions o;
    o.seed = 99;
    const RpnTargets r = sampleRpnTargets (s, L, gt, yaw, o);
    // the overload that reuses its arrays gives the same as a fresh call, whatever it held before
    sampleRpnTargets (s, L, gt, yaw, o, reused);
    EXPECT_EQ (reused.positives, r.positives);
    EXPECT_EQ (reused.negatives, r.negatives);
    for (int lv = 0; lv < 2; ++lv) {
      EXPECT_EQ (reused.level[lv].label, r.level[lv].label);
      EXPECT_EQ (reused.level[lv].label_weight, r.level[lv].label_weight);
      EXPECT_EQ (reused.level[lv].bbox_target, r.level[lv].bbox_target);
      EXPECT_EQ (reused.level[lv].bbox_weight, r.level[lv].bbox_weight);
    }
    const std::size_t want_pos = std::min<std::size_t> (n_pos, 128);
    EXPECT_EQ (r.positives.size (), want_pos);
    EXPECT_EQ (r.negatives.size (), std::min<std::size_t> (n_neg, 256 - want_pos));
    EXPECT_TRUE (std::is_sorted (r.positives.begin (), r.positives.end ()));
    std::set<std::int64_t> uniq (r.positives.begin (), r.positives.end ());
    uniq.insert (r.negatives.begin (), r.negatives.end ());
    EXPECT_EQ (uniq.size (), r.positives.size () + r.negatives.size ());
    for (auto i : r.positives)
      EXPECT_EQ (L.label[i], AnchorLabels::kPositive);
    for (auto i : r.negatives)
      EXPECT_EQ (L.label[i], AnchorLabels::kNegative);
    // same seed, same sample; another seed, another one (when there is a choice)
    const RpnTargets again = sampleRpnTargets (s, L, gt, yaw, o);
    EXPECT_EQ (again.positives, r.positives);
    EXPECT_EQ (again.negatives, r.negatives);
    EXPECT_EQ (again.level[1].bbox_target, r.level[1].bbox_target);
    o.seed = 100;
    if (n_neg > 256) {
      EXPECT_NE (sampleRpnTargets (s, L, gt, yaw, o).negatives, r.negatives);
    }
    // layout: level 1 holds types 0-3 as a = t, level 2 types 4-18 as a = t - 4
    ASSERT_EQ (r.level[0].num_types, 4);
    ASSERT_EQ (r.level[1].num_types, 15);
    for (int lv = 0; lv < 2; ++lv) {
      ASSERT_EQ (r.level[lv].label.size (), r.level[lv].num_types * P);
      ASSERT_EQ (r.level[lv].bbox_target.size (), 6 * r.level[lv].num_types * P);
    }
    double wsum = 0.0, lsum = 0.0, bsum = 0.0;
    for (int lv = 0; lv < 2; ++lv) {
      for (float v : r.level[lv].label_weight)
        wsum += v;
      for (float v : r.level[lv].label)
        lsum += v;
      for (float v : r.level[lv].bbox_weight)
        bsum += v;
    }
    EXPECT_EQ (wsum, static_cast<double> (r.positives.size () + r.negatives.size ()));
    EXPECT_EQ (lsum, static_cast<double> (r.positives.size ()));
    EXPECT_EQ (bsum, 6.0 * r.positives.size ());
    std::vector<std::pair<std::int64_t, bool>> sampled;
    for (auto i : r.negatives)
      sampled.emplace_back (i, false);
    for (auto i : r.positives)
      sampled.emplace_back (i, true);
    for (const auto& [i, positive] : sampled) {
      const int t = static_cast<int> (i / P);
      const int lv = t < 4 ? 0 : 1;
      const std::size_t a = t < 4 ? t : t - 4, p = i % P;
      EXPECT_EQ (r.level[lv].label_weight[a * P + p], 1.f);
      EXPECT_EQ (r.level[lv].label[a * P + p], positive ? 1.f : 0.f);
      if (!positive)
        continue;
      const auto d = AnchorSet::encode (s.box (static_cast<std::size_t> (i), yaw), gt[L.matched[i]]);
      for (std::size_t k = 0; k < 6; ++k) {
        EXPECT_EQ (r.level[lv].bbox_target[(6 * a + k) * P + p], d[k]);
        EXPECT_EQ (r.level[lv].bbox_weight[(6 * a + k) * P + p], 1.f);
      }
      // the target decodes back to the matched ground truth's centre and size (in the anchor's axes)
      const OrientedBox3D back = AnchorSet::decode (s.box (static_cast<std::size_t> (i), yaw), d);
      EXPECT_TRUE (back.centroid.isApprox (gt[L.matched[i]].centroid, 1e-5f));
      EXPECT_NEAR (back.volume (), gt[L.matched[i]].volume (), 1e-5f);
    }
  }
}

// Uniform sampling: over many seeds each of 40 negatives is drawn about 10/40 of the time.
TEST (SampleRpnTargets, UniformOverSeeds)
{
  const AnchorSet s = smallPaperSet ();
  const AnchorLabels L = handLabels (s, 0, 40);
  AnchorSampleOptions o;
  o.anchors_per_image = 10;
  std::vector<int> hits (s.numAnchors (), 0);
  const int rounds = 3000;
  for (int k = 0; k < rounds; ++k) {
    o.seed = 1000 + k;
    for (auto i : sampleRpnTargets (s, L, {}, 0.f, o).negatives)
      ++hits[i];
  }
  int seen = 0;
  for (std::size_t i = 0; i < hits.size (); ++i)
    if (L.label[i] == AnchorLabels::kNegative) {
      EXPECT_NEAR (hits[i] / static_cast<double> (rounds), 0.25, 0.04) << "anchor " << i;
      ++seen;
    } else
      EXPECT_EQ (hits[i], 0);
  EXPECT_EQ (seen, 40);
  // bad input
  EXPECT_THROW (sampleRpnTargets (s, AnchorLabels (), {}, 0.f), InvalidInput);
  AnchorLabels orphan = handLabels (s, 3, 3);
  EXPECT_THROW (sampleRpnTargets (s, orphan, {}, 0.f), InvalidInput); // positives matched to missing boxes
  o.positive_fraction = 2.f;
  EXPECT_THROW (sampleRpnTargets (s, L, {}, 0.f, o), InvalidInput);
}

TEST (HeadPosition, MatchesAnchorIndex)
{
  const AnchorSet s;
  EXPECT_EQ (headPosition (s, 0, 0, 0), 0u);
  EXPECT_EQ (headPosition (s, 52, 52, 25), 53u * 53u * 26u - 1u);
  EXPECT_EQ (s.index (7, 3, 9, 11), 7u * 53u * 53u * 26u + headPosition (s, 3, 9, 11));
}
