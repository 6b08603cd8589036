/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/rpn_targets.h>

#include "box_geometry.h"
#include "omp_threads.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace pcl {
namespace dss {

namespace {

void
checkFlags (const AnchorSet& anchors, const std::vector<std::uint8_t>& non_empty, const char* where)
{
  if (!non_empty.empty () && non_empty.size () != anchors.numAnchors ())
    DSS_THROW (InvalidInput, where,
               "non-empty mask has " + std::to_string (non_empty.size ()) + " flags for "
                   + std::to_string (anchors.numAnchors ()) + " anchors");
}

/** Grid positions [lo, hi] along one axis whose anchors (centre first + stride i, half extent h) can overlap the
 * open interval (bmin, bmax): outside it the anchor's bounds are disjoint from the box's, so the IoU is 0. floor
 * and ceil keep the range conservative (at most one position more each side); the IoU decides there. */
void
overlapRange (double bmin, double bmax, double first, double stride, double h, int n, int& lo, int& hi)
{
  // clamped in double before the conversion: a box far outside the grid gives an empty range, never an overflow
  auto clampToGrid
      = [n] (double v) { return static_cast<int> (std::max (-1.0, std::min (static_cast<double> (n), v))); };
  lo = std::max (0, clampToGrid (std::floor ((bmin - h - first) / stride)));
  hi = std::min (n - 1, clampToGrid (std::ceil ((bmax + h - first) / stride)));
}

} // namespace

AnchorLabels
assignAnchorLabels (const AnchorSet& anchors, const std::vector<std::uint8_t>& non_empty, const OrientedBox3DVector& gt,
                    float room_yaw, const AnchorLabelOptions& options)
{
  static const char* where = "pcl::dss::assignAnchorLabels";
  checkFlags (anchors, non_empty, where);
  if (!std::isfinite (room_yaw))
    DSS_THROW (InvalidInput, where, "room yaw is not finite");
  const float thr[2] = {options.positive_iou_level1, options.positive_iou_level2};
  for (float v : {thr[0], thr[1], options.negative_iou})
    if (!(v >= 0.f && v <= 1.f))
      DSS_THROW (InvalidInput, where, "IoU thresholds must be in [0, 1] (got " + std::to_string (v) + ")");
  if (options.negative_iou > thr[0] || options.negative_iou > thr[1])
    DSS_THROW (InvalidInput, where, "the negative IoU threshold exceeds a positive one");
  // ground truths in the room frame, where the anchors are axis-aligned
  const Eigen::Affine3f to_room (yawRotation (room_yaw).transpose ());
  std::vector<detail::BoxGeometry> g (gt.size ());
  for (std::size_t i = 0; i < gt.size (); ++i) {
    detail::checkBoxForIoU (gt[i], where, static_cast<long> (i));
    if (!(gt[i].half_size.array () > 0.f).all ())
      DSS_THROW (InvalidInput, where, "box " + std::to_string (i) + ": half sizes must be > 0");
    g[i] = detail::makeGeometry (gt[i].transformed (to_room));
  }

  AnchorLabels r;
  const std::size_t na = anchors.numAnchors ();
  r.label.assign (na, AnchorLabels::kIgnore);
  r.max_iou.assign (na, 0.f);
  r.matched.assign (na, -1);
  const int nt = anchors.numTypes (), ng = static_cast<int> (gt.size ());
  std::vector<float> best_iou (static_cast<std::size_t> (nt) * ng, 0.f);
  std::vector<std::int64_t> best_idx (static_cast<std::size_t> (nt) * ng, -1);
  const Eigen::Vector3i& n = anchors.positions ();
  const Eigen::Vector3f& first = anchors.firstCenter ();
  const double s = anchors.stride ();

#pragma omp parallel for schedule(dynamic, 1) num_threads(detail::ompThreads(options.threads))
  for (int t = 0; t < nt; ++t) {
    OrientedBox3D a;
    a.half_size = 0.5f * anchors.types ()[t].size;
    const Eigen::Vector3d h = a.half_size.cast<double> ();
    for (int k = 0; k < ng; ++k) {
      const detail::BoxGeometry& b = g[k];
      int x0, x1, y0, y1, z0, z1;
      overlapRange (b.xmin, b.xmax, first.x (), s, h.x (), n.x (), x0, x1);
      overlapRange (b.ymin, b.ymax, first.y (), s, h.y (), n.y (), y0, y1);
      overlapRange (b.zmin, b.zmax, first.z (), s, h.z (), n.z (), z0, z1);
      float& bi = best_iou[static_cast<std::size_t> (t) * ng + k];
      std::int64_t& bx = best_idx[static_cast<std::size_t> (t) * ng + k];
      for (int ix = x0; ix <= x1; ++ix)
        for (int iy = y0; iy <= y1; ++iy)
          for (int iz = z0; iz <= z1; ++iz) {
            const std::size_t idx = anchors.index (t, ix, iy, iz);
            if (!non_empty.empty () && !non_empty[idx])
              continue;
            a.centroid = anchors.center (ix, iy, iz);
            const float v = static_cast<float> (detail::iou (detail::makeGeometry (a), b));
            if (v > r.max_iou[idx]) {
              r.max_iou[idx] = v;
              r.matched[idx] = k;
            }
            if (v > bi) {
              bi = v;
              bx = static_cast<std::int64_t> (idx);
            }
          }
    }
  }

  for (std::size_t idx = 0; idx < na; ++idx) {
    if (!non_empty.empty () && !non_empty[idx])
      continue;
    const int level = anchors.types ()[idx / anchors.positions ().prod ()].level;
    const float v = r.max_iou[idx];
    if (v > thr[level - 1])
      r.label[idx] = AnchorLabels::kPositive;
    else if (v < options.negative_iou)
      r.label[idx] = AnchorLabels::kNegative;
  }
  r.best_anchor.assign (gt.size (), -1);
  for (int k = 0; k < ng; ++k) {
    float bi = 0.f;
    for (int t = 0; t < nt; ++t) // lowest type on ties: within a type the lowest index already won
      if (best_iou[static_cast<std::size_t> (t) * ng + k] > bi) {
        bi = best_iou[static_cast<std::size_t> (t) * ng + k];
        r.best_anchor[k] = best_idx[static_cast<std::size_t> (t) * ng + k];
      }
    if (r.best_anchor[k] >= 0 && bi > options.best_anchor_min_iou)
      r.label[r.best_anchor[k]] = AnchorLabels::kPositive;
  }
  const std::size_t per_type = static_cast<std::size_t> (anchors.positions ().prod ());
  for (std::size_t idx = 0; idx < na; ++idx) {
    const int lv = anchors.types ()[idx / per_type].level - 1;
    r.num_positive[lv] += r.label[idx] == AnchorLabels::kPositive;
    r.num_negative[lv] += r.label[idx] == AnchorLabels::kNegative;
  }
  return r;
}

namespace {

/** Uniform integer in [0, n) from \a rng by rejection (the same on every platform, unlike
 * std::uniform_int_distribution). */
std::uint64_t
uniformBelow (std::mt19937_64& rng, std::uint64_t n)
{
  const std::uint64_t limit = std::mt19937_64::max () - std::mt19937_64::max () % n;
  std::uint64_t x;
  do
    x = rng ();
  while (x >= limit);
  return x % n;
}

/** \a k elements of \a v drawn uniformly without replacement (partial Fisher-Yates), returned ascending. */
std::vector<std::int64_t>
drawWithoutReplacement (std::vector<std::int64_t> v, std::size_t k, std::mt19937_64& rng)
{
  k = std::min (k, v.size ());
  for (std::size_t i = 0; i < k; ++i)
    std::swap (v[i], v[i + uniformBelow (rng, v.size () - i)]);
  v.resize (k);
  std::sort (v.begin (), v.end ());
  return v;
}

} // namespace

RpnTargets
sampleRpnTargets (const AnchorSet& anchors, const AnchorLabels& labels, const OrientedBox3DVector& gt, float room_yaw,
                  const AnchorSampleOptions& options)
{
  RpnTargets r;
  sampleRpnTargets (anchors, labels, gt, room_yaw, options, r);
  return r;
}

void
sampleRpnTargets (const AnchorSet& anchors, const AnchorLabels& labels, const OrientedBox3DVector& gt, float room_yaw,
                  const AnchorSampleOptions& options, RpnTargets& r)
{
  static const char* where = "pcl::dss::sampleRpnTargets";
  const std::size_t na = anchors.numAnchors ();
  if (labels.label.size () != na || labels.matched.size () != na)
    DSS_THROW (InvalidInput, where,
               "labels cover " + std::to_string (labels.label.size ()) + " anchors, the anchor set has "
                   + std::to_string (na));
  if (options.anchors_per_image < 0)
    DSS_THROW (InvalidInput, where, "anchors_per_image must be >= 0");
  if (!(options.positive_fraction >= 0.f && options.positive_fraction <= 1.f))
    DSS_THROW (InvalidInput, where, "positive_fraction must be in [0, 1]");
  std::vector<std::int64_t> pos, neg;
  for (std::size_t i = 0; i < na; ++i) {
    if (labels.label[i] == AnchorLabels::kPositive) {
      if (labels.matched[i] < 0 || static_cast<std::size_t> (labels.matched[i]) >= gt.size ())
        DSS_THROW (InvalidInput, where,
                   "positive anchor " + std::to_string (i) + " has no ground truth among the "
                       + std::to_string (gt.size ()) + " given");
      pos.push_back (static_cast<std::int64_t> (i));
    } else if (labels.label[i] == AnchorLabels::kNegative)
      neg.push_back (static_cast<std::int64_t> (i));
  }

  // type -> (level slot, index within the level); arrays sized (and zeroed) when they do not fit this set
  const std::size_t P = static_cast<std::size_t> (anchors.positions ().prod ());
  std::vector<int> slot_of (anchors.numTypes ());
  auto locate = [&] (std::int64_t idx, RpnLevelTargets*& L, std::size_t& a, std::size_t& p) {
    const int t = static_cast<int> (idx / static_cast<std::int64_t> (P));
    L = &r.level[anchors.types ()[t].level - 1];
    a = slot_of[t];
    p = static_cast<std::size_t> (idx) % P;
  };
  bool fits = true;
  for (int lv = 1; lv <= 2; ++lv) {
    const std::vector<int> types = anchors.typesOfLevel (lv);
    const RpnLevelTargets& L = r.level[lv - 1];
    fits = fits && L.level == lv && L.num_types == static_cast<int> (types.size ()) && L.positions == P
           && L.label.size () == types.size () * P && L.label_weight.size () == types.size () * P
           && L.bbox_target.size () == 6 * types.size () * P && L.bbox_weight.size () == 6 * types.size () * P;
    for (std::size_t a = 0; a < types.size (); ++a)
      slot_of[types[a]] = static_cast<int> (a);
  }
  for (const std::int64_t i : r.positives)
    fits = fits && i >= 0 && static_cast<std::size_t> (i) < na;
  for (const std::int64_t i : r.negatives)
    fits = fits && i >= 0 && static_cast<std::size_t> (i) < na;
  if (fits) { // clear what the previous sample wrote
    for (const auto* list : {&r.positives, &r.negatives})
      for (const std::int64_t i : *list) {
        RpnLevelTargets* L;
        std::size_t a, p;
        locate (i, L, a, p);
        L->label[a * P + p] = L->label_weight[a * P + p] = 0.f;
        for (std::size_t k = 0; k < 6; ++k)
          L->bbox_target[(6 * a + k) * P + p] = L->bbox_weight[(6 * a + k) * P + p] = 0.f;
      }
  } else {
    for (int lv = 1; lv <= 2; ++lv) {
      const std::size_t A = anchors.typesOfLevel (lv).size ();
      RpnLevelTargets& L = r.level[lv - 1];
      L.level = lv;
      L.num_types = static_cast<int> (A);
      L.positions = P;
      L.label.assign (A * P, 0.f);
      L.label_weight.assign (A * P, 0.f);
      L.bbox_target.assign (6 * A * P, 0.f);
      L.bbox_weight.assign (6 * A * P, 0.f);
    }
  }

  const std::size_t total = static_cast<std::size_t> (options.anchors_per_image);
  const std::size_t max_pos = static_cast<std::size_t> (std::floor (options.positive_fraction * total));
  std::mt19937_64 rng (options.seed);
  r.positives = drawWithoutReplacement (std::move (pos), max_pos, rng);
  r.negatives = drawWithoutReplacement (std::move (neg), total - r.positives.size (), rng);
  for (const std::int64_t i : r.negatives) {
    RpnLevelTargets* L;
    std::size_t a, p;
    locate (i, L, a, p);
    L->label_weight[a * P + p] = 1.f;
  }
  for (const std::int64_t i : r.positives) {
    RpnLevelTargets* L;
    std::size_t a, p;
    locate (i, L, a, p);
    L->label_weight[a * P + p] = 1.f;
    L->label[a * P + p] = 1.f;
    const Eigen::Matrix<float, 6, 1> d
        = AnchorSet::encode (anchors.box (static_cast<std::size_t> (i), room_yaw), gt[labels.matched[i]]);
    for (std::size_t k = 0; k < 6; ++k) {
      L->bbox_target[(6 * a + k) * P + p] = d[k];
      L->bbox_weight[(6 * a + k) * P + p] = 1.f;
    }
  }
}

} // namespace dss
} // namespace pcl
