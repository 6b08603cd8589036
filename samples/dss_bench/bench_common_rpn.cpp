/*
 * pcl_dss: benchmarks of the RPN's anchor machinery in pcl_dss_common (empty anchors, labels, sampling, proposals)
 * at the paper's full size: 19 types on 53 x 53 x 26 positions (1,387,646 anchors), 20 ground truths.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchor_occupancy.h>
#include <pcl/dss/common/rpn_proposals.h>
#include <pcl/dss/common/rpn_targets.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

namespace {

using namespace pcl::dss;

constexpr float kRoomYaw = 0.3f;

/** A room-like scene in the upright frame: 20 gravity-aligned boxes (aligned with the room, sizes of indoor
 * furniture) standing on the floor, with points 1.5 cm apart on their top and the two sides facing the camera.
 * Floor and walls carry no points: the original removed their points before counting. */
struct Scene
{
  OrientedBox3DVector gt;
  std::vector<Eigen::Vector3f> points;

  Scene ()
  {
    std::mt19937 rng (5);
    std::uniform_real_distribution<float> ux (-2.2f, 2.2f), uy (1.0f, 5.0f), uw (0.1f, 0.45f), uh (0.2f, 0.7f);
    const Eigen::Matrix3f r = yawRotation (kRoomYaw);
    const float floor_z = -1.3f, step = 0.015f;
    auto face = [&] (const Eigen::Vector3f& o, const Eigen::Vector3f& e1, const Eigen::Vector3f& e2) {
      const int n1 = static_cast<int> (e1.norm () / step) + 1, n2 = static_cast<int> (e2.norm () / step) + 1;
      for (int i = 0; i < n1; ++i)
        for (int j = 0; j < n2; ++j)
          points.push_back (r * (o + e1 * (i / float (n1)) + e2 * (j / float (n2))));
    };
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3f h (uw (rng), uw (rng), uh (rng) * 0.5f + 0.1f);
      const Eigen::Vector3f c (ux (rng), uy (rng), floor_z + h.z ());
      gt.push_back (OrientedBox3D::fromYaw (r * c, kRoomYaw + (k % 2) * 1.5707963f, h, 1 + k % 19));
      const Eigen::Vector3f lo = c - h;
      face (lo + Eigen::Vector3f (0, 0, 2 * h.z ()), {2 * h.x (), 0, 0}, {0, 2 * h.y (), 0}); // top
      face (lo, {2 * h.x (), 0, 0}, {0, 0, 2 * h.z ()});                                      // front
      face (lo, {0, 2 * h.y (), 0}, {0, 0, 2 * h.z ()});                                      // side
    }
  }
};

const Scene&
scene ()
{
  static const Scene s;
  return s;
}

const EmptyAnchors&
sceneMask ()
{
  static const EmptyAnchors e = findEmptyAnchors (AnchorSet (), scene ().points, kRoomYaw);
  return e;
}

/** One thread and all of them, in milliseconds of wall and process CPU time (the CPU column then counts every
 * thread). */
void
threadArgs (benchmark::internal::Benchmark* b)
{
  b->ArgNames ({"threads"})->Arg (1)->Arg (0)->Unit (benchmark::kMillisecond)->MeasureProcessCPUTime ();
}

/** Point counts and the empty-anchor mask of the whole grid (arg: threads, 0 = all). */
void
BM_RpnEmptyAnchors (benchmark::State& state)
{
  const AnchorSet anchors;
  EmptyAnchorOptions o;
  o.threads = static_cast<int> (state.range (0));
  double removed = 0.0;
  for (auto _ : state) {
    const EmptyAnchors e = findEmptyAnchors (anchors, scene ().points, kRoomYaw, o);
    removed = e.removed_share;
    benchmark::DoNotOptimize (e.non_empty.data ());
  }
  state.counters["points"] = static_cast<double> (scene ().points.size ());
  state.counters["removed_share"] = removed;
}
BENCHMARK (BM_RpnEmptyAnchors)->Apply (threadArgs);

