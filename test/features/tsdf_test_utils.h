/*
 * pcl_dss: shared helpers of the features tests (synthetic frames and a float64 brute-force TSDF reference).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <dss_test_utils.h>

#include <pcl/dss/common/camera.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace pcl {
namespace dss {
namespace test {

/** \brief A synthetic organised frame: a room corner (floor, back wall, side wall) with a few boxes in front, a
 * random camera tilt, depth noise and missing pixels, back-projected into the upright frame. */
struct SyntheticFrame
{
  CameraModel camera;
  std::vector<float> depth;      // metres, 0 = missing
  std::vector<float> points;     // upright, organised, NaN = missing
  std::vector<std::uint8_t> rgb; // per pixel
  TSDFFrame frame () const
  {
    TSDFFrame f;
    f.points = points.data ();
    f.rgb = rgb.data ();
    f.camera = camera;
    f.world_to_camera = camera.cameraToUpright ().transpose ();
    return f;
  }
};

/** Ray-cast a simple scene: camera at the origin of the camera frame, looking along +z. */
inline SyntheticFrame
makeSyntheticFrame (int width, int height, unsigned seed, float missing = 0.1f)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<float> U (0.f, 1.f);
  SyntheticFrame s;
  const float f = 0.8f * width;
  s.camera = CameraModel (f * (0.95f + 0.1f * U (rng)), f * (0.95f + 0.1f * U (rng)), 0.5f * width + 2.f * U (rng),
                          0.5f * height + 2.f * U (rng), width, height, U (rng) < 0.5f ? 1.f : 0.f);
  const float tilt = 0.25f * (U (rng) - 0.5f), roll = 0.1f * (U (rng) - 0.5f);
  s.camera.Rtilt = (Eigen::AngleAxisf (tilt, Eigen::Vector3f::UnitX ()) * Eigen::AngleAxisf (roll, Eigen::Vector3f::UnitY ()))
                       .toRotationMatrix ();
  // planes in the upright frame: n . p = d  (floor z = -1.2, wall y = 3.5, side wall x = 1.6) + boxes
  struct Box
  {
    Eigen::Vector3f lo, hi;
  };
  std::vector<Box> boxes;
  for (int b = 0; b < 3; ++b) {
    Eigen::Vector3f c (2.f * U (rng) - 1.f, 1.5f + 1.5f * U (rng), -1.2f);
    Eigen::Vector3f h (0.15f + 0.3f * U (rng), 0.15f + 0.3f * U (rng), 0.2f + 0.4f * U (rng));
    boxes.push_back ({c - Eigen::Vector3f (h.x (), h.y (), 0.f), c + Eigen::Vector3f (h.x (), h.y (), 2.f * h.z ())});
  }
  const Eigen::Matrix3f c2u = s.camera.cameraToUpright ();
  std::normal_distribution<float> N (0.f, 0.004f);
  s.depth.assign (static_cast<std::size_t> (width) * height, 0.f);
  s.rgb.resize (3 * s.depth.size ());
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t> (v) * width + u;
      const Eigen::Vector3f dc = s.camera.backProject (static_cast<float> (u), static_cast<float> (v), 1.f);
      const Eigen::Vector3f d = c2u * dc; // upright direction, depth-1 scaled
      float t = std::numeric_limits<float>::infinity ();
      int hit = 0;
      auto plane = [&] (int axis, float value, int id) {
        if (std::abs (d[axis]) > 1e-6f) {
          const float tt = value / d[axis];
          if (tt > 0.f && tt < t) {
            t = tt;
            hit = id;
          }
        }
      };
      plane (2, -1.2f, 1);
      plane (1, 3.5f, 2);
      plane (0, 1.6f, 3);
      for (std::size_t b = 0; b < boxes.size (); ++b) { // slab test
        float t0 = 0.f, t1 = t;
        for (int a = 0; a < 3 && t0 <= t1; ++a) {
          if (std::abs (d[a]) < 1e-9f) {
            if (0.f < boxes[b].lo[a] || 0.f > boxes[b].hi[a])
              t0 = t1 + 1.f;
            continue;
          }
          float ta = boxes[b].lo[a] / d[a], tb = boxes[b].hi[a] / d[a];
          if (ta > tb)
            std::swap (ta, tb);
          t0 = std::max (t0, ta);
          t1 = std::min (t1, tb);
        }
        if (t0 <= t1 && t0 > 0.f && t0 < t) {
          t = t0;
          hit = 4 + static_cast<int> (b);
        }
      }
      if (std::isfinite (t) && U (rng) >= missing && t < 7.f)
        s.depth[i] = std::max (0.3f, t + N (rng)); // t is the camera-frame depth (dc.z = 1)
      s.rgb[3 * i] = static_cast<std::uint8_t> (40 * hit + 20);
      s.rgb[3 * i + 1] = static_cast<std::uint8_t> (u * 255 / width);
      s.rgb[3 * i + 2] = static_cast<std::uint8_t> (v * 255 / height);
    }
  s.points.resize (3 * s.depth.size ());
  depthToPoints (s.depth.data (), s.camera, PointFrame::UPRIGHT, s.points.data ());
  return s;
}

