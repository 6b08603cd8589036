/*
 * pcl_dss: tests of pcl/dss/common/rpn_proposals.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/common/rpn_proposals.h>

#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

using namespace pcl::dss;

namespace {

/** Random head outputs of an anchor set: softmax pairs per anchor and small offsets (as a trained net gives). */
struct RandomHeads
{
  std::vector<float> score[2], bbox[2];
  RpnHeadOutputs heads;

  RandomHeads (const AnchorSet& s, std::mt19937& rng, float offset_sigma = 0.3f)
  {
    const std::size_t P = s.positions ().prod ();
    std::normal_distribution<float> logit (0.f, 2.f), off (0.f, offset_sigma);
    for (int lv = 0; lv < 2; ++lv) {
      const std::size_t A = s.typesOfLevel (lv + 1).size ();
      score[lv].resize (2 * A * P);
      bbox[lv].resize (6 * A * P);
      for (std::size_t a = 0; a < A; ++a)
        for (std::size_t p = 0; p < P; ++p) {
          const float l0 = logit (rng), l1 = logit (rng), m = std::max (l0, l1);
          const float e0 = std::exp (l0 - m), e1 = std::exp (l1 - m);
          score[lv][a * P + p] = e0 / (e0 + e1);
          score[lv][(A + a) * P + p] = e1 / (e0 + e1);
        }
      for (auto& v : bbox[lv])
        v = off (rng);
      heads.score[lv] = score[lv].data ();
      heads.bbox[lv] = bbox[lv].data ();
    }
  }
};

/** A straightforward reference: every candidate decoded in the upright frame, greedy NMS with iou3d per type,
 * then all kept boxes by score. Returns the anchor indices and boxes, best first. */
RpnProposals
referenceProposals (const AnchorSet& s, const RandomHeads& h, const std::vector<std::uint8_t>& mask, float yaw,
                    const RpnProposalOptions& o)
{
  const std::size_t P = s.positions ().prod ();
  struct Cand
  {
    std::int64_t anchor;
    OrientedBox3D box;
  };
  std::vector<Cand> all;
  for (int t = 0; t < s.numTypes (); ++t) {
    const int lv = s.types ()[t].level - 1;
    const std::vector<int> lt = s.typesOfLevel (lv + 1);
    const std::size_t A = lt.size (), a = std::find (lt.begin (), lt.end (), t) - lt.begin ();
    std::vector<Cand> c;
    for (std::size_t p = 0; p < P; ++p) {
      const std::size_t idx = t * P + p;
      if (!mask.empty () && !mask[idx])
        continue;
      Eigen::Matrix<float, 6, 1> d;
      for (int k = 0; k < 6; ++k)
        d[k] = h.bbox[lv][(6 * a + k) * P + p];
      for (int k = 3; k < 6; ++k)
        d[k] = std::min (o.max_log_size, std::max (-o.max_log_size, d[k]));
      OrientedBox3D b = AnchorSet::decode (s.box (idx, yaw), d);
      b.score = h.score[lv][(A + a) * P + p];
      c.push_back ({static_cast<std::int64_t> (idx), b});
    }
    std::stable_sort (c.begin (), c.end (), [] (const Cand& u, const Cand& v) { return u.box.score > v.box.score; });
    std::vector<Cand> kept;
    for (const Cand& x : c) {
      if (o.top_per_type >= 0 && kept.size () >= static_cast<std::size_t> (o.top_per_type))
        break;
      bool ok = true;
      for (const Cand& k : kept)
        ok = ok && !(iou3d (k.box, x.box) > o.nms_iou);
      if (ok)
        kept.push_back (x);
    }
    all.insert (all.end (), kept.begin (), kept.end ());
  }
  std::stable_sort (all.begin (), all.end (), [] (const Cand& u, const Cand& v) {
    return u.box.score > v.box.score || (u.box.score == v.box.score && u.anchor < v.anchor);
  });
  if (o.top_total >= 0 && all.size () > static_cast<std::size_t> (o.top_total))
    all.resize (o.top_total);
  RpnProposals r;
  for (const Cand& x : all) {
    r.anchor.push_back (x.anchor);
    r.boxes.push_back (x.box);
  }
  return r;
}

void
expectSame (const RpnProposals& got, const RpnProposals& want)
{
  ASSERT_EQ (got.anchor, want.anchor);
  ASSERT_EQ (got.boxes.size (), want.boxes.size ());
  for (std::size_t i = 0; i < got.boxes.size (); ++i) {
    const OrientedBox3D &g = got.boxes[i], &w = want.boxes[i];
    EXPECT_EQ (g.score, w.score) << i;
    EXPECT_TRUE (g.centroid.isApprox (w.centroid, 1e-5f)) << i;
    EXPECT_TRUE (g.half_size.isApprox (w.half_size, 1e-5f)) << i;
    EXPECT_TRUE (g.basis.isApprox (w.basis, 1e-5f)) << i;
  }
}

AnchorSet
smallPaperSet ()
{
  return AnchorSet (paperAnchorTypes (), Eigen::Vector3f (-0.5f, 0.6f, -0.3f), 0.1f, Eigen::Vector3i (11, 9, 6));
}

} // namespace

