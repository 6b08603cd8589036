/*
 * pcl_dss: tests of the PCL-free 3D Selective Search core (hierarchical_grouping.h) against brute-force
 * references. SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/segmentation/hierarchical_grouping.h>

#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

using namespace pcl::dss;

namespace {

/** A random scene on a small image: Voronoi cells of random seeds as segments, some pixels unlabelled, per
 * segment a random colour and a random point cloud patch. */
struct RandomScene
{
  LabelImage img;
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgb;
};

RandomScene
randomScene (std::mt19937& rng, int w, int h, int segments, float hole_share)
{
  RandomScene s;
  s.img.width = w;
  s.img.height = h;
  std::uniform_real_distribution<float> uni (0.f, 1.f);
  std::vector<Eigen::Vector2f> seeds;
  for (int k = 0; k < segments; ++k)
    seeds.emplace_back (uni (rng) * w, uni (rng) * h);
  std::vector<Eigen::Vector3f> centre, extent;
  std::vector<Eigen::Vector3i> colour;
  for (int k = 0; k < segments; ++k) {
    centre.emplace_back (4.f * uni (rng) - 2.f, 1.f + 4.f * uni (rng), 2.f * uni (rng) - 1.5f);
    extent.emplace_back (0.05f + 0.6f * uni (rng), 0.05f + 0.6f * uni (rng), 0.05f + 0.6f * uni (rng));
    colour.emplace_back (static_cast<int> (255 * uni (rng)), static_cast<int> (255 * uni (rng)),
                         static_cast<int> (255 * uni (rng)));
  }
  s.img.labels.assign (static_cast<std::size_t> (w * h), -1);
  s.xyz.assign (static_cast<std::size_t> (3 * w * h), std::numeric_limits<float>::quiet_NaN ());
  s.rgb.assign (static_cast<std::size_t> (3 * w * h), 0);
  std::set<int> used;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (uni (rng) < hole_share)
        continue;
      int best = 0;
      for (int k = 1; k < segments; ++k)
        if ((seeds[k] - Eigen::Vector2f (u, v)).squaredNorm () < (seeds[best] - Eigen::Vector2f (u, v)).squaredNorm ())
          best = k;
      const std::size_t i = static_cast<std::size_t> (v) * w + u;
      s.img.labels[i] = best;
      used.insert (best);
      for (int c = 0; c < 3; ++c) {
        s.xyz[3 * i + c] = centre[best][c] + extent[best][c] * (uni (rng) - 0.5f);
        s.rgb[3 * i + c]
            = static_cast<std::uint8_t> (std::clamp (colour[best][c] + static_cast<int> (60 * uni (rng)) - 30, 0, 255));
      }
    }
  // compact labels to 0..n-1 (a Voronoi cell may have lost all its pixels to holes)
  std::map<int, int> remap;
  for (const int l : used)
    remap[l] = static_cast<int> (remap.size ());
  for (int& l : s.img.labels)
    if (l >= 0)
      l = remap[l];
  s.img.num_labels = static_cast<int> (remap.size ());
  return s;
}

/** Brute-force adjacency: every pixel pair. */
std::set<std::pair<int, int>>
bruteAdjacency (const LabelImage& img, int radius)
{
  std::set<std::pair<int, int>> out;
  const int n = img.width * img.height;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = img.labels[static_cast<std::size_t> (i)], b = img.labels[static_cast<std::size_t> (j)];
      if (a < 0 || b < 0 || a == b)
        continue;
      if (std::abs (i % img.width - j % img.width) <= radius && std::abs (i / img.width - j / img.width) <= radius)
        out.emplace (std::min (a, b), std::max (a, b));
    }
  return out;
}

/** Brute-force features of a set of segments, straight from the pixels. */
struct BruteRegion
{
  long long pixels = 0;
  std::vector<long long> hist;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant (1e30), hi = Eigen::Vector3d::Constant (-1e30);
};

BruteRegion
bruteFeatures (const RandomScene& s, const std::set<int>& segs, int bins)
{
  BruteRegion r;
  r.hist.assign (static_cast<std::size_t> (3 * bins), 0);
  for (std::size_t i = 0; i < s.img.labels.size (); ++i) {
    if (!segs.count (s.img.labels[i]))
      continue;
    ++r.pixels;
    for (int c = 0; c < 3; ++c) {
      r.lo[c] = std::min<double> (r.lo[c], s.xyz[3 * i + c]);
      r.hi[c] = std::max<double> (r.hi[c], s.xyz[3 * i + c]);
      ++r.hist[static_cast<std::size_t> (c * bins + s.rgb[3 * i + c] * bins / 256)];
    }
  }
  return r;
}