/** \brief \a s with every other pixel missing (depth 0, point NaN): same camera and extent, half the points. */
inline SyntheticFrame
everyOtherPixelMissing (const SyntheticFrame& s)
{
  SyntheticFrame out = s;
  for (std::size_t i = 0; i < out.depth.size (); i += 2) {
    out.depth[i] = 0.f;
    for (int a = 0; a < 3; ++a)
      out.points[3 * i + a] = std::numeric_limits<float>::quiet_NaN ();
  }
  return out;
}

/** \brief Bounding box of the valid points. */
inline std::pair<Eigen::Vector3f, Eigen::Vector3f>
pointBounds (const std::vector<float>& pts)
{
  Eigen::Vector3f lo = Eigen::Vector3f::Constant (1e30f), hi = -lo;
  for (std::size_t i = 0; i + 2 < pts.size (); i += 3) {
    const Eigen::Vector3f p (pts[i], pts[i + 1], pts[i + 2]);
    if (p.allFinite ()) {
      lo = lo.cwiseMin (p);
      hi = hi.cwiseMax (p);
    }
  }
  return {lo, hi};
}

/** \brief Random gravity-aligned boxes around the valid points. */
inline OrientedBox3DVector
randomBoxes (const std::vector<float>& pts, int n, std::mt19937& rng)
{
  const auto b = pointBounds (pts);
  std::uniform_real_distribution<float> U (0.f, 1.f);
  OrientedBox3DVector out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f c = b.first + (b.second - b.first).cwiseProduct (Eigen::Vector3f (U (rng), U (rng), U (rng)));
    const Eigen::Vector3f h (0.1f + 0.5f * U (rng), 0.1f + 0.5f * U (rng), 0.1f + 0.4f * U (rng));
    out.push_back (OrientedBox3D::fromYaw (c, 6.2831853f * U (rng), h));
  }
  return out;
}

/** \brief What a float64 reference says about one voxel. */
struct VoxelRef
{
  bool ambiguous = false;     ///< too close to a decision boundary for float vs double to agree
  bool sign_ambiguous = false;
  double sign = 1.0;
  double dmin = std::numeric_limits<double>::infinity (); ///< distance to the nearest point
  std::vector<Eigen::Vector3d> candidates; ///< nearest points (ties within 1e-6 m), world frame
  int pixel = -1;
};

/** \brief Sign of a voxel in float64 (same rule as the core), flagging near-boundary cases. */
inline void
refSign (const Eigen::Vector3d& v, const TSDFFrame& f, const std::vector<double>& depth, VoxelRef& r)
{
  const Eigen::Vector3d pc = f.world_to_camera.cast<double> () * v + f.world_to_camera_t.cast<double> ();
  r.sign = 1.0;
  if (!(pc.z () > 1e-6))
    return;
  const double u = f.camera.fx * pc.x () / pc.z () + (f.camera.cx - f.camera.pixel_offset) + 0.5;
  const double w = f.camera.fy * pc.y () / pc.z () + (f.camera.cy - f.camera.pixel_offset) + 0.5;
  const double fu = u - std::floor (u), fw = w - std::floor (w);
  if (fu < 1e-4 || fu > 1 - 1e-4 || fw < 1e-4 || fw > 1 - 1e-4)
    r.sign_ambiguous = true;
  const double pu = std::floor (u), pw = std::floor (w);
  if (pu < 0 || pw < 0 || pu >= f.camera.width || pw >= f.camera.height)
    return;
  r.pixel = static_cast<int> (pw) * f.camera.width + static_cast<int> (pu);
  const double d = depth[static_cast<std::size_t> (r.pixel)];
  if (d > 0 && std::abs (pc.z () - d) < 1e-5)
    r.sign_ambiguous = true;
  r.sign = d > 0 && pc.z () > d ? -1.0 : 1.0;
}

