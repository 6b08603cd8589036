/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/filters/manhattan.h>

#include <Eigen/Core>

#include <algorithm>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Where the Rtilt of a \ref GravityAlignment comes from, or why there is none. */
enum class GravityStatus
{
  OK,        ///< Rtilt given by the caller (setRtilt, e.g. from a dataset's extrinsics): nothing estimated
  FLOOR,     ///< estimated from a RANSAC floor plane
  MANHATTAN, ///< estimated from the dominant vertical direction of the scene's normals (floor barely visible)
  FALLBACK,  ///< no usable planes: Rtilt = identity (the camera is assumed level), flagged
  FAILED     ///< too few valid points to say anything (fewer than min_points, all NaN, empty)
};

/** \brief Name of a status ("OK", "FLOOR", ...). */
const char*
toString (GravityStatus status);

/** \brief Parameters of gravity estimation (\ref estimateGravity, \ref GravityAlignment). */
struct GravityEstimationParams
{
  int min_points = 100;                ///< fewer valid input points: FAILED
  int target_width = 160;              ///< organised clouds are sampled with a stride leaving about this many columns
  float max_range = 20.f;              ///< points farther than this (m) from the camera are ignored
  float voxel_leaf = 0.05f;            ///< unorganised clouds: voxel grid leaf (m) before normal estimation
  float normal_radius = 0.12f;         ///< unorganised clouds: normal estimation radius (m)
  float normal_smoothing = 6.f;        ///< organised clouds: integral-image smoothing (pixels of the sample)
  int min_normals = 50;                ///< fewer normals: FALLBACK
  UpEstimationParams up;               ///< the Manhattan search (max_tilt_deg bounds the tilt that can be found)
  float floor_normal_deg = 15.f;       ///< an upward normal within this of up marks a floor candidate
  float floor_min_below = 0.3f;        ///< the floor lies at least this far (m) below the camera
  float floor_bin = 0.03f;             ///< height histogram bin (m) of the lowest-level search
  float floor_min_fraction = 0.04f;    ///< a floor needs this share of the sampled normals ...
  int floor_min_points = 150;          ///< ... and at least this many RANSAC inliers
  float floor_band = 0.1f;             ///< RANSAC candidates lie within this (m) of the floor level
  float floor_distance = 0.02f;        ///< RANSAC inlier distance (m)
  float floor_max_deviation_deg = 8.f; ///< the floor normal must lie within this of the Manhattan up
  float floor_alone_fraction = 0.15f;  ///< a floor with fewer inliers than this share of the normals is refined
                                       ///< together with the vertical RANSAC planes (walls)
  float status_inlier_deg = 10.f;      ///< a normal within this of up or of the horizon counts as on a Manhattan plane
  float min_support = 0.3f;            ///< MANHATTAN needs this share of normals on horizontal or vertical surfaces
  int min_horizontal = 30;             ///< ... or this many on horizontal surfaces
  int max_planes = 5;                  ///< MANHATTAN: vertical RANSAC planes that refine the up direction
  int plane_min_points = 100;          ///< ... each with at least this many inliers
  float plane_distance = 0.03f;        ///< ... inlier distance (m)
  int threads = 1;                     ///< for normal estimation of unorganised clouds
};

/** \brief The outcome of gravity estimation. */
struct GravityEstimate
{
  GravityStatus status = GravityStatus::FAILED;
  Eigen::Matrix3f Rtilt = Eigen::Matrix3f::Identity (); ///< tilt only: p_up = Rtilt * (x, z, -y)
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ ();       ///< estimated up in the (x, z, -y) frame
  float confidence = 0.f; ///< heuristic in [0, 1]: 1 for OK, >= 0.5 for FLOOR, < 0.5 for MANHATTAN, 0 otherwise
  int num_points = 0;     ///< valid input points seen
  int num_normals = 0;    ///< sampled points with normals
  int floor_inliers = 0;  ///< RANSAC inliers of the floor (0 when none was accepted)
  Eigen::Vector4f floor_plane = Eigen::Vector4f::Zero (); ///< floor in the (x, z, -y) frame, normal along up
  UpEstimate manhattan; ///< the Manhattan-frame estimate (also computed when the floor wins)
  std::string message;  ///< one line: what was used, or why it fell back / failed

  /** \brief Tilt angle (radians) of the estimate: between up and the camera's own up. */
  float
  tiltAngle () const;

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief One plane found by \ref PlaneFitter::fitParallelPlanes. */
struct PlaneFit
{
  Eigen::Vector4f plane = Eigen::Vector4f::Zero (); ///< unit normal, offset
  int inliers = 0;
};

/** \brief The plane fits (RANSAC) the PCL-free cores ask for, on the points and normals they were given.
 *
 * The cores choose the candidates (indices into their points) and judge the planes; an implementation fits them
 * (pcl_dss_filters implements it with pcl::SACSegmentation, keeping PCL out of the cores).
 */
class PlaneFitter
{
public:
  virtual ~PlaneFitter () = default;

