/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/nms.h>

#include "box_geometry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <Eigen/Core>

namespace pcl {
namespace dss {

namespace {

/** True if IoU(a, b) > threshold, deciding from cheap upper bounds where they suffice: IoU <= min(v) / max(v), and
 * the intersection is at most the overlap of the axis-aligned bounds. The exact IoU (the one iou3d returns) decides
 * otherwise; the bounds carry a small slack so rounding never makes them disagree with it. */
bool
iouExceeds (const detail::BoxGeometry& a, const detail::BoxGeometry& b, double threshold)
{
  const double dz = std::min (a.zmax, b.zmax) - std::max (a.zmin, b.zmin);
  if (!(dz > 0.0))
    return false;
  const double dx = std::min (a.xmax, b.xmax) - std::max (a.xmin, b.xmin);
  const double dy = std::min (a.ymax, b.ymax) - std::max (a.ymin, b.ymin);
  if (!(dx > 0.0) || !(dy > 0.0))
    return false;
  if (!(a.axis_aligned && b.axis_aligned)) {
    constexpr double kSlack = 1e-9;
    const double vmin = std::min (a.volume, b.volume), vmax = std::max (a.volume, b.volume);
    if (vmin <= (threshold - kSlack) * vmax)
      return false;
    const double ib = dx * dy * dz;
    const double ub = a.volume + b.volume - ib;
    if (ub > 0.0 && ib <= (threshold - kSlack) * ub)
      return false;
  }
  return detail::iou (a, b) > threshold;
}

/** Kept boxes indexed by a uniform 3D grid over their bounds (cell edge about the median box extent per axis), so
 * a candidate is only compared with the kept boxes registered in the cells its own bounds touch. A box that would
 * span more than kMaxCells cells goes to a list that every query scans. The grid has at most about 4 n cells. */
class KeptGrid
{
public:
  explicit KeptGrid (const std::vector<detail::BoxGeometry>& g)
  {
    if (g.empty ())
      return;
    Eigen::Array3d lo = Eigen::Array3d::Constant (HUGE_VAL), hi = Eigen::Array3d::Constant (-HUGE_VAL);
    std::vector<double> ext[3];
    for (auto& e : ext)
      e.reserve (g.size ());
    for (const auto& b : g) {
      const Eigen::Array3d bl (b.xmin, b.ymin, b.zmin), bh (b.xmax, b.ymax, b.zmax);
      lo = lo.min (bl);
      hi = hi.max (bh);
      for (int a = 0; a < 3; ++a)
        ext[a].push_back (bh[a] - bl[a]);
    }
    const Eigen::Array3d span = (hi - lo).max (1e-9);
    Eigen::Array3d cell;
    for (int a = 0; a < 3; ++a) {
      std::nth_element (ext[a].begin (), ext[a].begin () + ext[a].size () / 2, ext[a].end ());
      const double med = ext[a][ext[a].size () / 2];
      cell[a] = (med > 0.0 && std::isfinite (med)) ? med : span[a];
    }
    // cap the number of cells at about 4 n (and 2^20)
    const double max_cells = std::min (4.0 * static_cast<double> (g.size ()) + 8.0, 1048576.0);
    auto count = [&] () { return ((span / cell).floor () + 1.0).prod (); };
    while (count () > max_cells)
      cell *= 1.25;
    origin_ = lo;
    inv_cell_ = 1.0 / cell;
    for (int a = 0; a < 3; ++a)
      dims_[a] = static_cast<int> (std::floor (span[a] / cell[a])) + 1;
    cells_.resize (static_cast<std::size_t> (dims_[0]) * dims_[1] * dims_[2]);
    stamp_.assign (g.size (), -1);
  }

  void
  insert (int id, const detail::BoxGeometry& b)
  {
    int r[6];
    range (b, r);
    if (static_cast<long> (r[1] - r[0] + 1) * (r[3] - r[2] + 1) * (r[5] - r[4] + 1) > kMaxCells) {
      large_.push_back (id);
      return;
    }
    for (int i = r[0]; i <= r[1]; ++i)
      for (int j = r[2]; j <= r[3]; ++j)
        for (int k = r[4]; k <= r[5]; ++k)
          cells_[cellIndex (i, j, k)].push_back (id);
  }

