/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/impl/room_orientation.hpp>
#include <pcl/dss/filters/room_orientation.h>

#include "surface_normals.h"

#include <pcl/dss/common/error.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {

namespace {
Eigen::Matrix3f
flipYZ ()
{
  Eigen::Matrix3f p;
  p << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return p;
}
constexpr const char* kWhere = "pcl::dss::RoomOrientation::compute";

/** The core on PCL clouds: \a cloud every sampled point, \a pts and \a nrm the ones with normals. */
RoomLayout
layoutFromNormals (const pcl::PointCloud<pcl::PointXYZ>& cloud, const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& pts,
                   const pcl::PointCloud<pcl::Normal>::ConstPtr& nrm, const RoomLayoutParams& params)
{
  detail::PclPlaneFitter fitter (pts, nrm);
  return estimateRoomLayoutFromNormals (detail::toEigen (cloud), detail::toEigen (*pts), detail::toEigen (*nrm), fitter,
                                        params);
}
} // namespace

RoomLayout
estimateRoomLayout (const UprightSample& sample, const RoomLayoutParams& params)
{
  if (!sample.cloud || !sample.points || !sample.normals)
    DSS_THROW (InvalidInput, kWhere, "incomplete upright sample (a null cloud, points or normals)");
  if (sample.points->size () != sample.normals->size ())
    DSS_THROW (InvalidInput, kWhere,
               "upright sample: " + std::to_string (sample.normals->size ()) + " normals for "
                   + std::to_string (sample.points->size ()) + " points");
  return layoutFromNormals (*sample.cloud, sample.points, sample.normals, params);
}

RoomLayout
estimateRoomLayout (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                    const pcl::PointCloud<pcl::Normal>::ConstPtr& given, const RoomLayoutParams& params)
{
  if (!cloud)
    DSS_THROW (InvalidInput, kWhere, "no input cloud");
  if (given && given->size () != cloud->size ())
    DSS_THROW (InvalidInput, kWhere, "normals do not match the cloud");

  auto pts = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  auto nrm = pcl::make_shared<pcl::PointCloud<pcl::Normal>> ();
  if (given) {
    std::vector<std::size_t> ok;
    for (std::size_t i = 0; i < cloud->size (); ++i) {
      const auto& p = (*cloud)[i];
      const auto& n = (*given)[i];
      const Eigen::Vector3f nv (n.normal_x, n.normal_y, n.normal_z);
      if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z) && nv.allFinite () && nv.norm () > 0.5f)
        ok.push_back (i);
    }
    const std::size_t cap = static_cast<std::size_t> (std::max (1, params.max_given_normals));
    const double step = ok.size () > cap ? static_cast<double> (ok.size ()) / cap : 1.0;
    for (double k = 0.0; k < static_cast<double> (ok.size ()); k += step) {
      const std::size_t i = ok[static_cast<std::size_t> (k)];
      pts->push_back ((*cloud)[i]);
      pcl::Normal n = (*given)[i];
      Eigen::Vector3f nv = n.getNormalVector3fMap ().normalized ();
      if (nv.dot ((*cloud)[i].getVector3fMap ()) > 0.f) // face the viewpoint at the origin, as computed ones do
        nv = -nv;
      n.normal_x = nv.x ();
      n.normal_y = nv.y ();
      n.normal_z = nv.z ();
      nrm->push_back (n);
    }
  } else {
    detail::NormalSampleParams np;
    np.voxel_leaf = params.voxel_leaf;
    np.normal_radius = params.normal_radius;
    np.smoothing = params.normal_smoothing;
    np.threads = params.threads;
    const bool organised = cloud->height >= 8 && cloud->width >= 8
                           && static_cast<std::size_t> (cloud->width) * cloud->height == cloud->size ();
    if (organised) {
      // integral-image normals want z = depth: go to a camera-like frame (x, -z, y) and back
      auto cam = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (*cloud);
      const Eigen::Matrix3f back = flipYZ ().transpose ();
      for (auto& p : *cam)
        p.getVector3fMap () = back * p.getVector3fMap ();
      detail::computeSampleNormals (cam, np, flipYZ (), *pts, *nrm);
    } else
      detail::computeSampleNormals (cloud, np, Eigen::Matrix3f::Identity (), *pts, *nrm);
  }
  return layoutFromNormals (*cloud, pts, nrm, params);
}

} // namespace dss
} // namespace pcl

template class PCL_EXPORTS pcl::dss::RoomOrientation<pcl::PointXYZ>;
template class PCL_EXPORTS pcl::dss::RoomOrientation<pcl::PointXYZRGB>;
template class PCL_EXPORTS pcl::dss::RoomOrientation<pcl::PointXYZRGBA>;
