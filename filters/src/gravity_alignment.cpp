/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/impl/gravity_alignment.hpp>

#include "surface_normals.h"

#include <cmath>
#include <cstdio>

namespace pcl {
namespace dss {

namespace {
constexpr float kDeg = 3.14159265358979323846f / 180.f;
} // namespace

const char*
toString (GravityStatus status)
{
  switch (status) {
  case GravityStatus::OK:
    return "OK";
  case GravityStatus::FLOOR:
    return "FLOOR";
  case GravityStatus::MANHATTAN:
    return "MANHATTAN";
  case GravityStatus::FALLBACK:
    return "FALLBACK";
  case GravityStatus::FAILED:
    return "FAILED";
  }
  return "UNKNOWN";
}

Eigen::Matrix3f
cameraToTiltFrame ()
{
  Eigen::Matrix3f p;
  p << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return p;
}

float
GravityEstimate::tiltAngle () const
{
  const Eigen::Vector3d u = up.cast<double> ();
  return static_cast<float> (std::atan2 (u.head<2> ().norm (), u.z ()));
}

GravityEstimate
estimateGravity (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const GravityEstimationParams& params)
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
    est.message = "only " + std::to_string (valid) + " valid points (need " + std::to_string (params.min_points) +
                  ")";
    return est;
  }

  detail::NormalSampleParams np;
  np.voxel_leaf = params.voxel_leaf;
  np.normal_radius = params.normal_radius;
  np.smoothing = params.normal_smoothing;
  np.threads = params.threads;
  auto pts = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  auto nrm = pcl::make_shared<pcl::PointCloud<pcl::Normal>> ();
  detail::computeSampleNormals (cloud, np, cameraToTiltFrame (), *pts, *nrm);
  est.num_normals = static_cast<int> (nrm->size ());
  if (est.num_normals < params.min_normals) {
    est.status = GravityStatus::FALLBACK;
    est.message = "only " + std::to_string (est.num_normals) + " surface normals (need " +
                  std::to_string (params.min_normals) + "): camera assumed level";
    return est;
  }

  const std::vector<Eigen::Vector3f> normals = detail::toEigen (*nrm);
  est.manhattan = estimateUpDirection (normals, Eigen::Vector3f::UnitZ (), params.up);
  const Eigen::Vector3f u = est.manhattan.up;

  // Floor: the lowest well-supported level of upward-facing points below the camera, then RANSAC on it.
  const float cos_floor = std::cos (params.floor_normal_deg * kDeg);
  std::vector<int> up_idx;
  std::vector<float> heights;
  for (std::size_t i = 0; i < pts->size (); ++i) {
    const Eigen::Vector3f n = (*nrm)[i].getNormalVector3fMap ();
    const float h = (*pts)[i].getVector3fMap ().dot (u);
    if (n.dot (u) > cos_floor && h < -params.floor_min_below) {
      up_idx.push_back (static_cast<int> (i));
      heights.push_back (h);
    }
  }
  const int floor_min =
      std::max (params.floor_min_points, static_cast<int> (params.floor_min_fraction * est.num_normals));
  LevelParams lp;
  lp.bin = params.floor_bin;
  lp.min_fraction = 0.f;
  lp.min_count = floor_min;
  float level = 0.f;
  bool floor_ok = false;
  if (findLowestLevel (heights, level, lp)) {
    std::vector<int> cand;
    for (std::size_t k = 0; k < up_idx.size (); ++k)
      if (std::abs (heights[k] - level) <= params.floor_band)
        cand.push_back (up_idx[k]);
    Eigen::Vector4f plane;
    const int inl = detail::fitPlaneAlongAxis (pts, nrm, cand, u, params.floor_max_deviation_deg * kDeg,
                                               params.floor_distance, plane);
    if (inl >= floor_min && plane.head<3> ().dot (u) > std::cos (params.floor_max_deviation_deg * kDeg)) {
      floor_ok = true;
      est.floor_inliers = inl;
      est.floor_plane = plane;
      est.up = plane.head<3> ().normalized ();
    }
  }

  const float support = est.manhattan.support ();
  char buf[160];
  if (floor_ok) {
    est.status = GravityStatus::FLOOR;
    est.confidence = 0.5f + 0.5f * std::min (1.f, support / 0.6f);
    std::snprintf (buf, sizeof (buf), "floor plane with %d of %d sampled points, %.1f m below the camera",
                   est.floor_inliers, est.num_normals, static_cast<double> (est.floor_plane (3)));
    est.message = buf;
  }
  else if (support >= params.min_support || est.manhattan.horizontal_support >= params.min_horizontal) {
    est.status = GravityStatus::MANHATTAN;
    est.up = u;
    est.confidence = 0.49f * std::min (1.f, support / 0.6f) * (est.manhattan.constrained ? 1.f : 0.5f);
    std::snprintf (buf, sizeof (buf), "no floor; Manhattan up from %d horizontal + %d vertical of %d normals%s",
                   est.manhattan.horizontal_support, est.manhattan.vertical_support, est.num_normals,
                   est.manhattan.constrained ? "" : " (one wall direction only: roll from the camera)");
    est.message = buf;
  }
  else {
    est.status = GravityStatus::FALLBACK;
    est.up = Eigen::Vector3f::UnitZ ();
    std::snprintf (buf, sizeof (buf),
                   "no floor and no Manhattan structure (%.0f%% of %d normals on planes): camera assumed level",
                   100.0 * support, est.num_normals);
    est.message = buf;
  }
  est.Rtilt = tiltRotationFromUp (est.up);
  return est;
}

} // namespace dss
} // namespace pcl

PCL_INSTANTIATE_GravityAlignment (pcl::PointXYZ)
PCL_INSTANTIATE_GravityAlignment (pcl::PointXYZRGB)
PCL_INSTANTIATE_GravityAlignment (pcl::PointXYZRGBA)