  /** True if some kept box overlaps \a b with IoU above \a threshold. \a query is a unique id of this query. */
  bool
  suppressed (const detail::BoxGeometry& b, int query, const std::vector<detail::BoxGeometry>& g, double threshold)
  {
    for (int id : large_)
      if (iouExceeds (g[id], b, threshold))
        return true;
    int r[6];
    range (b, r);
    for (int i = r[0]; i <= r[1]; ++i)
      for (int j = r[2]; j <= r[3]; ++j)
        for (int k = r[4]; k <= r[5]; ++k)
          for (int id : cells_[cellIndex (i, j, k)]) {
            if (stamp_[id] == query)
              continue;
            stamp_[id] = query;
            if (iouExceeds (g[id], b, threshold))
              return true;
          }
    return false;
  }

private:
  static constexpr long kMaxCells = 64;

  std::size_t
  cellIndex (int i, int j, int k) const
  {
    return (static_cast<std::size_t> (i) * dims_[1] + j) * dims_[2] + k;
  }

  void
  range (const detail::BoxGeometry& b, int* r) const
  {
    const double lo[3] = {b.xmin, b.ymin, b.zmin}, hi[3] = {b.xmax, b.ymax, b.zmax};
    for (int a = 0; a < 3; ++a) {
      auto clampi = [&] (double v) {
        return static_cast<int> (std::min<double> (dims_[a] - 1, std::max (0.0, std::floor (v))));
      };
      r[2 * a] = clampi ((lo[a] - origin_[a]) * inv_cell_[a]);
      r[2 * a + 1] = clampi ((hi[a] - origin_[a]) * inv_cell_[a]);
    }
  }

  Eigen::Array3d origin_ = Eigen::Array3d::Zero (), inv_cell_ = Eigen::Array3d::Ones ();
  int dims_[3] = {1, 1, 1};
  std::vector<std::vector<int>> cells_;
  std::vector<int> large_;
  std::vector<int> stamp_;
};

} // namespace

std::vector<int>
nms3d (const std::vector<OrientedBox3D>& boxes, float threshold, int top_k)
{
  static const char* where = "pcl::dss::nms3d";
  if (!(threshold >= 0.f))
    DSS_THROW (InvalidInput, where, "IoU threshold must be >= 0 (got " + std::to_string (threshold) + ")");
  const int n = static_cast<int> (boxes.size ());
  std::vector<detail::BoxGeometry> g (boxes.size ());
  for (int i = 0; i < n; ++i) {
    detail::checkBoxForIoU (boxes[i], where, i);
    if (!std::isfinite (boxes[i].score))
      DSS_THROW (InvalidInput, where, "box " + std::to_string (i) + ": non-finite score");
    g[i] = detail::makeGeometry (boxes[i]);
  }
  std::vector<int> order (boxes.size ());
  std::iota (order.begin (), order.end (), 0);
  std::stable_sort (order.begin (), order.end (),
                    [&] (int a, int b) { return boxes[a].score > boxes[b].score; });
  std::vector<int> keep;
  if (top_k == 0 || n == 0)
    return keep;
  const std::size_t limit = top_k < 0 ? boxes.size () : static_cast<std::size_t> (top_k);
  KeptGrid grid (g);
  const double thr = threshold;
  int query = 0;
  for (int idx : order) {
    if (!grid.suppressed (g[idx], query++, g, thr)) {
      keep.push_back (idx);
      if (keep.size () >= limit)
        break;
      grid.insert (idx, g[idx]);
    }
  }
  return keep;
}

std::vector<int>
nms3dPerClass (const std::vector<OrientedBox3D>& boxes, float threshold, int top_k_per_class)
{
  std::map<int, std::vector<int>> by_label;
  for (int i = 0; i < static_cast<int> (boxes.size ()); ++i)
    by_label[boxes[i].label].push_back (i);
  std::vector<int> keep;
  std::vector<OrientedBox3D> subset;
  for (const auto& kv : by_label) {
    subset.clear ();
    for (int i : kv.second)
      subset.push_back (boxes[i]);
    for (int k : nms3d (subset, threshold, top_k_per_class))
      keep.push_back (kv.second[k]);
  }
  std::stable_sort (keep.begin (), keep.end (), [&] (int a, int b) {
    return boxes[a].score > boxes[b].score || (boxes[a].score == boxes[b].score && a < b);
  });
  return keep;
}

} // namespace dss
} // namespace pcl
