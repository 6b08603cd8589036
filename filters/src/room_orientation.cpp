/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/room_orientation.h>
#include <pcl/dss/filters/impl/room_orientation.hpp>

#include "surface_normals.h"

#include <pcl/dss/common/error.h>

#include <algorithm>
#include <cmath>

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
} // namespace

RoomLayout
estimateRoomLayout (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                    const pcl::PointCloud<pcl::Normal>::ConstPtr& given, const RoomLayoutParams& params)
{
  const char* where = "pcl::dss::RoomOrientation::compute";
  if (!cloud)
    DSS_THROW (InvalidInput, where, "no input cloud");
  if (given && given->size () != cloud->size ())
    DSS_THROW (InvalidInput, where, "normals do not match the cloud");
  RoomLayout out;
  std::vector<float> all_z;
  all_z.reserve (cloud->size ());
  for (const auto& p : *cloud)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      all_z.push_back (p.z);
  out.num_points = static_cast<int> (all_z.size ());
  if (out.num_points < params.min_points)
    DSS_THROW (InvalidInput, where,
               "only " + std::to_string (out.num_points) + " valid points (need " +
                   std::to_string (params.min_points) + ")");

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
      const Eigen::Vector3f nv = n.getNormalVector3fMap ().normalized ();
      n.normal_x = nv.x ();
      n.normal_y = nv.y ();
      n.normal_z = nv.z ();
      nrm->push_back (n);
    }
  }
  else {
    detail::NormalSampleParams np;
    np.voxel_leaf = params.voxel_leaf;
    np.normal_radius = params.normal_radius;
    np.smoothing = params.normal_smoothing;
    np.threads = params.threads;
    const bool organised = cloud->height >= 8 && cloud->width >= 8 &&
                           static_cast<std::size_t> (cloud->width) * cloud->height == cloud->size ();
    if (organised) {
      // integral-image normals want z = depth: go to a camera-like frame (x, -z, y) and back
      auto cam = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (*cloud);
      const Eigen::Matrix3f back = flipYZ ().transpose ();
      for (auto& p : *cam)
        p.getVector3fMap () = back * p.getVector3fMap ();
      detail::computeSampleNormals (cam, np, flipYZ (), *pts, *nrm);
    }
    else
      detail::computeSampleNormals (cloud, np, Eigen::Matrix3f::Identity (), *pts, *nrm);
  }
  out.num_normals = static_cast<int> (nrm->size ());

  // yaw
  const std::vector<Eigen::Vector3f> normals = detail::toEigen (*nrm);
  const YawEstimate ye = estimateRoomYaw (normals, params.yaw);
  out.yaw_valid = ye.valid;
  out.yaw = ye.valid ? ye.yaw : 0.f;
  out.yaw_confidence = ye.confidence;
  out.yaw_support = ye.support;

  // floor
  const float cos_floor = std::cos (params.floor_normal_deg * kDeg);
  std::vector<int> hidx;
  std::vector<float> heights;
  for (std::size_t i = 0; i < pts->size (); ++i)
    if (std::abs ((*nrm)[i].normal_z) > cos_floor) {
      hidx.push_back (static_cast<int> (i));
      heights.push_back ((*pts)[i].z);
    }
  const int floor_min =
      std::max (params.floor_min_points, static_cast<int> (params.floor_min_fraction * out.num_normals));
  LevelParams lp;
  lp.bin = params.floor_bin;
  lp.min_fraction = 0.f;
  lp.min_count = floor_min;
  float level = 0.f;
  if (findLowestLevel (heights, level, lp)) {
    std::vector<int> cand;
    for (std::size_t k = 0; k < hidx.size (); ++k)
      if (std::abs (heights[k] - level) <= params.floor_band)
        cand.push_back (hidx[k]);
    Eigen::Vector4f plane;
    std::vector<int> inliers;
    const int n = detail::fitPlaneAlongAxis (pts, nrm, cand, Eigen::Vector3f::UnitZ (),
                                             params.floor_eps_deg * kDeg, params.floor_distance, plane, &inliers);
    if (n >= floor_min) {
      std::vector<float> z;
      z.reserve (inliers.size ());
      for (const int i : inliers)
        z.push_back ((*pts)[static_cast<std::size_t> (i)].z);
      auto mid = z.begin () + static_cast<std::ptrdiff_t> (z.size () / 2);
      std::nth_element (z.begin (), mid, z.end ());
      out.floor_height = *mid;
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

} // namespace dss
} // namespace pcl

PCL_INSTANTIATE_RoomOrientation (pcl::PointXYZ)
PCL_INSTANTIATE_RoomOrientation (pcl::PointXYZRGB)
PCL_INSTANTIATE_RoomOrientation (pcl::PointXYZRGBA)
