/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/gravity_core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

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

int
findFloorPlane (const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                const Eigen::Vector3f& up, const FloorSearchParams& params, PlaneFitter& fitter, Eigen::Vector4f& plane)
{
  const float cos_floor = std::cos (params.normal_deg * kDeg);
  std::vector<int> up_idx;
  std::vector<float> heights;
  for (std::size_t i = 0; i < points.size () && i < normals.size (); ++i) {
    const float h = points[i].dot (up);
    if (normals[i].dot (up) > cos_floor && h < -params.min_below) {
      up_idx.push_back (static_cast<int> (i));
      heights.push_back (h);
    }
  }
  LevelParams lp;
  lp.bin = params.bin;
  lp.min_fraction = 0.f;
  lp.min_count = params.min_count;
  float level = 0.f;
  if (!findLowestLevel (heights, level, lp))
    return 0;
  std::vector<int> cand;
  for (std::size_t k = 0; k < up_idx.size (); ++k)
    if (std::abs (heights[k] - level) <= params.band)
      cand.push_back (up_idx[k]);
  return fitter.fitPlaneAlongAxis (cand, up, params.max_deviation_deg * kDeg, params.distance, plane);
}

namespace {

/** Share of \a normals on Manhattan surfaces: within \a deg of +-\a u or of the horizon. */
float
manhattanShare (const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3f& u, float deg)
{
  int on_planes = 0;
  const float ch = std::cos (deg * kDeg), sv = std::sin (deg * kDeg);
  for (const auto& n : normals) {
    const float c = std::abs (n.dot (u));
    on_planes += (c > ch || c < sv);
  }
  return static_cast<float> (on_planes) / static_cast<float> (std::max<std::size_t> (1, normals.size ()));
}

/** Vertical RANSAC planes (walls, cabinet fronts) around \a u appended to \a pn with their inliers in \a pw: point
 * fits are not biased by depth noise the way local normals are. */
void
addVerticalPlanes (const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3f& u,
                   const GravityEstimationParams& params, PlaneFitter& fitter, std::vector<Eigen::Vector3f>& pn,
                   std::vector<float>& pw)
{
  std::vector<int> vert;
  const float sv = std::sin (20.f * kDeg);
  for (std::size_t i = 0; i < normals.size (); ++i)
    if (std::abs (normals[i].dot (u)) < sv)
      vert.push_back (static_cast<int> (i));
  const int num_normals = static_cast<int> (normals.size ());
  const auto planes
      = fitter.fitParallelPlanes (vert, u, 15.f * kDeg, params.plane_distance, params.max_planes,
                                  std::max (params.plane_min_points, static_cast<int> (0.03f * num_normals)));
  for (const auto& p : planes) {
    pn.push_back (p.plane.head<3> ());
    pw.push_back (static_cast<float> (p.inliers));
  }
}

/** FLOOR: up is the floor's normal (est.floor_plane), refined with the wall planes when the floor patch is small
 * (its normal is less certain than the walls around it). */
void
floorEstimate (const std::vector<Eigen::Vector3f>& normals, float support, const GravityEstimationParams& params,
               PlaneFitter& fitter, GravityEstimate& est)
{
  int wall_planes = 0;
  if (est.floor_inliers < params.floor_alone_fraction * est.num_normals) {
    // fit up to both, weighted by inliers
    std::vector<Eigen::Vector3f> pn{est.floor_plane.head<3> ()};
    std::vector<float> pw{static_cast<float> (est.floor_inliers)};
    addVerticalPlanes (normals, est.manhattan.up, params, fitter, pn, pw);
    wall_planes = static_cast<int> (pn.size ()) - 1;
    bool pinned = false;
    const Eigen::Vector3f ur = refineUpFromPlanes (pn, pw, est.up, 10.f, &pinned);
    if (pinned && wall_planes > 0
        && std::acos (std::clamp (ur.dot (est.up), -1.f, 1.f)) < params.floor_max_deviation_deg * kDeg)
      est.up = ur;
    else
      wall_planes = 0;
  }
  est.status = GravityStatus::FLOOR;
  est.confidence = 0.5f + 0.5f * std::min (1.f, support / 0.6f);
  char buf[200];
  std::snprintf (buf, sizeof (buf), "floor plane with %d of %d sampled points, %.2f m below the camera%s",
                 est.floor_inliers, est.num_normals, static_cast<double> (est.floor_plane (3)),
                 wall_planes > 0 ? (", refined with " + std::to_string (wall_planes) + " wall planes").c_str () : "");
  est.message = buf;
}

/** No floor, but Manhattan structure: MANHATTAN, up from the normals' estimate refined by RANSAC planes (the vertical
 * ones and the best horizontal one, \a horizontal with \a horizontal_inliers, if any); FALLBACK when nothing pins up
 * down. */
void
manhattanEstimate (const std::vector<Eigen::Vector3f>& normals, float support, const Eigen::Vector4f& horizontal,
                   int horizontal_inliers, const GravityEstimationParams& params, PlaneFitter& fitter,
                   GravityEstimate& est)
{
  const Eigen::Vector3f u = est.manhattan.up;
  std::vector<Eigen::Vector3f> pn;
  std::vector<float> pw;
  addVerticalPlanes (normals, u, params, fitter, pn, pw);
  if (horizontal_inliers > 0) {
    pn.push_back (horizontal.head<3> ());
    pw.push_back (static_cast<float> (horizontal_inliers));
  }
  const std::size_t n_vertical = pn.size () - (horizontal_inliers > 0 ? 1 : 0);
  bool pinned = false;
  const Eigen::Vector3f ur = refineUpFromPlanes (pn, pw, u, 10.f, &pinned);
  est.up = pinned ? ur : u;
  bool constrained = pinned || est.manhattan.constrained;
  const bool nothing_horizontal = !pinned && est.manhattan.horizontal_support < params.min_horizontal;
  char buf[200];
  if (nothing_horizontal && n_vertical == 0) {
    est.status = GravityStatus::FALLBACK;
    est.up = Eigen::Vector3f::UnitZ ();
    std::snprintf (buf, sizeof (buf),
                   "no floor, no horizontal surface and no wall plane (%d normals): camera assumed level",
                   est.num_normals);
    est.message = buf;
    return;
  }
  if (nothing_horizontal) {
    // The planes leave a direction free (one wall direction): the normals' own fit is not to be trusted (clutter
    // can tilt it anywhere); keep the camera's up as far as the wall allows it, i.e. the vector of the wall's plane
    // closest to the camera's up.
    const Eigen::Vector3f n = pn.front ().normalized ();
    const Eigen::Vector3f p = Eigen::Vector3f::UnitZ () - n.z () * n;
    if (p.norm () > 1e-3f)
      est.up = p.normalized ();
    constrained = false;
  }
  est.status = GravityStatus::MANHATTAN;
  est.confidence = 0.49f * std::min (1.f, support / 0.6f) * (constrained ? 1.f : 0.5f);
  std::snprintf (buf, sizeof (buf),
                 "no floor; Manhattan up from %d horizontal + %d vertical of %d normals, %zu planes%s",
                 est.manhattan.horizontal_support, est.manhattan.vertical_support, est.num_normals, pn.size (),
                 constrained ? "" : " (one wall direction only: roll from the camera)");
  est.message = buf;
}

} // namespace

