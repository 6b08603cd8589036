/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchor_occupancy.h>
#include <pcl/dss/common/error.h>

#include "omp_threads.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace pcl {
namespace dss {

std::vector<Eigen::Vector3f>
pointsInRoomFrame (const float* xyz, std::size_t n, std::size_t stride, float room_yaw)
{
  static const char* where = "pcl::dss::pointsInRoomFrame";
  if (n > 0 && xyz == nullptr)
    DSS_THROW (InvalidInput, where, "null point array");
  if (stride < 3)
    DSS_THROW (InvalidInput, where, "stride must be >= 3 floats (got " + std::to_string (stride) + ")");
  if (!std::isfinite (room_yaw))
    DSS_THROW (InvalidInput, where, "room yaw is not finite");
  // p_room = R^T p with R = yawRotation (room_yaw): the same matrix the anchors are turned with
  const Eigen::Matrix3f rt = yawRotation (room_yaw).transpose ();
  std::vector<Eigen::Vector3f> out;
  out.reserve (n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Map<const Eigen::Vector3f> p (xyz + i * stride);
    if (p.allFinite ())
      out.push_back (rt * p);
  }
  return out;
}

AnchorCountTable::AnchorCountTable (const AnchorSet& anchors, int type, float counted_fraction)
{
  static const char* where = "pcl::dss::AnchorCountTable";
  if (type < 0 || type >= anchors.numTypes ())
    DSS_THROW (InvalidInput, where,
               "anchor type " + std::to_string (type) + " out of range [0, " + std::to_string (anchors.numTypes ())
                   + ")");
  if (!(counted_fraction > 0.f && counted_fraction <= 1.f))
    DSS_THROW (InvalidInput, where,
               "counted fraction must be in (0, 1] (got " + std::to_string (counted_fraction) + ")");
  const Eigen::Vector3f q = counted_fraction * 0.5f * anchors.types ()[type].size; // half extent counted
  counted_volume_ = 8.0 * q.cast<double> ().prod ();
  stride_ = anchors.stride ();
  for (int a = 0; a < 3; ++a) {
    const int n = anchors.positions ()[a];
    lo_[a].resize (n);
    hi_[a].resize (n);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3i idx = Eigen::Vector3i::Zero ();
      idx[a] = i;
      const float c = anchors.center (idx.x (), idx.y (), idx.z ())[a];
      lo_[a][i] = c - q[a];
      hi_[a][i] = c + q[a];
    }
    first_[a] = lo_[a][0];
    dims_[a] = 2 * n + 2;
  }
  for (int a = 0; a < 3; ++a) {
    const int n = anchors.positions ()[a];
    lo_rank_[a].resize (n);
    hi_rank_[a].resize (n);
    for (int i = 0; i < n; ++i) {
      lo_rank_[a][i] = rank (a, lo_[a][i]);
      hi_rank_[a][i] = rank (a, hi_[a][i]);
    }
  }
}

int
AnchorCountTable::rank (int axis, float v) const
{
  // the ends are sorted (centres grow with the index); a first guess from the stride, then exact steps
  auto count_le = [&] (const std::vector<float>& e, float first) {
    const int n = static_cast<int> (e.size ());
    const float g = std::floor ((v - first) / stride_) + 1.f;
    int k = g <= 0.f ? 0 : (g >= static_cast<float> (n) ? n : static_cast<int> (g));
    while (k > 0 && e[k - 1] > v)
      --k;
    while (k < n && e[k] <= v)
      ++k;
    return k;
  };
  return count_le (lo_[axis], first_[axis]) + count_le (hi_[axis], hi_[axis][0]);
}

