/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <Eigen/Core>

#include <vector>

namespace pcl {
namespace dss {

/** \brief Parameters of \ref estimateUpDirection. Angles in degrees. */
struct UpEstimationParams
{
  float max_tilt_deg = 50.f;      ///< candidates lie within this angle of the prior (the camera's own up)
  float coarse_step_deg = 4.f;    ///< grid step of the coarse search over the cap
  float coarse_inlier_deg = 5.f;  ///< inlier angle of the coarse search
  float fine_step_deg = 1.f;      ///< grid step of the local search around the coarse optimum
  float fine_inlier_deg = 3.f;    ///< inlier angle of the fine search and the refinement
  float wall_weight = 0.5f;       ///< weight of a vertical-surface normal against a horizontal-surface one
  int max_normals = 3000;         ///< the grid searches use at most this many normals (evenly strided)
  int refine_iterations = 3;      ///< eigen-refinement rounds on all normals
  float degenerate_ratio = 0.25f; ///< smallest / second smallest eigenvalue above this: up not pinned down
};

/** \brief Result of \ref estimateUpDirection. */
struct UpEstimate
{
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ (); ///< unit up direction, in the frame of the normals
  int num_normals = 0;                            ///< finite unit normals used
  int horizontal_support = 0; ///< normals within fine_inlier_deg of +-up (floors, table tops, ceilings)
  int vertical_support = 0;   ///< normals within fine_inlier_deg of the horizon (walls, cabinet fronts)
  bool constrained = false;   ///< true when the normals pin up down in all directions (not a single wall only)
  /** \brief Share of normals consistent with the Manhattan frame: (horizontal + vertical) / num_normals. */
  float
  support () const
  {
    return num_normals > 0 ? static_cast<float> (horizontal_support + vertical_support) / num_normals : 0.f;
  }
};

/** \brief Dominant vertical direction of a Manhattan scene from surface normals (PCL-free core of gravity
 * estimation).
 *
 * Up is the direction u, within params.max_tilt_deg of \a prior, that maximises the number of normals parallel to
 * +-u (horizontal surfaces) plus wall_weight times the number perpendicular to it (vertical surfaces): a coarse grid
 * over the cap, a finer grid around its optimum, then rounds of a weighted least-squares refinement
 * (u = smallest eigenvector of sum_h (I - n n^T) + w sum_v n n^T over the current inliers). Normals are axes (sign
 * ignored). When only one vertical direction and no horizontal surface is seen, up is the vector of the constrained
 * plane closest to the prior and \a constrained is false. The result is oriented so that up . prior > 0.
 * \param[in] normals unit (or any non-zero) normals; non-finite and zero vectors are skipped
 * \param[in] prior the expected up (e.g. the camera's -y axis), need not be unit
 */
UpEstimate
estimateUpDirection (const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3f& prior,
                     const UpEstimationParams& params = UpEstimationParams ());

/** \brief Refines \a up from weighted plane normals (e.g. RANSAC planes weighted by inliers): the smallest
 * eigenvector of sum_h w (I - n n^T) + sum_v w n n^T over planes within \a inlier_deg of +-up (h) or of the horizon
 * (v). Returns \a up unchanged, with \a constrained false, when those planes leave a direction free (e.g. only
 * parallel walls); the result is oriented along \a up. */
Eigen::Vector3f
refineUpFromPlanes (const std::vector<Eigen::Vector3f>& plane_normals, const std::vector<float>& weights,
                    const Eigen::Vector3f& up, float inlier_deg = 10.f, bool* constrained = nullptr);

/** \brief The minimal rotation (axis perpendicular to both, no yaw) taking the unit vector \a up to +z.
 * This is the form of SUN RGB-D's Rtilt when \a up is expressed in the (x, z, -y) frame. */
Eigen::Matrix3f
tiltRotationFromUp (const Eigen::Vector3f& up);

/** \brief The up direction that \a Rtilt takes to +z: Rtilt^T * (0, 0, 1). */
Eigen::Vector3f
upFromRtilt (const Eigen::Matrix3f& Rtilt);

/** \brief Angle (radians) between the gravity directions of two tilt rotations (ignores any yaw between them). */
float
tiltAngleBetween (const Eigen::Matrix3f& Ra, const Eigen::Matrix3f& Rb);

/** \brief Angle (radians) of the relative rotation Ra * Rb^T (tilt and yaw). */
float
rotationAngleBetween (const Eigen::Matrix3f& Ra, const Eigen::Matrix3f& Rb);

/** \brief Parameters of \ref estimateRoomYaw. Angles in degrees. */
struct YawEstimationParams
{
  float max_normal_z = 0.2f;     ///< a normal counts as a wall normal when |n_z| is below this (about 11.5 degrees)
  float bin_deg = 1.f;           ///< histogram bin over [0, 90)
  int smooth_bins = 2;           ///< circular triangular smoothing half-width, in bins
  float refine_window_deg = 5.f; ///< normals within this of the peak enter the circular-mean refinement
  int min_support = 30;          ///< fewer wall normals near the peak: yaw invalid
};

/** \brief Result of \ref estimateRoomYaw. */
struct YawEstimate
{
  float yaw = 0.f;    ///< radians in [-pi/4, pi/4): the room's axes are yaw + k * pi/2 about z
  bool valid = false; ///< false when too few wall normals support the peak
  int support = 0;    ///< wall normals within refine_window_deg of the result
  int num_wall_normals = 0;
  float confidence = 0.f; ///< support / num_wall_normals
};

/** \brief Room yaw from normals of an upright cloud: a histogram of the horizontal normals' angles modulo 90
 * degrees, smoothed, its peak refined by the circular mean of 4 * angle over the normals near it.
 * \param[in] weights optional per-normal weights (same size; e.g. the surface area a sample stands for, so that
 * large walls outweigh the sides of furniture turned off the room's axes); support counts stay unweighted */
YawEstimate
estimateRoomYaw (const std::vector<Eigen::Vector3f>& upright_normals,
                 const YawEstimationParams& params = YawEstimationParams (),
                 const std::vector<float>* weights = nullptr);

/** \brief Refines a room yaw with weighted vertical-plane normals: the weighted circular mean of 4 * angle over
 * the planes whose angle lies within \a window_deg of \a yaw (modulo 90 degrees). \a used (optional) gets the
 * number of planes that entered; with none, \a yaw comes back wrapped. */
float
refineYawFromPlanes (const std::vector<Eigen::Vector3f>& plane_normals, const std::vector<float>& weights, float yaw,
                     float window_deg = 10.f, int* used = nullptr);

/** \brief Wraps an angle (radians) to [-pi/4, pi/4) modulo pi/2. */
float
wrapYawQuarter (float yaw);

/** \brief Smallest difference (radians, >= 0) between two room yaws modulo pi/2. */
float
yawDifferenceMod90 (float a, float b);

/** \brief Parameters of \ref findLowestLevel. */
struct LevelParams
{
  float bin = 0.03f;          ///< histogram bin (m)
  float min_fraction = 0.03f; ///< a level needs this share of all heights ...
  int min_count = 150;        ///< ... and at least this many
};

/** \brief The lowest well-supported height level of a set of heights (of upward-facing surface points): the centre
 * of the lowest histogram bin whose count with its two neighbours reaches the thresholds, refined by the median of
 * the heights within one bin of it. Returns false when no level qualifies. */
bool
findLowestLevel (const std::vector<float>& heights, float& level, const LevelParams& params = LevelParams ());

} // namespace dss
} // namespace pcl
