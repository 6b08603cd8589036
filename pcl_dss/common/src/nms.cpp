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

namespace pcl {
namespace dss {

namespace {

/** Kept boxes indexed by a uniform 2D grid over their footprint bounds, so a candidate is only compared with the
 * kept boxes whose bounds overlap its own cells. Boxes that would span more than kMaxCells cells go to a list that
 * every query scans. */
class KeptGrid
{
public:
  KeptGrid (const std::vector<detail::BoxGeometry>& g)
  {
    if (g.empty ())
      return;
    x0_ = y0_ = HUGE_VAL;
    double x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    std::vector<double> ext;
    ext.reserve (g.size ());
    for (const auto& b : g) {
      x0_ = std::min (x0_, b.xmin);
      y0_ = std::min (y0_, b.ymin);
      x1 = std::max (x1, b.xmax);
      y1 = std::max (y1, b.ymax);
      ext.push_back (std::max (b.xmax - b.xmin, b.ymax - b.ymin));
    }
    std::nth_element (ext.begin (), ext.begin () + ext.size () / 2, ext.end ());
    double cell = ext[ext.size () / 2];
    const double span = std::max (x1 - x0_, y1 - y0_);
    cell = std::max (cell, span / kMaxDim);
    if (!(cell > 0.0) || !std::isfinite (cell))
      cell = std::max (span, 1.0);
    inv_cell_ = 1.0 / cell;
    nx_ = std::min (kMaxDim, std::max (1, static_cast<int> (std::floor ((x1 - x0_) * inv_cell_)) + 1));
    ny_ = std::min (kMaxDim, std::max (1, static_cast<int> (std::floor ((y1 - y0_) * inv_cell_)) + 1));
    cells_.resize (static_cast<std::size_t> (nx_) * ny_);
    stamp_.assign (g.size (), -1);
  }

  void
  insert (int id, const detail::BoxGeometry& b)
  {
    int i0, i1, j0, j1;
    range (b, i0, i1, j0, j1);
    if (static_cast<long> (i1 - i0 + 1) * (j1 - j0 + 1) > kMaxCells) {
      large_.push_back (id);
      return;
    }
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        cells_[static_cast<std::size_t> (j) * nx_ + i].push_back (id);
  }

  /** True if some kept box overlaps \a b with IoU above \a threshold. \a query is a unique id of this query. */
  bool
  suppressed (const detail::BoxGeometry& b, int query, const std::vector<detail::BoxGeometry>& g, double threshold)
  {
    for (int id : large_)
      if (detail::iou (g[id], b) > threshold)
        return true;
    int i0, i1, j0, j1;
    range (b, i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        for (int id : cells_[static_cast<std::size_t> (j) * nx_ + i]) {
          if (stamp_[id] == query)
            continue;
          stamp_[id] = query;
          if (detail::iou (g[id], b) > threshold)
            return true;
        }
    return false;
  }

private:
  static constexpr int kMaxDim = 512;
  static constexpr long kMaxCells = 64;

  void
  range (const detail::BoxGeometry& b, int& i0, int& i1, int& j0, int& j1) const
  {
    auto clampi = [] (double v, int n) {
      return static_cast<int> (std::min<double> (n - 1, std::max (0.0, std::floor (v))));
    };
    i0 = clampi ((b.xmin - x0_) * inv_cell_, nx_);
    i1 = clampi ((b.xmax - x0_) * inv_cell_, nx_);
    j0 = clampi ((b.ymin - y0_) * inv_cell_, ny_);
    j1 = clampi ((b.ymax - y0_) * inv_cell_, ny_);
  }

  double x0_ = 0.0, y0_ = 0.0, inv_cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
  std::vector<int> large_;
  std::vector<int> stamp_;
};

} // namespace

std::vector<int>
nms3d (const std::vector<OrientedBox3D>& boxes, float threshold, int top_k)
{
  static const char* where = "pcl::dss::nms3d";
  if (std::isnan (threshold))
    DSS_THROW (InvalidInput, where, "threshold is NaN");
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
