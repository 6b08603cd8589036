/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/memory.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace pcl {
namespace dss {

/** \brief The sampled points and surface normals a gravity estimate ran on, rotated into its upright frame.
 *
 * \ref GravityAlignment keeps the one of its last estimate (\ref GravityAlignment::getUprightSample), and
 * \ref RoomOrientation takes it (\ref RoomOrientation::setUprightSample) instead of sampling the upright cloud and
 * computing its normals a second time: the per-frame job of gravity, then yaw and floor, samples and estimates
 * normals once.
 */
struct UprightSample
{
  using Ptr = pcl::shared_ptr<UprightSample>;
  using ConstPtr = pcl::shared_ptr<const UprightSample>;

  /** \brief Every sampled point, upright frame. An organised input gives the block grid of the sampler (NaN where a
   * block had no valid point); an unorganised one, its valid points. */
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud;
  /** \brief The sampled points that have a surface normal (upright frame; the voxel centroids on unorganised
   * input). */
  pcl::PointCloud<pcl::PointXYZ>::Ptr points;
  /** \brief Unit normals of \a points, same size, facing the camera at the origin. */
  pcl::PointCloud<pcl::Normal>::Ptr normals;
};

} // namespace dss
} // namespace pcl
