/*
 * pcl_dss: tests of pcl/dss/common/nms.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/common/nms.h>

#include "common_test_utils.h"
#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

using namespace pcl::dss;

namespace {

constexpr float kHalfPi = 1.57079632679f;

/** The O(n^2) definition: visit by descending score (ties: lower index), keep unless IoU with a kept box > t. */
std::vector<int>
referenceNms (const std::vector<OrientedBox3D>& boxes, float t, int top_k = -1)
{
  std::vector<int> order (boxes.size ());
  std::iota (order.begin (), order.end (), 0);
  std::sort (order.begin (), order.end (), [&] (int a, int b) {
    return boxes[a].score > boxes[b].score || (boxes[a].score == boxes[b].score && a < b);
  });
  std::vector<int> keep;
  for (int i : order) {
    if (top_k >= 0 && static_cast<int> (keep.size ()) >= top_k)
      break;
    bool ok = true;
    for (int k : keep)
      if (iou3d (boxes[k], boxes[i]) > t) {
        ok = false;
        break;
      }
    if (ok)
      keep.push_back (i);
  }
  return keep;
}

/** Random boxes, dense enough to overlap; scores quantised to create ties; some axis-aligned, a few huge. */
std::vector<OrientedBox3D>
randomScene (std::mt19937& rng, int n, bool axis_aligned_only, int huge = 0)
{
  std::uniform_real_distribution<float> us (0.f, 1.f);
  std::uniform_int_distribution<int> q (0, 3), level (0, 20);
  std::vector<OrientedBox3D> b;
  for (int i = 0; i < n; ++i) {
    OrientedBox3D x = pcl::dss::test::randomBox (rng, 1.5f, 0.5f, 0.1f, 0.6f);
    if (axis_aligned_only || i % 4 == 0)
      x = OrientedBox3D::fromYaw (x.centroid, q (rng) * kHalfPi, x.half_size);
    x.score = level (rng) / 20.f; // many ties
    x.label = 1 + i % 3;
    b.push_back (x);
  }
  for (int i = 0; i < huge; ++i) {
    OrientedBox3D x = pcl::dss::test::randomBox (rng, 1.f, 0.5f, 2.f, 3.f);
    x.score = us (rng);
    b.push_back (x);
  }
  return b;
}

} // namespace

TEST (Nms3d, SameAsQuadraticReference)
{
  std::mt19937 rng (pcl::dss::test::testSeed (21));
  for (int trial = 0; trial < 16; ++trial) {
    const bool aa = trial % 2 == 1;
    const auto boxes = randomScene (rng, 120, aa, trial % 4 == 0 ? 3 : 0);
    for (float t : {trial % 3 == 0 ? 0.0f : 0.1f, 0.35f, 0.7f}) {
      EXPECT_EQ (nms3d (boxes, t), referenceNms (boxes, t)) << "trial " << trial << " threshold " << t;
      EXPECT_EQ (nms3d (boxes, t, 7), referenceNms (boxes, t, 7)) << "trial " << trial << " threshold " << t;
    }
  }
}

TEST (Nms3d, KeptBoxesDoNotOverlapAboveThresholdAndBestIsKept)
{
  std::mt19937 rng (pcl::dss::test::testSeed (22));
  for (int trial = 0; trial < 4; ++trial) {
    auto boxes = randomScene (rng, 200, false);
    std::uniform_real_distribution<float> us (0.f, 1.f);
    for (auto& b : boxes)
      b.score = us (rng);
    const float t = 0.25f;
    const auto keep = nms3d (boxes, t);
    ASSERT_FALSE (keep.empty ());
    const int best = static_cast<int> (std::max_element (boxes.begin (), boxes.end (), [] (auto& a, auto& b) {
                                         return a.score < b.score;
                                       }) - boxes.begin ());
    EXPECT_EQ (keep.front (), best);
    for (std::size_t i = 0; i < keep.size (); ++i) {
      if (i > 0) {
        EXPECT_GE (boxes[keep[i - 1]].score, boxes[keep[i]].score); // best first
      }
      for (std::size_t j = i + 1; j < keep.size (); ++j)
        EXPECT_LE (iou3d (boxes[keep[i]], boxes[keep[j]]), t);
    }
    // every suppressed box overlaps a kept box with a score at least as high above the threshold
    std::vector<char> kept (boxes.size (), 0);
    for (int k : keep)
      kept[k] = 1;
    for (std::size_t i = 0; i < boxes.size (); ++i) {
      if (kept[i])
        continue;
      bool covered = false;
      for (int k : keep)
        covered = covered || (boxes[k].score >= boxes[i].score && iou3d (boxes[k], boxes[i]) > t);
      EXPECT_TRUE (covered) << i;
    }
  }
}

