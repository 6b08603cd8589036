/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal helpers of pcl_dss_filters (not installed): sampled surface normals and axis-constrained plane fits.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <pcl/dss/filters/gravity_core.h>

#include <Eigen/Core>

#include <vector>

namespace pcl {
namespace dss {
namespace detail {

/** \brief How normals are computed on a (sampled) cloud. */
struct NormalSampleParams
{
  float voxel_leaf = 0.05f;       ///< unorganised clouds: pcl::VoxelGrid leaf (m) before normal estimation
  float normal_radius = 0.12f;    ///< unorganised clouds: pcl::NormalEstimationOMP radius (m)
  float smoothing = 6.f;          ///< organised clouds: integral-image smoothing size (pixels of the sample)
  float max_depth_change = 0.05f; ///< organised clouds: depth-change factor (border detection)
  int threads = 1;
};

/** \brief Points with finite normals.
 *
 * \a cloud is organised (height > 1) with z = depth along the viewing ray (camera-like frame): normals from
 * pcl::IntegralImageNormalEstimation; or unorganised: pcl::VoxelGrid then pcl::NormalEstimationOMP. Normals face
 * the origin (the viewpoint). Output points and normals are rotated by \a R (e.g. into the (x, z, -y) frame).
 */
void
computeSampleNormals (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const NormalSampleParams& params,
                      const Eigen::Matrix3f& R, pcl::PointCloud<pcl::PointXYZ>& points,
                      pcl::PointCloud<pcl::Normal>& normals);

/** \brief RANSAC plane (pcl::SACSegmentationFromNormals, SACMODEL_NORMAL_PARALLEL_PLANE) among \a candidates
 * whose normal lies within \a eps_angle (radians) of \a axis, least-squares refined. The plane normal is returned
 * oriented along \a axis. \return the number of inliers (0 if none found). */
int
fitPlaneAlongAxis (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points,
                   const pcl::PointCloud<pcl::Normal>::ConstPtr& normals, const std::vector<int>& candidates,
                   const Eigen::Vector3f& axis, float eps_angle, float distance, Eigen::Vector4f& plane);

/** \brief Up to \a max_planes planes parallel to \a axis (vertical planes for axis = up) among \a candidates, by
 * sequential RANSAC (pcl::SACSegmentation, SACMODEL_PARALLEL_PLANE, least-squares refined), each with at least
 * \a min_inliers inliers. At most \a max_candidates candidates (evenly strided) are used. */
std::vector<PlaneFit>
extractVerticalPlanes (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points, const std::vector<int>& candidates,
                       const Eigen::Vector3f& axis, float eps_angle, float distance, int max_planes, int min_inliers,
                       int max_candidates = 6000);

/** \brief The normals of \a normals as Eigen vectors (finite ones, in order). */
std::vector<Eigen::Vector3f>
toEigen (const pcl::PointCloud<pcl::Normal>& normals);

/** \brief The points of \a points as Eigen vectors (all of them, in order). */
std::vector<Eigen::Vector3f>
toEigen (const pcl::PointCloud<pcl::PointXYZ>& points);

/** \brief The \ref PlaneFitter of the PCL-free cores on PCL's RANSAC: \ref fitPlaneAlongAxis and
 * \ref extractVerticalPlanes on \a points and \a normals. */
class PclPlaneFitter : public PlaneFitter
{
public:
  PclPlaneFitter (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points,
                  const pcl::PointCloud<pcl::Normal>::ConstPtr& normals)
      : points_ (points), normals_ (normals)
  {}

  int
  fitPlaneAlongAxis (const std::vector<int>& candidates, const Eigen::Vector3f& axis, float eps_angle, float distance,
                     Eigen::Vector4f& plane) override
  {
    return detail::fitPlaneAlongAxis (points_, normals_, candidates, axis, eps_angle, distance, plane);
  }

  std::vector<PlaneFit>
  fitParallelPlanes (const std::vector<int>& candidates, const Eigen::Vector3f& axis, float eps_angle, float distance,
                     int max_planes, int min_inliers) override
  {
    return detail::extractVerticalPlanes (points_, candidates, axis, eps_angle, distance, max_planes, min_inliers);
  }

private:
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr points_;
  pcl::PointCloud<pcl::Normal>::ConstPtr normals_;
};

} // namespace detail
} // namespace dss
} // namespace pcl