double
boxVolume (const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
{
  return (hi - lo).prod ();
}

/** Brute-force hierarchical grouping: recompute everything from the pixels at every step. Returns the merges.
 */
std::vector<std::pair<int, int>>
bruteGrouping (const RandomScene& s, const SimilarityWeights& w, int bins, int radius)
{
  const int n = s.img.num_labels;
  const auto adj0 = bruteAdjacency (s.img, radius);
  std::vector<std::set<int>> members;
  for (int k = 0; k < n; ++k)
    members.push_back ({k});
  std::set<int> all;
  for (int k = 0; k < n; ++k)
    all.insert (k);
  const BruteRegion scene = bruteFeatures (s, all, bins);
  const double scene_vol = boxVolume (scene.lo, scene.hi);
  std::vector<int> alive;
  for (int k = 0; k < n; ++k)
    alive.push_back (k);
  std::vector<std::pair<int, int>> merges;
  for (;;) {
    double best = -1.0;
    int ba = -1, bb = -1;
    for (std::size_t x = 0; x < alive.size (); ++x)
      for (std::size_t y = x + 1; y < alive.size (); ++y) {
        const int a = alive[x], b = alive[y];
        bool adjacent = false;
        for (const int sa : members[static_cast<std::size_t> (a)])
          for (const int sb : members[static_cast<std::size_t> (b)])
            adjacent = adjacent || adj0.count ({std::min (sa, sb), std::max (sa, sb)});
        if (!adjacent)
          continue;
        const BruteRegion ra = bruteFeatures (s, members[static_cast<std::size_t> (a)], bins);
        const BruteRegion rb = bruteFeatures (s, members[static_cast<std::size_t> (b)], bins);
        double col = 0.0;
        for (std::size_t k = 0; k < ra.hist.size (); ++k)
          col += std::min (static_cast<double> (ra.hist[k]) / ra.pixels, static_cast<double> (rb.hist[k]) / rb.pixels);
        col /= 3.0;
        const double size = 1.0 - static_cast<double> (ra.pixels + rb.pixels) / scene.pixels;
        const double va = boxVolume (ra.lo, ra.hi), vb = boxVolume (rb.lo, rb.hi);
        const double vab = boxVolume (ra.lo.cwiseMin (rb.lo), ra.hi.cwiseMax (rb.hi));
        const double vol = std::clamp (1.0 - (va + vb) / scene_vol, 0.0, 1.0);
        const double fill = std::clamp (1.0 - (vab - va - vb) / scene_vol, 0.0, 1.0);
        const double sim = w.color * col + w.size * size + w.volume * vol + w.fill * fill;
        if (sim > best) { // strict: the first (smallest) pair wins ties, as documented
          best = sim;
          ba = a;
          bb = b;
        }
      }
    if (ba < 0)
      break;
    const int t = static_cast<int> (members.size ());
    std::set<int> m = members[static_cast<std::size_t> (ba)];
    m.insert (members[static_cast<std::size_t> (bb)].begin (), members[static_cast<std::size_t> (bb)].end ());
    members.push_back (m);
    merges.emplace_back (ba, bb);
    alive.erase (std::remove_if (alive.begin (), alive.end (), [&] (int x) { return x == ba || x == bb; }),
                 alive.end ());
    alive.push_back (t); // the largest index: pair order (x < y) stays the index order
  }
  return merges;
}

} // namespace

TEST (RegionAdjacency, MatchesBruteForceOnRandomImages)
{
  std::mt19937 rng (test::testSeed ());
  for (int trial = 0; trial < 12; ++trial) {
    const RandomScene s = randomScene (rng, 17 + trial, 11 + trial / 2, 3 + trial, 0.05f * (trial % 5));
    for (int radius = 1; radius <= 3; ++radius) {
      const auto fast = regionAdjacency (s.img, radius);
      const auto ref = bruteAdjacency (s.img, radius);
      const std::set<std::pair<int, int>> fast_set (fast.begin (), fast.end ());
      EXPECT_EQ (fast_set, ref) << "trial " << trial << " radius " << radius;
      EXPECT_TRUE (std::is_sorted (fast.begin (), fast.end ()));
      EXPECT_EQ (fast.size (), ref.size ()) << "duplicates";
    }
  }
}

TEST (RegionAdjacency, RejectsMalformedImages)
{
  LabelImage img;
  img.width = 3;
  img.height = 2;
  img.num_labels = 2;
  img.labels = {0, 1, 0};
  EXPECT_THROW (regionAdjacency (img), InvalidInput);
  img.labels = {0, 1, 0, 2, 1, 0};
  EXPECT_THROW (regionAdjacency (img), InvalidInput); // label 2 >= num_labels
  img.labels = {0, 1, 0, 1, 1, 0};
  EXPECT_THROW (regionAdjacency (img, 0), InvalidInput);
  EXPECT_EQ (regionAdjacency (img).size (), 1u);
}