void
AnchorCountTable::build (const std::vector<Eigen::Vector3f>& room_points)
{
  table_.assign (static_cast<std::size_t> (dims_[0]) * dims_[1] * dims_[2], 0u);
  const int top[3] = {dims_[0] - 2, dims_[1] - 2, dims_[2] - 2}; // rank 2 n: above every interval
  for (const Eigen::Vector3f& p : room_points) {
    int r[3];
    bool inside = true;
    for (int a = 0; a < 3 && inside; ++a) {
      r[a] = rank (a, p[a]);
      inside = r[a] > 0 && r[a] < top[a];
    }
    if (inside) // cell of rank r sits at r + 1: table(x, ...) then sums the cells of rank < x
      ++table_[(static_cast<std::size_t> (r[0] + 1) * dims_[1] + r[1] + 1) * dims_[2] + r[2] + 1];
  }
  const std::size_t sy = dims_[2], sx = static_cast<std::size_t> (dims_[1]) * dims_[2];
  for (int x = 0; x < dims_[0]; ++x)
    for (int y = 0; y < dims_[1]; ++y) {
      std::uint32_t* row = &table_[x * sx + y * sy];
      for (int z = 1; z < dims_[2]; ++z)
        row[z] += row[z - 1];
    }
  for (int x = 0; x < dims_[0]; ++x)
    for (int y = 1; y < dims_[1]; ++y) {
      std::uint32_t* row = &table_[x * sx + y * sy];
      const std::uint32_t* prev = row - sy;
      for (int z = 0; z < dims_[2]; ++z)
        row[z] += prev[z];
    }
  for (int x = 1; x < dims_[0]; ++x) {
    std::uint32_t* plane = &table_[x * sx];
    const std::uint32_t* prev = plane - sx;
    for (std::size_t k = 0; k < sx; ++k)
      plane[k] += prev[k];
  }
}

namespace {

/** Calls \a fn (table, type) for every anchor type, the types spread over OpenMP threads, one table per thread. */
template <class Fn>
void
forEachTypeTable (const AnchorSet& anchors, const std::vector<Eigen::Vector3f>& room_points,
                  const EmptyAnchorOptions& options, Fn fn)
{
  static const char* where = "pcl::dss::countPointsInAnchors";
  if (!(options.counted_fraction > 0.f && options.counted_fraction <= 1.f))
    DSS_THROW (InvalidInput, where,
               "counted fraction must be in (0, 1] (got " + std::to_string (options.counted_fraction) + ")");
  const int nt = anchors.numTypes ();
#pragma omp parallel for schedule(dynamic, 1) num_threads(detail::ompThreads(options.threads))
  for (int t = 0; t < nt; ++t) {
    AnchorCountTable table (anchors, t, options.counted_fraction);
    table.build (room_points);
    fn (table, t);
  }
}
} // namespace

std::vector<std::uint32_t>
countPointsInAnchors (const AnchorSet& anchors, const std::vector<Eigen::Vector3f>& upright_points, float room_yaw,
                      const EmptyAnchorOptions& options)
{
  const std::vector<Eigen::Vector3f> room = pointsInRoomFrame (
      upright_points.empty () ? nullptr : upright_points.front ().data (), upright_points.size (), 3, room_yaw);
  std::vector<std::uint32_t> counts (anchors.numAnchors ());
  const Eigen::Vector3i& n = anchors.positions ();
  forEachTypeTable (anchors, room, options, [&] (const AnchorCountTable& table, int t) {
    std::uint32_t* out = &counts[anchors.index (t, 0, 0, 0)];
    for (int ix = 0; ix < n.x (); ++ix)
      for (int iy = 0; iy < n.y (); ++iy)
        for (int iz = 0; iz < n.z (); ++iz)
          *out++ = table.count (ix, iy, iz);
  });
  return counts;
}

EmptyAnchors
findEmptyAnchors (const AnchorSet& anchors, const std::vector<Eigen::Vector3f>& upright_points, float room_yaw,
                  const EmptyAnchorOptions& options)
{
  if (!(options.min_density >= 0.0) || !std::isfinite (options.min_density))
    DSS_THROW (InvalidInput, "pcl::dss::findEmptyAnchors",
               "min_density must be finite and >= 0 (got " + std::to_string (options.min_density) + ")");
  const std::vector<std::uint32_t> counts = countPointsInAnchors (anchors, upright_points, room_yaw, options);
  EmptyAnchors r;
  r.non_empty.resize (counts.size ());
  const std::size_t per_type = static_cast<std::size_t> (anchors.positions ().prod ());
  for (int t = 0; t < anchors.numTypes (); ++t) {
    AnchorCountTable probe (anchors, t, options.counted_fraction);
    const double need = options.min_density * probe.countedVolume ();
    const std::size_t begin = t * per_type;
    for (std::size_t i = begin; i < begin + per_type; ++i) {
      r.non_empty[i] = static_cast<double> (counts[i]) >= need ? 1 : 0;
      r.num_non_empty += r.non_empty[i];
    }
  }
  r.removed_share = counts.empty () ? 0.0 : 1.0 - static_cast<double> (r.num_non_empty) / counts.size ();
  return r;
}

} // namespace dss
} // namespace pcl
