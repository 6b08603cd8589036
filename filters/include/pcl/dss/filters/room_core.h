/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/filters/gravity_core.h>
#include <pcl/dss/filters/manhattan.h>

#include <Eigen/Core>

#include <vector>

namespace pcl {
namespace dss {

/** \brief Parameters of \ref estimateRoomLayout / \ref RoomOrientation. */
struct RoomLayoutParams
{
  int min_points = 100;          ///< fewer valid points: compute() throws InvalidInput
  int target_width = 160;        ///< organised clouds are sampled with a stride leaving about this many columns
  float voxel_leaf = 0.05f;      ///< unorganised clouds: voxel grid leaf (m)
  float normal_radius = 0.12f;   ///< unorganised clouds: normal estimation radius (m)
  float normal_smoothing = 6.f;  ///< organised clouds: integral-image smoothing (pixels of the sample)
  int max_given_normals = 40000; ///< given normals are strided down to about this many
  YawEstimationParams yaw;       ///< the yaw histogram
  bool yaw_area_weights = true;  ///< weight wall normals by the squared range (the surface area they stand for) ...
  float yaw_min_range = 1.f;     ///< ... with the range clamped to [yaw_min_range, yaw_max_range] (m)
  float yaw_max_range = 6.f;
  int max_planes = 6;                ///< vertical RANSAC planes that refine the histogram's yaw (0: histogram only)
  int plane_min_points = 100;        ///< ... each with at least this many inliers
  float plane_distance = 0.03f;      ///< ... inlier distance (m)
  float floor_normal_deg = 15.f;     ///< upward normals (facing the camera) within this of +z are floor candidates ...
  float floor_min_below = 0.3f;      ///< ... that lie at least this far (m) below the camera (z < -floor_min_below)
  float floor_bin = 0.03f;           ///< height histogram bin (m)
  float floor_min_fraction = 0.015f; ///< a floor needs this share of the sampled normals ...
  int floor_min_points = 100;        ///< ... and at least this many RANSAC inliers
  float floor_band = 0.1f;           ///< RANSAC candidates lie within this (m) of the floor level
  float floor_distance = 0.02f;      ///< RANSAC inlier distance (m)
  float floor_eps_deg = 5.f;         ///< the floor plane's normal lies within this of +z
  float floor_below_margin = 0.1f;   ///< a plane is no floor when more points than allowed lie this far (m) below it:
  int floor_max_below_points = 30;   ///< ... more than this many ...
  float floor_max_below_fraction = 0.003f; ///< ... or this share of the valid points (then: flagged percentile)
  float fallback_percentile = 0.01f;       ///< no floor plane: the floor is this quantile of z (flagged)
  int threads = 1;
};

/** \brief Room yaw and floor height of an upright scene. */
struct RoomLayout
{
  float yaw = 0.f;               ///< radians in [-pi/4, pi/4): room axes are yaw + k pi/2 about z (anchors' room_yaw)
  bool yaw_valid = false;        ///< false: too few wall normals (yaw = 0 then)
  float yaw_confidence = 0.f;    ///< share of wall normals that support the yaw
  int yaw_support = 0;           ///< wall normals near the yaw
  int yaw_planes = 0;            ///< RANSAC wall planes that refined the yaw (0: histogram estimate)
  float floor_height = 0.f;      ///< z of the floor in the upright frame (m; the camera is at z = 0)
  bool floor_from_plane = false; ///< false: floor_height is a low percentile of z (no floor plane found), flagged
  int floor_inliers = 0;         ///< RANSAC inliers of the floor plane
  int floor_points_below = 0;    ///< valid points more than floor_below_margin below the lowest horizontal plane found
  Eigen::Vector4f floor_plane = Eigen::Vector4f::Zero (); ///< (a, b, c, d), normal up
  int num_points = 0;                                     ///< valid input points
  int num_normals = 0;                                    ///< sampled points with normals

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief The PCL-free core of the room stage: yaw (\ref estimateRoomYaw on the wall normals, refined by vertical
 * planes) and floor (\ref findFloorPlane, accepted only where next to no point lies below it; else a flagged low
 * percentile of z) of an upright sample.
 * \param[in] sample every sampled point (NaN allowed), for the floor's checks and fallback
 * \param[in] points the sampled points with normals
 * \param[in] normals their unit normals (same size), facing the camera at the origin
 * \param[in] fitter plane fits on \a points
 * \throws InvalidInput when fewer than params.min_points points of \a sample are valid, or sizes differ */
RoomLayout
estimateRoomLayoutFromNormals (const std::vector<Eigen::Vector3f>& sample, const std::vector<Eigen::Vector3f>& points,
                               const std::vector<Eigen::Vector3f>& normals, PlaneFitter& fitter,
                               const RoomLayoutParams& params = RoomLayoutParams ());

} // namespace dss
} // namespace pcl
