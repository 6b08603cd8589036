/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/impl/gravity_alignment.hpp>

#include "surface_normals.h"

#include <algorithm>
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
  est.num_normals = static_cast<int> (nrm->size ());
  if (est.num_normals < params.min_normals) {
    est.status = GravityStatus::FALLBACK;
    est.message = "only " + std::to_string (est.num_normals) + " surface normals (need "
                  + std::to_string (params.min_normals) + "): camera assumed level";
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
  const int floor_min
      = std::max (params.floor_min_points, static_cast<int> (params.floor_min_fraction * est.num_normals));
  LevelParams lp;
  lp.bin = params.floor_bin;
  lp.min_fraction = 0.f;
  lp.min_count = floor_min;
  float level = 0.f;
  bool floor_ok = false;
  Eigen::Vector4f best_horizontal = Eigen::Vector4f::Zero ();
  int best_horizontal_inliers = 0;
  if (findLowestLevel (heights, level, lp)) {
    std::vector<int> cand;
    for (std::size_t k = 0; k < up_idx.size (); ++k)
      if (std::abs (heights[k] - level) <= params.floor_band)
        cand.push_back (up_idx[k]);
    Eigen::Vector4f plane;
    const int inl = detail::fitPlaneAlongAxis (pts, nrm, cand, u, params.floor_max_deviation_deg * kDeg,
                                               params.floor_distance, plane);
    const bool aligned = plane.head<3> ().dot (u) > std::cos (params.floor_max_deviation_deg * kDeg);
    if (inl > 0 && aligned) {
      best_horizontal = plane;
      best_horizontal_inliers = inl;
    }
    if (inl >= floor_min && aligned) {
      floor_ok = true;
      est.floor_inliers = inl;
      est.floor_plane = plane;
      est.up = plane.head<3> ().normalized ();
    }
  }

  // Share of normals on Manhattan surfaces, at the looser status angle (normals of far surfaces are noisy).
  int on_planes = 0;
  {
    const float ch = std::cos (params.status_inlier_deg * kDeg), sv = std::sin (params.status_inlier_deg * kDeg);
    for (const auto& n : normals) {
      const float c = std::abs (n.dot (u));
      on_planes += (c > ch || c < sv);
    }
  }
  const float support
      = static_cast<float> (on_planes) / static_cast<float> (std::max<std::size_t> (1, normals.size ()));
  // Vertical RANSAC planes (walls, cabinet fronts) around up: point fits are not biased by depth noise the way local
  // normals are.
  auto verticalPlanes = [&] (std::vector<Eigen::Vector3f>& pn, std::vector<float>& pw) {
    std::vector<int> vert;
    const float sv = std::sin (20.f * kDeg);
    for (std::size_t i = 0; i < nrm->size (); ++i)
      if (std::abs ((*nrm)[i].getNormalVector3fMap ().dot (u)) < sv)
        vert.push_back (static_cast<int> (i));
    const auto planes = detail::extractVerticalPlanes (
        pts, vert, u, 15.f * kDeg, params.plane_distance, params.max_planes,
        std::max (params.plane_min_points, static_cast<int> (0.03f * est.num_normals)));
    for (const auto& p : planes) {
      pn.push_back (p.plane.head<3> ());
      pw.push_back (static_cast<float> (p.inliers));
    }
  };
  char buf[200];
  int wall_planes = 0;
  if (floor_ok && est.floor_inliers < params.floor_alone_fraction * est.num_normals) {
    // a small floor patch: its normal is less certain than the walls around it; fit up to both (weighted by inliers)
    std::vector<Eigen::Vector3f> pn{est.floor_plane.head<3> ()};
    std::vector<float> pw{static_cast<float> (est.floor_inliers)};
    verticalPlanes (pn, pw);
    wall_planes = static_cast<int> (pn.size ()) - 1;
    bool pinned = false;
    const Eigen::Vector3f ur = refineUpFromPlanes (pn, pw, est.up, 10.f, &pinned);
    if (pinned && wall_planes > 0
        && std::acos (std::clamp (ur.dot (est.up), -1.f, 1.f)) < params.floor_max_deviation_deg * kDeg)
      est.up = ur;
    else
      wall_planes = 0;
  }
  if (floor_ok) {
    est.status = GravityStatus::FLOOR;
    est.confidence = 0.5f + 0.5f * std::min (1.f, support / 0.6f);
    std::snprintf (buf, sizeof (buf), "floor plane with %d of %d sampled points, %.2f m below the camera%s",
                   est.floor_inliers, est.num_normals, static_cast<double> (est.floor_plane (3)),
                   wall_planes > 0 ? (", refined with " + std::to_string (wall_planes) + " wall planes").c_str () : "");
    est.message = buf;
  } else if (support >= params.min_support || est.manhattan.horizontal_support >= params.min_horizontal) {
    // Refine with RANSAC planes: point fits are not biased by depth noise the way local normals are.
    std::vector<Eigen::Vector3f> pn;
    std::vector<float> pw;
    verticalPlanes (pn, pw);
    if (best_horizontal_inliers > 0) {
      pn.push_back (best_horizontal.head<3> ());
      pw.push_back (static_cast<float> (best_horizontal_inliers));
    }
    const std::size_t n_vertical = pn.size () - (best_horizontal_inliers > 0 ? 1 : 0);
    bool pinned = false;
    const Eigen::Vector3f ur = refineUpFromPlanes (pn, pw, u, 10.f, &pinned);
    est.up = pinned ? ur : u;
    bool constrained = pinned || est.manhattan.constrained;
    if (!pinned && est.manhattan.horizontal_support < params.min_horizontal && n_vertical > 0) {
      // Nothing horizontal and the planes leave a direction free (one wall direction): the normals' own fit is not
      // to be trusted (clutter can tilt it anywhere); keep the camera's up as far as the wall allows it, i.e. the
      // vector of the wall's plane closest to the camera's up.
      const Eigen::Vector3f n = pn.front ().normalized ();
      const Eigen::Vector3f p = Eigen::Vector3f::UnitZ () - n.z () * n;
      if (p.norm () > 1e-3f)
        est.up = p.normalized ();
      constrained = false;
    }
    est.status = GravityStatus::MANHATTAN;
    if (!pinned && est.manhattan.horizontal_support < params.min_horizontal && n_vertical == 0) {
      est.status = GravityStatus::FALLBACK;
      est.up = Eigen::Vector3f::UnitZ ();
      std::snprintf (buf, sizeof (buf),
                     "no floor, no horizontal surface and no wall plane (%d normals): camera assumed level",
                     est.num_normals);
      est.message = buf;
      est.Rtilt = tiltRotationFromUp (est.up);
      return est;
    }
    est.confidence = 0.49f * std::min (1.f, support / 0.6f) * (constrained ? 1.f : 0.5f);
    std::snprintf (buf, sizeof (buf),
                   "no floor; Manhattan up from %d horizontal + %d vertical of %d normals, %zu planes%s",
                   est.manhattan.horizontal_support, est.manhattan.vertical_support, est.num_normals, pn.size (),
                   constrained ? "" : " (one wall direction only: roll from the camera)");
    est.message = buf;
  } else {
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

PCL_INSTANTIATE_GravityAlignment (pcl::PointXYZ) PCL_INSTANTIATE_GravityAlignment (pcl::PointXYZRGB)
    PCL_INSTANTIATE_GravityAlignment (pcl::PointXYZRGBA)