/** Label assignment of the non-empty anchors against 20 ground truths (arg: threads, 0 = all). */
void
BM_RpnAssignLabels (benchmark::State& state)
{
  const AnchorSet anchors;
  AnchorLabelOptions o;
  o.threads = static_cast<int> (state.range (0));
  std::size_t pos = 0;
  for (auto _ : state) {
    const AnchorLabels l = assignAnchorLabels (anchors, sceneMask ().non_empty, scene ().gt, kRoomYaw, o);
    pos = l.num_positive[0] + l.num_positive[1];
    benchmark::DoNotOptimize (l.label.data ());
  }
  state.counters["non_empty_share"] = 1.0 - sceneMask ().removed_share;
  state.counters["positives"] = static_cast<double> (pos);
}
BENCHMARK (BM_RpnAssignLabels)->Apply (threadArgs);

/** Sampling 256 anchors and writing both levels' targets into kept arrays. */
void
BM_RpnSampleTargets (benchmark::State& state)
{
  const AnchorSet anchors;
  const AnchorLabels l = assignAnchorLabels (anchors, sceneMask ().non_empty, scene ().gt, kRoomYaw);
  AnchorSampleOptions o;
  RpnTargets t; // reused as a trainer does: only the previous sample's entries are cleared
  for (auto _ : state) {
    ++o.seed;
    sampleRpnTargets (anchors, l, scene ().gt, kRoomYaw, o, t);
    benchmark::DoNotOptimize (t.level[1].bbox_target.data ());
  }
}
BENCHMARK (BM_RpnSampleTargets)->Unit (benchmark::kMillisecond)->MeasureProcessCPUTime ();

/** Proposals from random full-size head outputs: decode, NMS 0.35 per type (top 150), top 2000
 * (arg 0: threads, 0 = all; arg 1: 1 = the scene's non-empty mask, 0 = every anchor). */
void
BM_RpnDecodeProposals (benchmark::State& state)
{
  const AnchorSet anchors;
  const std::size_t P = anchors.positions ().prod ();
  std::mt19937 rng (9);
  std::uniform_real_distribution<float> up (0.f, 1.f);
  std::normal_distribution<float> off (0.f, 0.2f);
  std::vector<float> score[2], bbox[2];
  RpnHeadOutputs heads;
  for (int lv = 0; lv < 2; ++lv) {
    const std::size_t A = anchors.typesOfLevel (lv + 1).size ();
    score[lv].resize (2 * A * P);
    bbox[lv].resize (6 * A * P);
    for (std::size_t i = 0; i < A * P; ++i) {
      score[lv][A * P + i] = up (rng);
      score[lv][i] = 1.f - score[lv][A * P + i];
    }
    for (auto& v : bbox[lv])
      v = off (rng);
    heads.score[lv] = score[lv].data ();
    heads.bbox[lv] = bbox[lv].data ();
  }
  RpnProposalOptions o;
  o.threads = static_cast<int> (state.range (0));
  const std::vector<std::uint8_t> all;
  const std::vector<std::uint8_t>& mask = state.range (1) ? sceneMask ().non_empty : all;
  std::size_t n = 0;
  for (auto _ : state) {
    const RpnProposals r = decodeRpnProposals (anchors, heads, mask, kRoomYaw, o);
    n = r.boxes.size ();
    benchmark::DoNotOptimize (r.boxes.data ());
  }
  state.counters["proposals"] = static_cast<double> (n);
}
BENCHMARK (BM_RpnDecodeProposals)
    ->ArgNames ({"threads", "masked"})
    ->Args ({1, 1})
    ->Args ({0, 1})
    ->Args ({0, 0})
    ->Unit (benchmark::kMillisecond)
    ->MeasureProcessCPUTime ();

} // namespace
