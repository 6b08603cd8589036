/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/room_core.h>

#include <pcl/dss/common/error.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

namespace {
constexpr float kDeg = 3.14159265358979323846f / 180.f;
constexpr const char* kWhere = "pcl::dss::RoomOrientation::compute";

/** z of the valid points of \a sample; throws when fewer than params.min_points. */
std::vector<float>
validHeights (const std::vector<Eigen::Vector3f>& sample, const RoomLayoutParams& params)
{
  std::vector<float> all_z;
  all_z.reserve (sample.size ());
  for (const auto& p : sample)
    if (std::isfinite (p.x ()) && std::isfinite (p.y ()) && std::isfinite (p.z ()))
      all_z.push_back (p.z ());
  if (all_z.size () < static_cast<std::size_t> (std::max (0, params.min_points)))
    DSS_THROW (InvalidInput, kWhere,
               "only " + std::to_string (all_z.size ()) + " valid points (need " + std::to_string (params.min_points)
                   + ")");
  return all_z;
}

/** The yaw: the histogram of the wall normals (area-weighted), refined by RANSAC wall planes near its peak (point
 * fits are not biased by depth noise the way local normals are). */
void
roomYaw (const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
         const RoomLayoutParams& params, PlaneFitter& fitter, RoomLayout& out)
{
  // area weights: a sample stands for a patch growing with the squared range (camera at the origin), so distant
  // walls are not outvoted by the sides of nearby furniture turned off the room's axes
  std::vector<float> area;
  if (params.yaw_area_weights && normals.size () == points.size ()) {
    area.reserve (points.size ());
    for (const auto& p : points) {
      const float r = std::clamp (p.norm (), params.yaw_min_range, params.yaw_max_range);
      area.push_back (r * r);
    }
  }
  const YawEstimate ye = estimateRoomYaw (normals, params.yaw, area.empty () ? nullptr : &area);
  out.yaw_valid = ye.valid;
  out.yaw = ye.valid ? ye.yaw : 0.f;
  if (ye.valid && params.max_planes > 0) {
    std::vector<int> cand;
    const double win = 15.0 * kDeg, q = 3.14159265358979323846 / 2.0;
    for (std::size_t i = 0; i < normals.size (); ++i) {
      const Eigen::Vector3f& n = normals[i];
      if (!(std::abs (n.z ()) < params.yaw.max_normal_z))
        continue;
      double d = std::fmod (std::atan2 (n.y (), n.x ()) - ye.yaw + q / 2.0, q);
      if (d < 0.0)
        d += q;
      if (std::abs (d - q / 2.0) <= win)
        cand.push_back (static_cast<int> (i));
    }
    const auto planes = fitter.fitParallelPlanes (
        cand, Eigen::Vector3f::UnitZ (), 10.f * kDeg, params.plane_distance, params.max_planes,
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
}

/** The floor: the lowest horizontal plane of upward-facing points below the camera, accepted only where next to no
 * point of the scene lies below it (a table top or a bed seen over a hidden floor has legs, walls and furniture
 * sides below it; then the floor is no visible plane and the estimate falls back to a flagged percentile of
 * \a all_z). */
void
roomFloor (const std::vector<Eigen::Vector3f>& sample, std::vector<float> all_z,
           const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
           const RoomLayoutParams& params, PlaneFitter& fitter, RoomLayout& out)
{
  const FloorSearchParams fp = floorSearchParams (params, params.floor_eps_deg, out.num_normals);
  Eigen::Vector4f plane = Eigen::Vector4f::Zero ();
  const int n = findFloorPlane (points, normals, Eigen::Vector3f::UnitZ (), fp, fitter, plane);
  if (n > 0 && n >= fp.min_count) {
    // the camera's distance to the plane: unlike the inliers' z it does not depend on a small residual tilt of
    // the upright frame (1 degree moves floor points 5 m away by 9 cm)
    const float h = -plane (3);
    // points of the whole sample (with or without normals) clearly below the plane
    std::size_t below = 0;
    for (const auto& p : sample)
      below += plane.head<3> ().dot (p) + plane (3) < -params.floor_below_margin; // NaN: false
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
}
} // namespace

RoomLayout
estimateRoomLayoutFromNormals (const std::vector<Eigen::Vector3f>& sample, const std::vector<Eigen::Vector3f>& points,
                               const std::vector<Eigen::Vector3f>& normals, PlaneFitter& fitter,
                               const RoomLayoutParams& params)
{
  if (points.size () != normals.size ())
    DSS_THROW (InvalidInput, kWhere,
               std::to_string (normals.size ()) + " normals for " + std::to_string (points.size ()) + " points");
  std::vector<float> all_z = validHeights (sample, params);
  RoomLayout out;
  out.num_points = static_cast<int> (all_z.size ());
  out.num_normals = static_cast<int> (normals.size ());
  roomYaw (points, normals, params, fitter, out);
  roomFloor (sample, std::move (all_z), points, normals, params, fitter, out);
  return out;
}

} // namespace dss
} // namespace pcl