TEST (HierarchicalGrouping, MatchesBruteForceUnderEveryWeighting)
{
  std::mt19937 rng (test::testSeed () + 1);
  const int bins = 8;
  for (int trial = 0; trial < 4; ++trial) {
    const RandomScene s = randomScene (rng, 20, 14, 9 + 2 * trial, 0.1f);
    const auto initial = computeInitialRegions (s.img, s.xyz.data (), s.rgb.data (), bins);
    ASSERT_EQ (static_cast<int> (initial.size ()), s.img.num_labels);
    const auto adjacency = regionAdjacency (s.img, 1);
    const GroupingScene scene = groupingScene (initial);
    for (const SimilarityWeights& w : defaultWeightings ()) {
      const auto regions = groupRegions (initial, adjacency, w, scene);
      const auto ref = bruteGrouping (s, w, bins, 1);
      ASSERT_EQ (regions.size (), initial.size () + ref.size ()) << "trial " << trial;
      for (std::size_t k = 0; k < ref.size (); ++k) {
        const GroupingRegion& r = regions[initial.size () + k];
        EXPECT_EQ (std::make_pair (r.child_a, r.child_b), ref[k]) << "trial " << trial << " merge " << k;
        // the merged region's features equal the ones recomputed from its pixels
        const std::set<int> segs (r.segments.begin (), r.segments.end ());
        const BruteRegion b = bruteFeatures (s, segs, bins);
        EXPECT_EQ (r.pixels, b.pixels);
        for (int c = 0; c < 3; ++c) {
          EXPECT_EQ (r.min_pt[c], static_cast<float> (b.lo[c]));
          EXPECT_EQ (r.max_pt[c], static_cast<float> (b.hi[c]));
        }
        for (std::size_t q = 0; q < b.hist.size (); ++q)
          EXPECT_EQ (r.histogram[q], static_cast<float> (b.hist[q]));
      }
    }
  }
}

TEST (HierarchicalGrouping, ConnectedImageEndsInOneRegionCoveringEverything)
{
  std::mt19937 rng (test::testSeed () + 2);
  const RandomScene s = randomScene (rng, 30, 20, 15, 0.f);
  const auto initial = computeInitialRegions (s.img, s.xyz.data (), s.rgb.data (), 25);
  const auto regions = groupRegions (initial, regionAdjacency (s.img), SimilarityWeights (), groupingScene (initial));
  ASSERT_EQ (regions.size (), 2 * initial.size () - 1);
  EXPECT_EQ (regions.back ().segments.size (), initial.size ());
  EXPECT_EQ (regions.back ().pixels, 30 * 20);
  EXPECT_THROW (
      groupRegions (initial, {{0, static_cast<int> (initial.size ())}}, SimilarityWeights (), groupingScene (initial)),
      InvalidInput);
}

TEST (RegionBoxes, ContainTheirPointsAndFloorBoxesReachTheFloor)
{
  std::mt19937 rng (test::testSeed () + 3);
  std::uniform_real_distribution<float> uni (-0.7f, 0.7f);
  for (int trial = 0; trial < 5; ++trial) {
    const RandomScene s0 = randomScene (rng, 24, 16, 10, 0.1f);
    const float yaw = uni (rng);
    const float floor_z = -1.6f;
    // the scene's points are upright; the regions are built from their room-frame coordinates
    std::vector<float> room (s0.xyz.size ());
    for (std::size_t i = 0; i < s0.img.labels.size (); ++i) {
      const Eigen::Vector3f r
          = uprightToRoom (Eigen::Vector3f (s0.xyz[3 * i], s0.xyz[3 * i + 1], s0.xyz[3 * i + 2]), yaw);
      room[3 * i] = r.x (), room[3 * i + 1] = r.y (), room[3 * i + 2] = r.z ();
    }
    const auto initial = computeInitialRegions (s0.img, room.data (), s0.rgb.data (), 25);
    const auto regions
        = groupRegions (initial, regionAdjacency (s0.img), SimilarityWeights (), groupingScene (initial));
    for (const GroupingRegion& r : regions) {
      const auto [tight, floor] = regionBoxes (r, yaw, floor_z, 0.02f);
      ASSERT_TRUE (tight.isGravityAligned (1e-5f));
      EXPECT_NEAR (std::remainder (tight.yaw () - yaw, 2.0 * M_PI), 0.0, 1e-5);
      const std::set<int> segs (r.segments.begin (), r.segments.end ());
      float top = -1e30f, bottom = 1e30f;
      for (std::size_t i = 0; i < s0.img.labels.size (); ++i)
        if (segs.count (s0.img.labels[i])) {
          const Eigen::Vector3f p (s0.xyz[3 * i], s0.xyz[3 * i + 1], s0.xyz[3 * i + 2]);
          EXPECT_TRUE (tight.contains (p, 1e-4f)) << "trial " << trial;
          EXPECT_TRUE (floor.contains (p, 1e-4f));
          top = std::max (top, p.z ());
          bottom = std::min (bottom, p.z ());
        }
      // down to the floor, or to the region's bottom where that lies lower
      EXPECT_NEAR (floor.centroid.z () - floor.half_size.z (), std::min (bottom, floor_z), 1e-4f);
      EXPECT_NEAR (floor.centroid.z () + floor.half_size.z (), top, 1e-4f);
      EXPECT_NEAR (tight.centroid.z () + tight.half_size.z (), top, 1e-4f);
      // extents thinner than the minimum size are grown to it
      EXPECT_GE (tight.half_size.minCoeff (), 0.01f - 1e-6f);
    }
  }
}