  /** \brief A plane among \a candidates whose normal lies within \a eps_angle (radians) of \a axis, with points
   * within \a distance (m); the plane normal is oriented along \a axis. \return the number of inliers, 0 if none. */
  virtual int
  fitPlaneAlongAxis (const std::vector<int>& candidates, const Eigen::Vector3f& axis, float eps_angle, float distance,
                     Eigen::Vector4f& plane)
      = 0;

  /** \brief Up to \a max_planes planes parallel to \a axis (vertical planes for axis = up) among \a candidates, one
   * after the other, each with at least \a min_inliers inliers. */
  virtual std::vector<PlaneFit>
  fitParallelPlanes (const std::vector<int>& candidates, const Eigen::Vector3f& axis, float eps_angle, float distance,
                     int max_planes, int min_inliers)
      = 0;
};

/** \brief Parameters of \ref findFloorPlane (gravity and room stages pass theirs). */
struct FloorSearchParams
{
  float normal_deg = 15.f;       ///< an upward normal within this of up marks a floor candidate ...
  float min_below = 0.3f;        ///< ... that lies at least this far (m) below the camera (the origin)
  float bin = 0.03f;             ///< height histogram bin (m) of the lowest-level search
  int min_count = 150;           ///< the level needs this many candidates (the caller's floor minimum)
  float band = 0.1f;             ///< RANSAC candidates lie within this (m) of the level
  float distance = 0.02f;        ///< RANSAC inlier distance (m)
  float max_deviation_deg = 8.f; ///< the plane normal lies within this of up
};

/** \brief The floor search of a stage's parameters (\ref GravityEstimationParams or \ref RoomLayoutParams: their
 * floor_* fields), with the plane's allowed deviation from up \a max_deviation_deg and the minimum count
 * max (floor_min_points, floor_min_fraction x \a num_normals). */
template <typename StageParams>
FloorSearchParams
floorSearchParams (const StageParams& p, float max_deviation_deg, int num_normals)
{
  FloorSearchParams fp;
  fp.normal_deg = p.floor_normal_deg;
  fp.min_below = p.floor_min_below;
  fp.bin = p.floor_bin;
  fp.min_count = std::max (p.floor_min_points, static_cast<int> (p.floor_min_fraction * num_normals));
  fp.band = p.floor_band;
  fp.distance = p.floor_distance;
  fp.max_deviation_deg = max_deviation_deg;
  return fp;
}

/** \brief The floor finder of the gravity and room stages: the lowest well-supported height level
 * (\ref findLowestLevel) of the upward-facing points below the camera, then a plane fit (\a fitter) among the
 * candidates near that level, its normal near \a up.
 * \param[in] points sampled points (the camera at the origin)
 * \param[in] normals their unit normals (same size), facing the camera
 * \param[in] up the up direction of the frame of \a points
 * \param[out] plane the plane (normal along \a up); unchanged when no level is found
 * \return the plane's inliers; 0 when no level qualifies or no plane was found */
int
findFloorPlane (const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                const Eigen::Vector3f& up, const FloorSearchParams& params, PlaneFitter& fitter,
                Eigen::Vector4f& plane);

/** \brief The PCL-free core of gravity estimation: Rtilt from sampled points with surface normals.
 *
 * The Manhattan up direction of the normals (\ref estimateUpDirection), then the floor (\ref findFloorPlane): its
 * normal is gravity (FLOOR), refined with vertical planes (walls) when the floor patch is small; when the floor is
 * barely visible the Manhattan direction refined by vertical planes (MANHATTAN); else identity (FALLBACK).
 * \param[in] num_points valid points of the input (for the result; the caller checks params.min_points)
 * \param[in] points sampled points with normals, (x, z, -y) frame of the camera
 * \param[in] normals their unit normals (same size), facing the camera
 * \param[in] fitter plane fits on \a points (and \a normals)
 * \return the estimate; never FAILED (that is the caller's verdict on too few points) */
GravityEstimate
estimateGravityFromNormals (int num_points, const std::vector<Eigen::Vector3f>& points,
                            const std::vector<Eigen::Vector3f>& normals, PlaneFitter& fitter,
                            const GravityEstimationParams& params = GravityEstimationParams ());

/** \brief The axis swap of DESIGN.md: camera (x, y, z) -> (x, z, -y). */
Eigen::Matrix3f
cameraToTiltFrame ();

} // namespace dss
} // namespace pcl
