/*
 * pcl_dss: a tiny analytic room ray caster for the filters tests (independent of pcl_dss_synthetic).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/camera.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace pcl {
namespace dss {
namespace test {

/** \brief A box-shaped room seen from a tilted camera at the origin of the upright frame. */
struct RoomSpec
{
  float pitch_deg = 15.f; ///< camera pitched down
  float roll_deg = 3.f;
  float camera_height = 1.4f;                                       ///< above the floor: floor at z = -camera_height
  float ceiling_height = 2.7f;                                      ///< above the floor
  float yaw = 0.3f;                                                 ///< room axes in the upright frame (radians)
  Eigen::Vector4f walls = Eigen::Vector4f (-2.f, 2.5f, -0.5f, 4.f); ///< x_min, x_max, y_min, y_max in the room frame
  bool table = true;     ///< a 1.2 x 0.8 x 0.75 m table in front of the camera
  bool floor = true;     ///< false: no floor and no ceiling plane (rays that miss the walls stay empty)
  float noise = 0.0015f; ///< depth noise sigma = noise * depth^2 (Kinect-like)
  float missing = 0.05f; ///< share of randomly missing pixels
  int width = 320, height = 240;
  float fx = 260.f;
  unsigned seed = 1;
};

/** \brief The camera's Rtilt for a pitch (down) and roll: minimal-rotation form like SUN RGB-D's. */
inline Eigen::Matrix3f
rtiltFromPitchRoll (float pitch_deg, float roll_deg)
{
  const float d = 3.14159265358979f / 180.f;
  // forward of a camera pitched down, with a roll about it: its up direction in the upright frame
  const Eigen::Matrix3f R = (Eigen::AngleAxisf (-pitch_deg * d, Eigen::Vector3f::UnitX ())
                             * Eigen::AngleAxisf (roll_deg * d, Eigen::Vector3f::UnitY ()))
                                .toRotationMatrix ();
  // up of the camera in its (x, z, -y) frame is R^T z; the minimal rotation taking it to z (no yaw)
  const Eigen::Vector3d up = (R.transpose () * Eigen::Vector3f::UnitZ ()).cast<double> ().normalized ();
  return Eigen::Quaterniond::FromTwoVectors (up, Eigen::Vector3d::UnitZ ()).toRotationMatrix ().cast<float> ();
}

/** \brief A random room for the tests: pitch 0..30 deg, roll +-5 deg, camera 1.0..1.7 m above the floor, room yaw
 * uniform in [-max_yaw, max_yaw] (radians), walls 2..3.5 m around the camera, which stands inside the room looking
 * along +y of the upright frame; \a seed seeds the depth noise and the missing pixels. */
inline RoomSpec
randomRoom (std::mt19937& rng, unsigned seed, float max_yaw)
{
  std::uniform_real_distribution<float> pitch (0.f, 30.f), roll (-5.f, 5.f), height (1.0f, 1.7f),
      yaw (-max_yaw, max_yaw), side (2.f, 3.5f);
  RoomSpec s;
  s.pitch_deg = pitch (rng);
  s.roll_deg = roll (rng);
  s.camera_height = height (rng);
  s.yaw = yaw (rng);
  s.walls = Eigen::Vector4f (-side (rng), side (rng), -side (rng) * 0.5f, side (rng) + 1.f);
  s.seed = seed;
  return s;
}

/** \brief Ray-cast depth (m, 0 = missing) of the room; \a camera gets intrinsics and Rtilt. */
inline std::vector<float>
renderRoom (const RoomSpec& s, CameraModel& camera)
{
  camera = CameraModel (s.fx, s.fx, s.width / 2.f, s.height / 2.f, s.width, s.height, 1.f);
  camera.Rtilt = rtiltFromPitchRoll (s.pitch_deg, s.roll_deg);
  const Eigen::Matrix3f cu = camera.cameraToUpright ();
  const Eigen::Matrix3f to_room = Eigen::AngleAxisf (-s.yaw, Eigen::Vector3f::UnitZ ()).toRotationMatrix ();
  std::mt19937 rng (s.seed);
  std::normal_distribution<float> gauss (0.f, 1.f);
  std::uniform_real_distribution<float> uni (0.f, 1.f);
  std::vector<float> depth (static_cast<std::size_t> (s.width) * s.height, 0.f);
  const float inf = std::numeric_limits<float>::infinity ();
  const Eigen::Vector3f tmin (-0.6f, 1.6f, -s.camera_height), tmax (0.6f, 2.4f, -s.camera_height + 0.75f);
  for (int v = 0; v < s.height; ++v)
    for (int u = 0; u < s.width; ++u) {
      const Eigen::Vector3f dc ((u + 1.f - camera.cx) / camera.fx, (v + 1.f - camera.cy) / camera.fy, 1.f);
      const Eigen::Vector3f d = to_room * (cu * dc); // room frame, camera at the origin
      float t = inf;
      auto plane = [&] (int axis, float c) {
        if (std::abs (d[axis]) < 1e-9f)
          return;
        const float tt = c / d[axis];
        if (tt > 1e-4f && tt < t)
          t = tt;
      };
      if (s.floor) {
        plane (2, -s.camera_height);
        plane (2, s.ceiling_height - s.camera_height);
      }
      plane (0, s.walls[0]);
      plane (0, s.walls[1]);
      plane (1, s.walls[2]);
      plane (1, s.walls[3]);
      if (s.table) { // slab test
        float t0 = 0.f, t1 = inf;
        for (int a = 0; a < 3; ++a) {
          if (std::abs (d[a]) < 1e-9f) {
            if (0.f < tmin[a] || 0.f > tmax[a])
              t0 = inf;
            continue;
          }
          float ta = tmin[a] / d[a], tb = tmax[a] / d[a];
          if (ta > tb)
            std::swap (ta, tb);
          t0 = std::max (t0, ta);
          t1 = std::min (t1, tb);
        }
        if (t0 <= t1 && t0 > 1e-4f && t0 < t)
          t = t0;
      }
      if (!std::isfinite (t) || uni (rng) < s.missing)
        continue;
      float z = t; // dc.z == 1
      z += s.noise * z * z * gauss (rng);
      depth[static_cast<std::size_t> (v) * s.width + u] = z > 0.f ? z : 0.f;
    }
  return depth;
}

/** \brief An organised camera-frame (or upright-frame) cloud of a depth image. */
template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr
depthToCloud (const std::vector<float>& depth, const CameraModel& camera, PointFrame frame = PointFrame::CAMERA)
{
  std::vector<float> xyz (depth.size () * 3);
  depthToPoints (depth.data (), camera, frame, xyz.data ());
  auto cloud = pcl::make_shared<pcl::PointCloud<PointT>> ();
  cloud->resize (depth.size ());
  cloud->width = static_cast<std::uint32_t> (camera.width);
  cloud->height = static_cast<std::uint32_t> (camera.height);
  cloud->is_dense = false;
  for (std::size_t i = 0; i < depth.size (); ++i) {
    (*cloud)[i].x = xyz[3 * i];
    (*cloud)[i].y = xyz[3 * i + 1];
    (*cloud)[i].z = xyz[3 * i + 2];
  }
  return cloud;
}

} // namespace test
} // namespace dss
} // namespace pcl