GravityEstimate
estimateGravityFromNormals (int num_points, const std::vector<Eigen::Vector3f>& points,
                            const std::vector<Eigen::Vector3f>& normals, PlaneFitter& fitter,
                            const GravityEstimationParams& params)
{
  GravityEstimate est;
  est.num_points = num_points;
  est.num_normals = static_cast<int> (normals.size ());
  if (est.num_normals < params.min_normals) {
    est.status = GravityStatus::FALLBACK;
    est.message = "only " + std::to_string (est.num_normals) + " surface normals (need "
                  + std::to_string (params.min_normals) + "): camera assumed level";
    return est;
  }
  est.manhattan = estimateUpDirection (normals, Eigen::Vector3f::UnitZ (), params.up);
  const Eigen::Vector3f u = est.manhattan.up;

  // the floor: its plane counts as the best horizontal one when aligned with up, as the floor with enough inliers
  const FloorSearchParams fp = floorSearchParams (params, params.floor_max_deviation_deg, est.num_normals);
  Eigen::Vector4f plane = Eigen::Vector4f::Zero ();
  const int inl = findFloorPlane (points, normals, u, fp, fitter, plane);
  const bool aligned = plane.head<3> ().dot (u) > std::cos (params.floor_max_deviation_deg * kDeg);
  const bool floor_ok = inl >= fp.min_count && aligned;
  if (floor_ok) {
    est.floor_inliers = inl;
    est.floor_plane = plane;
    est.up = plane.head<3> ().normalized ();
  }
  // share of normals on Manhattan surfaces, at the looser status angle (normals of far surfaces are noisy)
  const float support = manhattanShare (normals, u, params.status_inlier_deg);
  if (floor_ok)
    floorEstimate (normals, support, params, fitter, est);
  else if (support >= params.min_support || est.manhattan.horizontal_support >= params.min_horizontal)
    manhattanEstimate (normals, support, plane, inl > 0 && aligned ? inl : 0, params, fitter, est);
  else {
    est.status = GravityStatus::FALLBACK;
    est.up = Eigen::Vector3f::UnitZ ();
    char buf[200];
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
