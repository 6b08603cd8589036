/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/impl/gravity_alignment.hpp>

#include "surface_normals.h"

#include <cmath>
#include <string>

namespace pcl {
namespace dss {

namespace {
/** estimateGravity without the sample: \a pts and \a nrm get the sampled points with normals, (x, z, -y) frame
 * (left empty when the estimate fails before computing normals). */
GravityEstimate
estimateInTiltFrame (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const GravityEstimationParams& params,
                     const pcl::PointCloud<pcl::PointXYZ>::Ptr& pts, const pcl::PointCloud<pcl::Normal>::Ptr& nrm)
{
  GravityEstimate est;
  if (!cloud) {
    est.message = "no input cloud";
    return est;
  }
  int valid = 0;
  for (const auto& p : *cloud)
    valid += std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z);
  est.num_points = valid;
  if (valid < params.min_points) {
    est.message = "only " + std::to_string (valid) + " valid points (need " + std::to_string (params.min_points) + ")";
    return est;
  }
  detail::NormalSampleParams np;
  np.voxel_leaf = params.voxel_leaf;
  np.normal_radius = params.normal_radius;
  np.smoothing = params.normal_smoothing;
  np.threads = params.threads;
  detail::computeSampleNormals (cloud, np, cameraToTiltFrame (), *pts, *nrm);
  detail::PclPlaneFitter fitter (pts, nrm);
  return estimateGravityFromNormals (valid, detail::toEigen (*pts), detail::toEigen (*nrm), fitter, params);
}
} // namespace

GravityEstimate
estimateGravity (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const GravityEstimationParams& params,
                 UprightSample* sample)
{
  auto pts = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  auto nrm = pcl::make_shared<pcl::PointCloud<pcl::Normal>> ();
  GravityEstimate est = estimateInTiltFrame (cloud, params, pts, nrm);
  if (!sample)
    return est;
  *sample = UprightSample ();
  if (est.status == GravityStatus::FAILED)
    return est;
  // the upright frame of the estimate: Rtilt * (x, z, -y); pts and nrm are in (x, z, -y) already
  const Eigen::Matrix3f R = est.Rtilt * cameraToTiltFrame ();
  sample->cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (*cloud);
  for (auto& p : *sample->cloud)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      p.getVector3fMap () = R * p.getVector3fMap ();
  for (auto& p : *pts)
    p.getVector3fMap () = est.Rtilt * p.getVector3fMap ();
  for (auto& n : *nrm)
    n.getNormalVector3fMap () = est.Rtilt * n.getNormalVector3fMap ();
  sample->points = pts;
  sample->normals = nrm;
  return est;
}

} // namespace dss
} // namespace pcl

template class PCL_EXPORTS pcl::dss::GravityAlignment<pcl::PointXYZ>;
template class PCL_EXPORTS pcl::dss::GravityAlignment<pcl::PointXYZRGB>;
template class PCL_EXPORTS pcl::dss::GravityAlignment<pcl::PointXYZRGBA>;
