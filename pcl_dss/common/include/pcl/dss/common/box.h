/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief An amodal, gravity-aligned 3D box in the upright frame (x right, y forward, z up).
 *
 * Follows the SUN RGB-D toolbox: \a basis holds one unit axis per row, the third row is always up (0, 0, 1);
 * \a half_size ("coeffs") are the half extents along the three rows. Boxes rotate only about z.
 */
struct OrientedBox3D
{
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero ();   ///< box centre (m)
  Eigen::Matrix3f basis = Eigen::Matrix3f::Identity (); ///< rows: unit axes; row 2 is up
  Eigen::Vector3f half_size = Eigen::Vector3f::Zero ();  ///< half extents along the basis rows (m)
  int label = 0;                                         ///< class label 1..19, 0 = background / other
  float score = 0.f;                                     ///< detection or proposal score
  std::string name;                                      ///< class name as annotated (kept for label 0)

  OrientedBox3D () = default;

  /** \brief A box from its centre, yaw about z (angle of the first axis from +x, radians) and half sizes. */
  static OrientedBox3D
  fromYaw (const Eigen::Vector3f& centroid, float yaw, const Eigen::Vector3f& half_size, int label = 0,
           float score = 0.f);

  /** \brief Yaw of the first basis axis (radians, atan2(basis(0,1), basis(0,0))). */
  float
  yaw () const;

  /** \brief Full sizes along the basis rows (2 x half_size). */
  Eigen::Vector3f
  size () const
  {
    return 2.f * half_size;
  }

  /** \brief Volume in m^3. */
  float
  volume () const
  {
    return 8.f * half_size.x () * half_size.y () * half_size.z ();
  }

  /** \brief The 8 corners: bottom face first (counter-clockwise seen from above), then the top face. */
  std::array<Eigen::Vector3f, 8>
  corners () const;

  /** \brief The 4 footprint corners in the xy-plane, counter-clockwise. */
  std::array<Eigen::Vector2f, 4>
  footprint () const;

  /** \brief Coordinates of \a p in the box frame (basis rows as axes, origin at the centroid). */
  Eigen::Vector3f
  toLocal (const Eigen::Vector3f& p) const
  {
    return basis * (p - centroid);
  }

  /** \brief True if \a p lies inside the box (boundary included), optionally grown by \a margin metres. */
  bool
  contains (const Eigen::Vector3f& p, float margin = 0.f) const;

  /** \brief The box after a rigid transform. Only rotations about z keep it gravity-aligned; others are
   * accepted (the basis is rotated as is) and \ref isGravityAligned then reports false. */
  OrientedBox3D
  transformed (const Eigen::Affine3f& t) const;

  /** \brief True if the basis is orthonormal within \a tol with its third row equal to +z. Either handedness of the
   * two horizontal axes is accepted (SUN RGB-D annotations give both); IoU, corners and footprint handle both. */
  bool
  isGravityAligned (float tol = 1e-4f) const;

  /** \brief True if all values are finite, half sizes non-negative and the basis orthonormal. */
  bool
  isValid () const;

  /** \brief Axis-aligned bounds (min, max) of the box. */
  std::pair<Eigen::Vector3f, Eigen::Vector3f>
  aabb () const;

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

using OrientedBox3DVector = std::vector<OrientedBox3D>;

} // namespace dss
} // namespace pcl
