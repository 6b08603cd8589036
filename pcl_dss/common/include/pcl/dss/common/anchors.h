/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>

#include <Eigen/Core>

#include <vector>

namespace pcl {
namespace dss {

/** \brief One anchor type: full size (w x d x h, m) in the room frame and its RPN level (1 small, 2 large). */
struct AnchorType
{
  Eigen::Vector3f size;
  int level;
};

/** \brief The RPN's anchor set of DESIGN.md: 19 types at 2 levels on a 0.1 m grid of 53 x 53 x 26 positions.
 *
 * Anchors live in the room frame (the upright frame rotated by the room yaw about z so that the room's major
 * directions are the axes); \ref box returns them in the upright frame. Anchor index layout:
 * ((type * nx + ix) * ny + iy) * nz + iz.
 */
class AnchorSet
{
public:
  /** \brief The paper's anchors and grid (x from -2.6, y from 0.4, z from -1.5, stride 0.1 m). */
  AnchorSet ();

  /** \brief Custom anchors and grid. */
  AnchorSet (std::vector<AnchorType> types, const Eigen::Vector3f& first_center, float stride,
             const Eigen::Vector3i& positions);

  const std::vector<AnchorType>&
  types () const
  {
    return types_;
  }
  int
  numTypes () const
  {
    return static_cast<int> (types_.size ());
  }
  /** \brief Indices of the types of level \a level (1 or 2), in order. */
  std::vector<int>
  typesOfLevel (int level) const;

  const Eigen::Vector3i&
  positions () const
  {
    return positions_;
  }
  float
  stride () const
  {
    return stride_;
  }
  const Eigen::Vector3f&
  firstCenter () const
  {
    return first_center_;
  }
  std::size_t
  numAnchors () const
  {
    return static_cast<std::size_t> (types_.size ()) * positions_.prod ();
  }

  /** \brief Centre of grid position (ix, iy, iz) in the room frame. */
  Eigen::Vector3f
  center (int ix, int iy, int iz) const
  {
    return first_center_ + stride_ * Eigen::Vector3f (ix, iy, iz);
  }

  /** \brief Anchor \a type at (ix, iy, iz) as a box in the upright frame, the room turned by \a room_yaw. */
  OrientedBox3D
  box (int type, int ix, int iy, int iz, float room_yaw = 0.f) const;

  /** \brief Anchor by linear index (see class description). */
  OrientedBox3D
  box (std::size_t index, float room_yaw = 0.f) const;

  /** \brief Linear index of (type, ix, iy, iz). */
  std::size_t
  index (int type, int ix, int iy, int iz) const
  {
    return ((static_cast<std::size_t> (type) * positions_.x () + ix) * positions_.y () + iy) * positions_.z () + iz;
  }

  /** \brief Box regression targets of DESIGN.md: (gt centre - anchor centre) / anchor half-size and
   * log(gt half-size / anchor half-size), both in the anchor's axes. */
  static Eigen::Matrix<float, 6, 1>
  encode (const OrientedBox3D& anchor, const OrientedBox3D& gt);

  /** \brief Inverse of \ref encode: applies offsets to an anchor. */
  static OrientedBox3D
  decode (const OrientedBox3D& anchor, const Eigen::Matrix<float, 6, 1>& offsets);

private:
  std::vector<AnchorType> types_;
  Eigen::Vector3f first_center_;
  float stride_;
  Eigen::Vector3i positions_;
};

/** \brief The 19 anchor types of the paper (4 at level 1, then 15 at level 2). */
std::vector<AnchorType>
paperAnchorTypes ();

/** \brief Rotation about z by \a yaw (upright <- room frame). */
Eigen::Matrix3f
yawRotation (float yaw);

} // namespace dss
} // namespace pcl
