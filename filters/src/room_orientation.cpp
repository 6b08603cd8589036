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
constexpr float kDeg = 3.14159265358979323846f / 180.f;

Eigen::Matrix3f
flipYZ ()
{
  Eigen::Matrix3f p;
  p << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return p;
}
constexpr const char* kWhere = "pcl::dss::RoomOrientation::compute";

/** z of the valid points of \a cloud; throws when fewer than params.min_points. */
std::vector<float>
validHeights (const pcl::PointCloud<pcl::PointXYZ>& cloud, const RoomLayoutParams& params)
{
  std::vector<float> all_z;
  all_z.reserve (cloud.size ());
  for (const auto& p : cloud)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      all_z.push_back (p.z);
  if (all_z.size () < static_cast<std::size_t> (std::max (0, params.min_points)))
    DSS_THROW (InvalidInput, kWhere,
               "only " + std::to_string (all_z.size ()) + " valid points (need " + std::to_string (params.min_points)
                   + ")");
  return all_z;
}

/** Yaw and floor from the sampled points with their normals (\a pts, \a nrm: facing the camera) and every sampled
 * point (\a cloud, whose valid heights are \a all_z). */
RoomLayout
layoutFromNormals (const pcl::PointCloud<pcl::PointXYZ>& cloud, std::vector<float> all_z,
                   const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& pts,
                   const pcl::PointCloud<pcl::Normal>::ConstPtr& nrm, const RoomLayoutParams& params);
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
  return layoutFromNormals (*sample.cloud, validHeights (*sample.cloud, params), sample.points, sample.normals, params);
}

RoomLayout
estimateRoomLayout (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                    const pcl::PointCloud<pcl::Normal>::ConstPtr& given, const RoomLayoutParams& params)
{
  if (!cloud)
    DSS_THROW (InvalidInput, kWhere, "no input cloud");
  if (given && given->size () != cloud->size ())
    DSS_THROW (InvalidInput, kWhere, "normals do not match the cloud");
  std::vector<float> all_z = validHeights (*cloud, params);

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
  return layoutFromNormals (*cloud, std::move (all_z), pts, nrm, params);
}

namespace {
RoomLayout
layoutFromNormals (const pcl::PointCloud<pcl::PointXYZ>& cloud, std::vector<float> all_z,
                   const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& pts,
                   const pcl::PointCloud<pcl::Normal>::ConstPtr& nrm, const RoomLayoutParams& params)
{
  RoomLayout out;
  out.num_points = static_cast<int> (all_z.size ());
  out.num_normals = static_cast<int> (nrm->size ());

  // yaw
  const std::vector<Eigen::Vector3f> normals = detail::toEigen (*nrm);
  // area weights: a sample stands for a patch growing with the squared range (camera at the origin), so distant
  // walls are not outvoted by the sides of nearby furniture turned off the room's axes
  std::vector<float> area;
  if (params.yaw_area_weights && normals.size () == pts->size ()) {
    area.reserve (pts->size ());
    for (const auto& p : *pts) {
      const float r = std::clamp (p.getVector3fMap ().norm (), params.yaw_min_range, params.yaw_max_range);
      area.push_back (r * r);
    }
  }
  const YawEstimate ye = estimateRoomYaw (normals, params.yaw, area.empty () ? nullptr : &area);
  out.yaw_valid = ye.valid;
  out.yaw = ye.valid ? ye.yaw : 0.f;
  if (ye.valid && params.max_planes > 0) {
    // refine with RANSAC wall planes: point fits are not biased by depth noise the way local normals are
    std::vector<int> cand;
    const double win = 15.0 * kDeg, q = 3.14159265358979323846 / 2.0;
    for (std::size_t i = 0; i < nrm->size (); ++i) {
      const auto& n = (*nrm)[i];
      if (!(std::abs (n.normal_z) < params.yaw.max_normal_z))
        continue;
      double d = std::fmod (std::atan2 (n.normal_y, n.normal_x) - ye.yaw + q / 2.0, q);
      if (d < 0.0)
        d += q;
      if (std::abs (d - q / 2.0) <= win)
        cand.push_back (static_cast<int> (i));
    }
    const auto planes = detail::extractVerticalPlanes (
        pts, cand, Eigen::Vector3f::UnitZ (), 10.f * kDeg, params.plane_distance, params.max_planes,
        std::max (params.plane_min_points, static_cast<int> (0.03f * out.num_normals)));
    std::vector<Eigen::Vector3f> pn;
    std::vector<float> pw;
    for (const auto& p : planes) {
      pn.push_back (p.plane.head<3> ());
      pw.push_back (static_cast<float> (p.inliers));
    }
    int used = 0;
    const float refined = refineYawFromPlanes (pn, pw, ye.yaw, 8.f, &used);
    if (used > 0) {
      out.yaw = refined;
      out.yaw_planes = used;
    }
  }
  out.yaw_confidence = ye.confidence;
  out.yaw_support = ye.support;

  // floor: the lowest horizontal plane of upward-facing points below the camera, accepted only where next to no
  // point of the scene lies below it (a table top or a bed seen over a hidden floor has legs, walls and furniture
  // sides below it; then the floor is no visible plane and the estimate falls back to a flagged percentile)
  const FloorSearchParams fp = floorSearchParams (params, params.floor_eps_deg, out.num_normals);
  const int floor_min = fp.min_count;
  detail::PclPlaneFitter fitter (pts, nrm);
  Eigen::Vector4f plane = Eigen::Vector4f::Zero ();
  const int n
      = findFloorPlane (detail::toEigen (*pts), detail::toEigen (*nrm), Eigen::Vector3f::UnitZ (), fp, fitter, plane);
  if (n > 0 && n >= floor_min) {
    // the camera's distance to the plane: unlike the inliers' z it does not depend on a small residual tilt of
    // the upright frame (1 degree moves floor points 5 m away by 9 cm)
    const float h = -plane (3);
    // points of the whole sample (with or without normals) clearly below the plane
    std::size_t below = 0;
    for (const auto& p : cloud)
      below += plane.head<3> ().dot (p.getVector3fMap ()) + plane (3) < -params.floor_below_margin; // NaN: false
    out.floor_points_below = static_cast<int> (below);
    const double allowed = std::max (static_cast<double> (params.floor_max_below_points),
                                     static_cast<double> (params.floor_max_below_fraction) * all_z.size ());
    if (static_cast<double> (below) <= allowed) {
      out.floor_height = h;
      out.floor_from_plane = true;
      out.floor_inliers = n;
      out.floor_plane = plane;
    }
  }
  if (!out.floor_from_plane) {
    const float q = std::clamp (params.fallback_percentile, 0.f, 1.f);
    auto k = all_z.begin () + static_cast<std::ptrdiff_t> (q * static_cast<float> (all_z.size () - 1));
    std::nth_element (all_z.begin (), k, all_z.end ());
    out.floor_height = *k;
  }
  return out;
}
} // namespace

} // namespace dss
} // namespace pcl

template class PCL_EXPORTS pcl::dss::RoomOrientation<pcl::PointXYZ>;
template class PCL_EXPORTS pcl::dss::RoomOrientation<pcl::PointXYZRGB>;
template class PCL_EXPORTS pcl::dss::RoomOrientation<pcl::PointXYZRGBA>;