// Decoding, per-type NMS and the two cuts equal the straightforward reference on random heads, with and without
// a mask, with the room turned; the returned boxes are oriented by the room yaw.
TEST (DecodeRpnProposals, EqualsReference)
{
  const AnchorSet s = smallPaperSet ();
  std::mt19937 rng (pcl::dss::test::testSeed (41));
  for (float yaw : {0.f, 0.6f, -1.2f}) {
    const RandomHeads h (s, rng);
    std::bernoulli_distribution keep (0.7);
    std::vector<std::uint8_t> mask (s.numAnchors ());
    for (auto& m : mask)
      m = keep (rng);
    RpnProposalOptions o;
    o.top_per_type = 25;
    o.top_total = 300;
    const RpnProposals got = decodeRpnProposals (s, h.heads, mask, yaw, o);
    expectSame (got, referenceProposals (s, h, mask, yaw, o));
    RpnProposalOptions one = o;
    one.threads = 1;
    expectSame (decodeRpnProposals (s, h.heads, mask, yaw, one), got);
    EXPECT_EQ (got.boxes.size (), 300u); // 19 x 25 kept, cut to 300
    for (const auto& b : got.boxes) {
      const float d = std::remainder (b.yaw () - yaw, 1.5707963f);
      EXPECT_NEAR (d, 0.f, 1e-5f);
    }
    for (auto a : got.anchor)
      EXPECT_EQ (mask[a], 1);
    // the paper's defaults (150 per type, 2000 in all) without a mask
    const RpnProposalOptions paper;
    const RpnProposals all = decodeRpnProposals (s, h.heads, {}, yaw, paper);
    expectSame (all, referenceProposals (s, h, {}, yaw, paper));
    EXPECT_LE (all.boxes.size (), 2000u);
    EXPECT_GT (all.boxes.size (), 1000u);
    // no box of a type overlaps a better one of the same type above the threshold
    for (std::size_t i = 0; i < all.boxes.size (); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (all.anchor[i] / (s.numAnchors () / 19) == all.anchor[j] / (s.numAnchors () / 19)) {
          ASSERT_LE (iou3d (all.boxes[i], all.boxes[j]), 0.35f + 1e-5f);
        }
  }
}

// Large offsets are clamped (log size at most 4), scores come from the object channel A + a.
TEST (DecodeRpnProposals, ClampAndChannels)
{
  const AnchorSet s = smallPaperSet ();
  const std::size_t P = s.positions ().prod ();
  std::vector<float> score[2], bbox[2];
  RpnHeadOutputs heads;
  for (int lv = 0; lv < 2; ++lv) {
    const std::size_t A = s.typesOfLevel (lv + 1).size ();
    score[lv].assign (2 * A * P, 0.f);
    bbox[lv].assign (6 * A * P, 0.f);
    heads.score[lv] = score[lv].data ();
    heads.bbox[lv] = bbox[lv].data ();
  }
  // level 2, type 6 (a = 2) at (3, 4, 2): object probability 0.9, background channel 0.99 (must not be read)
  const std::size_t p = (3 * 9 + 4) * 6 + 2, A2 = 15, a = 2;
  score[1][(A2 + a) * P + p] = 0.9f;
  score[1][a * P + p] = 0.99f;
  bbox[1][(6 * a + 0) * P + p] = 0.5f;
  bbox[1][(6 * a + 3) * P + p] = 100.f;
  bbox[1][(6 * a + 5) * P + p] = -100.f;
  RpnProposalOptions o;
  o.top_total = 1;
  const float yaw = 0.3f;
  const RpnProposals r = decodeRpnProposals (s, heads, {}, yaw, o);
  ASSERT_EQ (r.boxes.size (), 1u);
  EXPECT_EQ (r.anchor[0], static_cast<std::int64_t> (s.index (6, 3, 4, 2)));
  EXPECT_FLOAT_EQ (r.boxes[0].score, 0.9f);
  const OrientedBox3D anchor = s.box (6, 3, 4, 2, yaw);
  EXPECT_NEAR (r.boxes[0].half_size.x (), anchor.half_size.x () * std::exp (4.f), 1e-3f);
  EXPECT_NEAR (r.boxes[0].half_size.y (), anchor.half_size.y (), 1e-6f);
  EXPECT_NEAR (r.boxes[0].half_size.z (), anchor.half_size.z () * std::exp (-4.f), 1e-6f);
  EXPECT_TRUE (r.boxes[0].centroid.isApprox (
      anchor.centroid + 0.5f * anchor.half_size.x () * anchor.basis.row (0).transpose (), 1e-5f));
  // bad input: a non-finite value names its place, a missing head, a wrong mask
  bbox[0][(6 * 1 + 2) * P + 7] = NAN;
  try {
    decodeRpnProposals (s, heads, {}, yaw);
    FAIL () << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("level 1, anchor type 1"), std::string::npos) << e.what ();
  }
  bbox[0][(6 * 1 + 2) * P + 7] = 0.f;
  RpnHeadOutputs missing = heads;
  missing.bbox[1] = nullptr;
  EXPECT_THROW (decodeRpnProposals (s, missing, {}, yaw), InvalidInput);
  EXPECT_THROW (decodeRpnProposals (s, heads, std::vector<std::uint8_t> (3, 1), yaw), InvalidInput);
  o = RpnProposalOptions ();
  o.nms_iou = 1.5f;
  EXPECT_THROW (decodeRpnProposals (s, heads, {}, yaw, o), InvalidInput);
  // an all-empty mask gives no proposals
  EXPECT_TRUE (decodeRpnProposals (s, heads, std::vector<std::uint8_t> (s.numAnchors (), 0), yaw).boxes.empty ());
}