/** \brief Observed depth per pixel in float64 (camera z of each point). */
inline std::vector<double>
refDepth (const TSDFFrame& f)
{
  std::vector<double> d (f.numPixels (), 0.0);
  const Eigen::Matrix3d R = f.world_to_camera.cast<double> ();
  for (std::size_t i = 0; i < d.size (); ++i) {
    const Eigen::Vector3f p (f.points[3 * i], f.points[3 * i + 1], f.points[3 * i + 2]);
    if (p.allFinite ())
      d[i] = (R * p.cast<double> () + f.world_to_camera_t.cast<double> ()).z ();
  }
  return d;
}

/** \brief Voxel centre in float64. */
inline Eigen::Vector3d
refCenter (const TSDFGrid& g, int i, int j, int k)
{
  const Eigen::Vector3d l ((i + 0.5) * g.voxel_size.x (), (j + 0.5) * g.voxel_size.y (), (k + 0.5) * g.voxel_size.z ());
  return g.origin.cast<double> () + g.axes.cast<double> ().transpose () * l;
}

/** \brief Check one voxel's channels against the reference; returns an empty string when it agrees. \a unit(c) =
 * metres per unit. Distance tolerance \a tol_m (metres). */
inline std::string
checkVoxel (const TSDFVolume& vol, std::size_t g, int i, int j, int k, const VoxelRef& r, double mu, double tol_m,
            const std::function<Eigen::Vector3d (const Eigen::Vector3d&)>& rgb_of = nullptr)
{
  const TSDFGrid& gr = vol.grids[g];
  const double T = vol.truncation;
  const Eigen::Vector3d v = refCenter (gr, i, j, k);
  const Eigen::Matrix3d A = gr.axes.cast<double> ();
  auto val = [&] (int c) { return static_cast<double> (vol.value (g, c, i, j, k)); };
  const bool found = r.dmin <= mu;
  const int nd = vol.encoding == TSDFEncoding::SINGLE ? 1 : 3;
  // sign: every distance channel carries it (a zero magnitude carries none)
  if (!r.sign_ambiguous)
    for (int c = 0; c < nd; ++c)
      if (val (c) * r.sign < 0.0)
        return "sign of channel " + std::to_string (c) + " is " + std::to_string (val (c)) + ", expected " +
               std::to_string (r.sign);
  if (!found) {
    for (int c = 0; c < nd; ++c)
      if (std::abs (std::abs (val (c)) - T) > 1e-6)
        return "no point within mu, channel " + std::to_string (c) + " = " + std::to_string (val (c));
    if (vol.encoding == TSDFEncoding::DIRECTIONAL_RGB)
      for (int c = 3; c < 6; ++c)
        if (val (c) != 0.0)
          return "no point within mu but colour " + std::to_string (val (c));
    return {};
  }
  std::string last;
  for (const Eigen::Vector3d& q : r.candidates) {
    bool ok = true;
    if (vol.encoding == TSDFEncoding::SINGLE) {
      const double unit = gr.voxel_size.maxCoeff ();
      const double e = std::min ((q - v).norm (), T * unit);
      ok = std::abs (std::abs (val (0)) * unit - e) < tol_m;
      if (!ok)
        last = "single distance " + std::to_string (std::abs (val (0)) * unit) + " m, expected " + std::to_string (e);
    }
    else {
      const Eigen::Vector3d dl = A * (q - v);
      for (int a = 0; a < 3 && ok; ++a) {
        const double unit = gr.voxel_size[a];
        const double e = std::min (std::abs (dl[a]), T * unit);
        if (std::abs (std::abs (val (a)) * unit - e) >= tol_m) {
          ok = false;
          last = "channel " + std::to_string (a) + ": " + std::to_string (std::abs (val (a)) * unit) +
                 " m, expected " + std::to_string (e) + " m";
        }
      }
      if (ok && vol.encoding == TSDFEncoding::DIRECTIONAL_RGB && rgb_of) {
        const Eigen::Vector3d col = rgb_of (q);
        for (int c = 0; c < 3 && ok; ++c)
          if (std::abs (val (3 + c) - col[c]) > 1e-6) {
            ok = false;
            last = "colour channel mismatch";
          }
      }
    }
    if (ok)
      return {};
  }
  return last.empty () ? "no candidate" : last;
}

} // namespace test
} // namespace dss
} // namespace pcl
