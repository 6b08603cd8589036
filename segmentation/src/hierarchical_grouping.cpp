/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/segmentation/hierarchical_grouping.h>

#include <pcl/dss/common/error.h>
#include <pcl/dss/common/nms.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <random>
#include <set>
#include <tuple>

namespace pcl {
namespace dss {

namespace {

void
checkLabelImage (const LabelImage& img, const char* where)
{
  if (img.width < 0 || img.height < 0
      || img.labels.size () != static_cast<std::size_t> (img.width) * static_cast<std::size_t> (img.height))
    DSS_THROW (InvalidInput, where,
               "label image of " + std::to_string (img.width) + " x " + std::to_string (img.height) + " has "
                   + std::to_string (img.labels.size ()) + " labels");
  if (img.num_labels < 0)
    DSS_THROW (InvalidInput, where, "negative number of labels");
  for (const int l : img.labels)
    if (l < -1 || l >= img.num_labels)
      DSS_THROW (InvalidInput, where,
                 "label " + std::to_string (l) + " outside -1.." + std::to_string (img.num_labels - 1));
}

} // namespace

std::vector<SimilarityWeights>
defaultWeightings ()
{
  return {{1.f, 0.f, 0.f, 0.f}, {0.f, 1.f, 0.f, 0.f}, {0.f, 0.f, 1.f, 0.f}, {0.f, 0.f, 0.f, 1.f}, {1.f, 1.f, 1.f, 1.f}};
}

double
GroupingRegion::volume () const
{
  if (pixels <= 0 || !(max_pt.array () >= min_pt.array ()).all ())
    return 0.0;
  const Eigen::Vector3d e = (max_pt - min_pt).cast<double> ();
  return e.x () * e.y () * e.z ();
}

std::vector<std::pair<int, int>>
regionAdjacency (const LabelImage& img, int radius)
{
  static const char* where = "pcl::dss::regionAdjacency";
  checkLabelImage (img, where);
  if (radius < 1)
    DSS_THROW (InvalidInput, where, "radius " + std::to_string (radius) + " (need >= 1)");
  std::vector<std::pair<int, int>> pairs;
  const int w = img.width, h = img.height;
  // each unordered pixel pair once: the neighbours after (u, v) in scan order within the window
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int a = img.at (u, v);
      if (a < 0)
        continue;
      for (int dv = 0; dv <= radius && v + dv < h; ++dv)
        for (int du = (dv == 0 ? 1 : -radius); du <= radius; ++du) {
          const int uu = u + du;
          if (uu < 0 || uu >= w)
            continue;
          const int b = img.at (uu, v + dv);
          if (b < 0 || b == a)
            continue;
          pairs.emplace_back (std::min (a, b), std::max (a, b));
        }
      // keep memory bounded on large images: compact now and then
      if (pairs.size () > (1u << 20)) {
        std::sort (pairs.begin (), pairs.end ());
        pairs.erase (std::unique (pairs.begin (), pairs.end ()), pairs.end ());
      }
    }
  std::sort (pairs.begin (), pairs.end ());
  pairs.erase (std::unique (pairs.begin (), pairs.end ()), pairs.end ());
  return pairs;
}

std::vector<GroupingRegion>
computeInitialRegions (const LabelImage& img, const float* room_xyz, const std::uint8_t* rgb, int bins)
{
  static const char* where = "pcl::dss::computeInitialRegions";
  checkLabelImage (img, where);
  if (bins < 1 || bins > 256)
    DSS_THROW (InvalidInput, where, "bins " + std::to_string (bins) + " (need 1..256)");
  if (!room_xyz && !img.labels.empty ())
    DSS_THROW (InvalidInput, where, "no points");
  std::vector<GroupingRegion> regions (static_cast<std::size_t> (img.num_labels));
  for (std::size_t k = 0; k < regions.size (); ++k) {
    regions[k].histogram.assign (static_cast<std::size_t> (3 * bins), 0.f);
    regions[k].segments = {static_cast<int> (k)};
  }
  for (std::size_t i = 0; i < img.labels.size (); ++i) {
    const int l = img.labels[i];
    if (l < 0)
      continue;
    const Eigen::Vector3f p (room_xyz[3 * i], room_xyz[3 * i + 1], room_xyz[3 * i + 2]);
    if (!p.allFinite ())
      DSS_THROW (InvalidInput, where,
                 "pixel " + std::to_string (i) + " has label " + std::to_string (l) + " but no finite point");
    GroupingRegion& r = regions[static_cast<std::size_t> (l)];
    ++r.pixels;
    r.min_pt = r.min_pt.cwiseMin (p);
    r.max_pt = r.max_pt.cwiseMax (p);
    for (int c = 0; c < 3; ++c) {
      const int value = rgb ? rgb[3 * i + c] : 128;
      r.histogram[static_cast<std::size_t> (c * bins + value * bins / 256)] += 1.f;
    }
  }
  return regions;
}

GroupingScene
groupingScene (const std::vector<GroupingRegion>& initial)
{
  GroupingScene s;
  GroupingRegion all;
  for (const GroupingRegion& r : initial) {
    if (r.pixels <= 0)
      continue;
    s.pixels += r.pixels;
    all.pixels += r.pixels;
    all.min_pt = all.min_pt.cwiseMin (r.min_pt);
    all.max_pt = all.max_pt.cwiseMax (r.max_pt);
  }
  s.volume = all.volume ();
  return s;
}

double
regionSimilarity (const GroupingRegion& a, const GroupingRegion& b, const SimilarityWeights& w,
                  const GroupingScene& scene)
{
  double s = 0.0;
  if (w.color != 0.f && a.pixels > 0 && b.pixels > 0 && a.histogram.size () == b.histogram.size ()) {
    double inter = 0.0;
    for (std::size_t k = 0; k < a.histogram.size (); ++k)
      inter += std::min (static_cast<double> (a.histogram[k]) / a.pixels,
                         static_cast<double> (b.histogram[k]) / b.pixels);
    s += w.color * (inter / 3.0);
  }
  if (w.size != 0.f && scene.pixels > 0)
    s += w.size * (1.0 - static_cast<double> (a.pixels + b.pixels) / static_cast<double> (scene.pixels));
  const bool vol = w.volume != 0.f || w.fill != 0.f;
  if (vol && scene.volume > 0.0) {
    const double va = a.volume (), vb = b.volume ();
    if (w.volume != 0.f)
      s += w.volume * std::clamp (1.0 - (va + vb) / scene.volume, 0.0, 1.0);
    if (w.fill != 0.f) {
      GroupingRegion u;
      u.pixels = a.pixels + b.pixels;
      u.min_pt = a.min_pt.cwiseMin (b.min_pt);
      u.max_pt = a.max_pt.cwiseMax (b.max_pt);
      s += w.fill * std::clamp (1.0 - (u.volume () - va - vb) / scene.volume, 0.0, 1.0);
    }
  }
  return s;
}

GroupingRegion
mergeRegions (const GroupingRegion& a, const GroupingRegion& b)
{
  GroupingRegion m;
  m.pixels = a.pixels + b.pixels;
  m.histogram = a.histogram;
  if (m.histogram.size () < b.histogram.size ())
    m.histogram.resize (b.histogram.size (), 0.f);
  for (std::size_t k = 0; k < b.histogram.size (); ++k)
    m.histogram[k] += b.histogram[k];
  m.min_pt = a.min_pt.cwiseMin (b.min_pt);
  m.max_pt = a.max_pt.cwiseMax (b.max_pt);
  m.segments.reserve (a.segments.size () + b.segments.size ());
  std::merge (a.segments.begin (), a.segments.end (), b.segments.begin (), b.segments.end (),
              std::back_inserter (m.segments));
  return m;
}

std::vector<GroupingRegion>
groupRegions (const std::vector<GroupingRegion>& initial, const std::vector<std::pair<int, int>>& adjacency,
              const SimilarityWeights& weights, const GroupingScene& scene)
{
  static const char* where = "pcl::dss::groupRegions";
  const int n = static_cast<int> (initial.size ());
  std::vector<GroupingRegion> regions (initial);
  regions.reserve (initial.size () * 2);
  std::vector<std::set<int>> neighbours (initial.size ());
  for (const auto& [a, b] : adjacency) {
    if (a < 0 || b < 0 || a >= n || b >= n)
      DSS_THROW (InvalidInput, where,
                 "adjacency pair (" + std::to_string (a) + ", " + std::to_string (b) + ") outside 0.."
                     + std::to_string (n - 1));
    if (a == b)
      continue;
    neighbours[static_cast<std::size_t> (a)].insert (b);
    neighbours[static_cast<std::size_t> (b)].insert (a);
  }
  std::vector<char> alive (initial.size (), 1);

  // max-heap on similarity; ties: smaller (a, b) first
  using Entry = std::tuple<double, int, int>;
  auto worse = [] (const Entry& x, const Entry& y) {
    if (std::get<0> (x) != std::get<0> (y))
      return std::get<0> (x) < std::get<0> (y);
    if (std::get<1> (x) != std::get<1> (y))
      return std::get<1> (x) > std::get<1> (y);
    return std::get<2> (x) > std::get<2> (y);
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype (worse)> heap (worse);
  for (int a = 0; a < n; ++a)
    for (const int b : neighbours[static_cast<std::size_t> (a)])
      if (a < b)
        heap.emplace (regionSimilarity (regions[static_cast<std::size_t> (a)], regions[static_cast<std::size_t> (b)],
                                        weights, scene),
                      a, b);
  while (!heap.empty ()) {
    const auto [sim, a, b] = heap.top ();
    heap.pop ();
    (void)sim;
    if (!alive[static_cast<std::size_t> (a)] || !alive[static_cast<std::size_t> (b)])
      continue;
    const int t = static_cast<int> (regions.size ());
    GroupingRegion m = mergeRegions (regions[static_cast<std::size_t> (a)], regions[static_cast<std::size_t> (b)]);
    m.child_a = a;
    m.child_b = b;
    regions.push_back (std::move (m));
    alive[static_cast<std::size_t> (a)] = 0;
    alive[static_cast<std::size_t> (b)] = 0;
    alive.push_back (1);
    std::set<int> nb;
    for (const int x : neighbours[static_cast<std::size_t> (a)])
      if (x != b && alive[static_cast<std::size_t> (x)])
        nb.insert (x);
    for (const int x : neighbours[static_cast<std::size_t> (b)])
      if (x != a && alive[static_cast<std::size_t> (x)])
        nb.insert (x);
    neighbours[static_cast<std::size_t> (a)].clear ();
    neighbours[static_cast<std::size_t> (b)].clear ();
    for (const int x : nb) {
      auto& nx = neighbours[static_cast<std::size_t> (x)];
      nx.erase (a);
      nx.erase (b);
      nx.insert (t);
      heap.emplace (regionSimilarity (regions[static_cast<std::size_t> (x)], regions.back (), weights, scene), x, t);
    }
    neighbours.push_back (std::move (nb));
  }
  return regions;
}

Eigen::Vector3f
uprightToRoom (const Eigen::Vector3f& p, float room_yaw)
{
  const float c = std::cos (room_yaw), s = std::sin (room_yaw);
  return Eigen::Vector3f (c * p.x () + s * p.y (), -s * p.x () + c * p.y (), p.z ());
}

std::pair<OrientedBox3D, OrientedBox3D>
regionBoxes (const GroupingRegion& region, float room_yaw, float floor_height, float min_size)
{
  Eigen::Vector3f lo = region.min_pt, hi = region.max_pt;
  if (region.pixels <= 0 || !lo.allFinite () || !hi.allFinite () || !(hi.array () >= lo.array ()).all ())
    DSS_THROW (InvalidInput, "pcl::dss::regionBoxes", "empty region");
  auto box = [&] (Eigen::Vector3f b_lo, Eigen::Vector3f b_hi) {
    for (int k = 0; k < 3; ++k)
      if (b_hi[k] - b_lo[k] < min_size) {
        const float grow = 0.5f * (min_size - (b_hi[k] - b_lo[k]));
        b_lo[k] -= grow;
        b_hi[k] += grow;
      }
    const Eigen::Vector3f c_room = 0.5f * (b_lo + b_hi);
    const float c = std::cos (room_yaw), s = std::sin (room_yaw);
    const Eigen::Vector3f c_up (c * c_room.x () - s * c_room.y (), s * c_room.x () + c * c_room.y (), c_room.z ());
    return OrientedBox3D::fromYaw (c_up, room_yaw, 0.5f * (b_hi - b_lo));
  };
  OrientedBox3D tight = box (lo, hi);
  Eigen::Vector3f flo = lo;
  flo.z () = std::min (lo.z (), floor_height);
  OrientedBox3D floor = box (flo, hi);
  return {tight, floor};
}

std::vector<std::pair<int, int>>
rankRegions (const std::vector<std::vector<GroupingRegion>>& hierarchies, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  std::uniform_real_distribution<double> uni (0.0, 1.0);
  std::vector<std::tuple<double, int, int>> v;
  for (std::size_t h = 0; h < hierarchies.size (); ++h) {
    const std::size_t m = hierarchies[h].size ();
    for (std::size_t i = 0; i < m; ++i) {
      const double r = 1.0 - uni (rng); // (0, 1]
      v.emplace_back (static_cast<double> (m - i) * r, static_cast<int> (h), static_cast<int> (i));
    }
  }
  std::sort (v.begin (), v.end ());
  std::vector<std::pair<int, int>> out;
  out.reserve (v.size ());
  for (const auto& e : v)
    out.emplace_back (std::get<1> (e), std::get<2> (e));
  return out;
}

std::vector<int>
removeDuplicateBoxes (const std::vector<OrientedBox3D>& boxes, float room_yaw, float iou_threshold, int max_boxes)
{
  static const char* where = "pcl::dss::removeDuplicateBoxes";
  std::vector<OrientedBox3D> room (boxes.size ());
  const float quarter = 1.57079632679489661923f;
  for (std::size_t i = 0; i < boxes.size (); ++i) {
    const OrientedBox3D& b = boxes[i];
    if (!b.isValid () || !b.isGravityAligned (1e-3f))
      DSS_THROW (InvalidInput, where, "box " + std::to_string (i) + " is not a valid gravity-aligned box");
    float d = std::fmod (b.yaw () - room_yaw, quarter);
    if (d < 0.f)
      d += quarter;
    if (std::min (d, quarter - d) > 1e-3f)
      DSS_THROW (InvalidInput, where,
                 "box " + std::to_string (i) + " is not aligned with the room yaw " + std::to_string (room_yaw));
    // in the room frame the box is axis-aligned; its half extents along the room axes are |R * basis^T| *
    // half
    const Eigen::Vector3f c = uprightToRoom (b.centroid, room_yaw);
    const float cr = std::cos (room_yaw), sr = std::sin (room_yaw);
    Eigen::Matrix3f to_room;
    to_room << cr, sr, 0.f, -sr, cr, 0.f, 0.f, 0.f, 1.f;
    const Eigen::Vector3f ext = (to_room * b.basis.transpose ()).cwiseAbs () * b.half_size;
    room[i] = OrientedBox3D::fromYaw (c, 0.f, ext);
    room[i].score = 0.f; // equal scores: nms3d keeps the given order
  }
  return nms3d (room, iou_threshold, max_boxes);
}

} // namespace dss
} // namespace pcl
