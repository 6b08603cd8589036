/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/anchors.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Points of the upright frame in the room frame of \a room_yaw (p_room = yawRotation (room_yaw)^T p), the
 * frame in which \ref AnchorSet anchors are axis-aligned. Reads \a n points of 3 floats from \a xyz, one every
 * \a stride floats (3 for packed xyz, 4 for PCL's PointXYZ); points with a non-finite coordinate are dropped. */
std::vector<Eigen::Vector3f>
pointsInRoomFrame (const float* xyz, std::size_t n, std::size_t stride, float room_yaw);

/** \brief A 3D summed-volume table of point counts for one anchor type: the count of points inside any anchor of
 * that type in constant time.
 *
 * The counted region of anchor (ix, iy, iz) is, per axis a of the room frame, the half-open interval
 * [c_a - f h_a, c_a + f h_a) with c = AnchorSet::center (ix, iy, iz), h the type's half size and f the counted
 * fraction (0.5: the central half of each extent, as the original did). The table's cells are those the
 * interval ends of the type cut each axis into (a rectilinear grid, at most 2 n + 1 cells along an axis of n
 * positions), so a count equals a point-by-point test exactly. */
class AnchorCountTable
{
public:
  /** \brief Table of anchor \a type of \a anchors, counting the fraction \a counted_fraction (in (0, 1]) of each
   * extent. Throws InvalidInput for a bad type or fraction. */
  AnchorCountTable (const AnchorSet& anchors, int type, float counted_fraction = 0.5f);

  /** \brief Counts \a room_points (room frame, see \ref pointsInRoomFrame) into the table, replacing what it held. */
  void
  build (const std::vector<Eigen::Vector3f>& room_points);

  /** \brief Points inside the counted region of the anchor at grid position (ix, iy, iz); no range check. */
  std::uint32_t
  count (int ix, int iy, int iz) const
  {
    const int x0 = lo_rank_[0][ix], x1 = hi_rank_[0][ix];
    const int y0 = lo_rank_[1][iy], y1 = hi_rank_[1][iy];
    const int z0 = lo_rank_[2][iz], z1 = hi_rank_[2][iz];
    return at (x1, y1, z1) - at (x0, y1, z1) - at (x1, y0, z1) - at (x1, y1, z0) + at (x0, y0, z1) + at (x0, y1, z0)
           + at (x1, y0, z0) - at (x0, y0, z0);
  }

  /** \brief Lower and upper ends of the counted region of grid position \a i along axis \a axis (room frame). */
  float
  lower (int axis, int i) const
  {
    return lo_[axis][i];
  }
  float
  upper (int axis, int i) const
  {
    return hi_[axis][i];
  }

  /** \brief Volume of one anchor's counted region (m^3). */
  double
  countedVolume () const
  {
    return counted_volume_;
  }

private:
  /** Number of interval ends (lower and upper) of axis \a axis that are <= \a v. */
  int
  rank (int axis, float v) const;

  std::uint32_t
  at (int x, int y, int z) const
  {
    return table_[(static_cast<std::size_t> (x) * dims_[1] + y) * dims_[2] + z];
  }

  std::vector<float> lo_[3], hi_[3];         ///< counted interval per grid position and axis
  std::vector<int> lo_rank_[3], hi_rank_[3]; ///< rank () of those ends
  float first_[3], stride_;                  ///< first lower end and grid stride per axis, for the rank's first guess
  int dims_[3];                              ///< table size per axis: 2 n + 1 cells + 1 for the exclusive prefix
  double counted_volume_;
  std::vector<std::uint32_t> table_; ///< exclusive prefix sums: table(x, y, z) = points in cells < (x, y, z)
};

/** \brief Options of empty-anchor removal (DESIGN.md: fewer than 0.005 points / cm^3). */
struct EmptyAnchorOptions
{
  double min_density = 5000.0;   ///< points per m^3 of the counted region below which an anchor is empty
  float counted_fraction = 0.5f; ///< fraction of each extent counted (the original: the central half)
  int threads = 0;               ///< OpenMP threads, <= 0: all cores
};

/** \brief Result of \ref findEmptyAnchors: one flag per anchor in the \ref AnchorSet index layout. */
struct EmptyAnchors
{
  std::vector<std::uint8_t> non_empty; ///< 1 where the anchor holds enough points, 0 where it is removed
  std::size_t num_non_empty = 0;
  double removed_share = 0.0; ///< share of anchors removed, in [0, 1]
};

/** \brief Point count of every anchor (room turned by \a room_yaw), in the AnchorSet index layout, from one
 * summed-volume table per anchor type. \a upright_points: the cloud in the upright frame; non-finite points are
 * dropped. */
std::vector<std::uint32_t>
countPointsInAnchors (const AnchorSet& anchors, const std::vector<Eigen::Vector3f>& upright_points, float room_yaw,
                      const EmptyAnchorOptions& options = EmptyAnchorOptions ());

/** \brief Empty-anchor removal: an anchor is empty when its count is below min_density times its counted volume
 * (for the paper's settings: 5000 / m^3 over the central half of each extent, i.e. 625 / m^3 of the whole anchor). */
EmptyAnchors
findEmptyAnchors (const AnchorSet& anchors, const std::vector<Eigen::Vector3f>& upright_points, float room_yaw,
                  const EmptyAnchorOptions& options = EmptyAnchorOptions ());

} // namespace dss
} // namespace pcl