TEST (Nms3d, TopKAndTies)
{
  std::mt19937 rng (pcl::dss::test::testSeed (23));
  const auto boxes = randomScene (rng, 200, false);
  const auto all = nms3d (boxes, 0.3f);
  for (int k : {0, 1, 5, 1000}) {
    const auto some = nms3d (boxes, 0.3f, k);
    ASSERT_EQ (some.size (), std::min<std::size_t> (k, all.size ()));
    EXPECT_TRUE (std::equal (some.begin (), some.end (), all.begin ()));
  }
  // identical boxes, identical scores: the lowest index survives
  OrientedBox3D b = OrientedBox3D::fromYaw ({0, 0, 0}, 0.2f, {0.5f, 0.5f, 0.5f}, 1, 0.5f);
  EXPECT_EQ (nms3d ({b, b, b}, 0.5f), std::vector<int> ({0}));
  // threshold >= 1 keeps everything (IoU never exceeds 1), threshold 0 keeps only disjoint boxes
  EXPECT_EQ (nms3d ({b, b, b}, 1.f).size (), 3u);
  OrientedBox3D far = b;
  far.centroid.x () += 5.f;
  EXPECT_EQ (nms3d ({b, far, b}, 0.f), std::vector<int> ({0, 1}));
  EXPECT_TRUE (nms3d ({}, 0.3f).empty ());
}

TEST (Nms3d, InvalidInputThrows)
{
  OrientedBox3D b = OrientedBox3D::fromYaw ({0, 0, 0}, 0.2f, {0.5f, 0.5f, 0.5f}, 1, 0.5f);
  OrientedBox3D nan_score = b;
  nan_score.score = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (nms3d ({b, nan_score}, 0.3f), InvalidInput);
  EXPECT_THROW (nms3d ({b}, std::numeric_limits<float>::quiet_NaN ()), InvalidInput);
  EXPECT_THROW (nms3d ({b}, -0.1f), InvalidInput);
  OrientedBox3D bad = b;
  bad.half_size.z () = -1.f;
  EXPECT_THROW (nms3d ({b, bad}, 0.3f), InvalidInput);
}

TEST (Nms3dPerClass, SameAsReferencePerLabel)
{
  std::mt19937 rng (pcl::dss::test::testSeed (24));
  for (int trial = 0; trial < 10; ++trial) {
    const auto boxes = randomScene (rng, 200, trial % 2 == 0);
    for (int top_k : {-1, 4}) {
      std::vector<int> expect;
      for (int label = 1; label <= 3; ++label) {
        std::vector<int> idx;
        std::vector<OrientedBox3D> sub;
        for (int i = 0; i < static_cast<int> (boxes.size ()); ++i)
          if (boxes[i].label == label) {
            idx.push_back (i);
            sub.push_back (boxes[i]);
          }
        for (int k : referenceNms (sub, 0.1f, top_k))
          expect.push_back (idx[k]);
      }
      std::sort (expect.begin (), expect.end (), [&] (int a, int b) {
        return boxes[a].score > boxes[b].score || (boxes[a].score == boxes[b].score && a < b);
      });
      EXPECT_EQ (nms3dPerClass (boxes, 0.1f, top_k), expect) << "trial " << trial;
    }
  }
}