TEST (RemoveDuplicateBoxes, NoKeptPairAboveThresholdAndSameAsGreedyReference)
{
  std::mt19937 rng (test::testSeed () + 4);
  std::uniform_real_distribution<float> uni (0.f, 1.f);
  const float yaw = 0.3f;
  std::vector<OrientedBox3D> boxes;
  for (int k = 0; k < 300; ++k) {
    // clusters of near-identical boxes plus random ones; yaw + k * 90 degrees
    const Eigen::Vector3f c (std::floor (uni (rng) * 4.f), std::floor (uni (rng) * 3.f), 0.f);
    const Eigen::Vector3f jitter = 0.03f * Eigen::Vector3f (uni (rng), uni (rng), uni (rng));
    const Eigen::Vector3f half (0.3f + 0.05f * uni (rng), 0.4f + 0.05f * uni (rng), 0.5f);
    boxes.push_back (OrientedBox3D::fromYaw (c + jitter, yaw + static_cast<float> (M_PI / 2) * (k % 3), half));
  }
  const std::vector<int> keep = removeDuplicateBoxes (boxes, yaw, 0.9f);
  // reference: greedy in the given order with the exact IoU
  std::vector<int> ref;
  for (int i = 0; i < static_cast<int> (boxes.size ()); ++i) {
    bool dup = false;
    for (const int j : ref)
      dup = dup || iou3d (boxes[static_cast<std::size_t> (i)], boxes[static_cast<std::size_t> (j)]) > 0.9f;
    if (!dup)
      ref.push_back (i);
  }
  EXPECT_EQ (keep, ref);
  EXPECT_LT (keep.size (), boxes.size ());
  for (std::size_t a = 0; a < keep.size (); ++a)
    for (std::size_t b = a + 1; b < keep.size (); ++b)
      EXPECT_LE (iou3d (boxes[static_cast<std::size_t> (keep[a])], boxes[static_cast<std::size_t> (keep[b])]), 0.9f);
  // the limit keeps a prefix
  const std::vector<int> few = removeDuplicateBoxes (boxes, yaw, 0.9f, 7);
  ASSERT_EQ (few.size (), 7u);
  EXPECT_TRUE (std::equal (few.begin (), few.end (), keep.begin ()));
  // a box not aligned with the room is refused
  boxes.push_back (OrientedBox3D::fromYaw (Eigen::Vector3f::Zero (), yaw + 0.2f, Eigen::Vector3f::Constant (0.5f)));
  EXPECT_THROW (removeDuplicateBoxes (boxes, yaw, 0.9f), InvalidInput);
}

TEST (RankRegions, IsADeterministicPermutationFavouringLateMerges)
{
  std::vector<std::vector<GroupingRegion>> h (3);
  for (std::size_t k = 0; k < h.size (); ++k)
    h[k].resize (40 + 10 * k);
  const auto a = rankRegions (h, 5), b = rankRegions (h, 5), c = rankRegions (h, 6);
  EXPECT_EQ (a, b);
  EXPECT_NE (a, c);
  std::set<std::pair<int, int>> seen (a.begin (), a.end ());
  EXPECT_EQ (seen.size (), 40u + 50u + 60u);
  // value = (M - i) * r with r in (0, 1]: on average the last regions (large, late merges) come first
  double mean_rank_late = 0.0, mean_rank_early = 0.0;
  for (std::size_t r = 0; r < a.size (); ++r) {
    const int m = static_cast<int> (h[static_cast<std::size_t> (a[r].first)].size ());
    if (a[r].second >= m - 10)
      mean_rank_late += static_cast<double> (r);
    if (a[r].second < 10)
      mean_rank_early += static_cast<double> (r);
  }
  EXPECT_LT (mean_rank_late, mean_rank_early);
}
