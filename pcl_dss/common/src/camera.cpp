/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/camera.h>

#include <cmath>
#include <limits>

namespace pcl {
namespace dss {

namespace {
// camera (x, y, z) -> (x, z, -y)
Eigen::Matrix3f
flipYZ ()
{
  Eigen::Matrix3f p;
  p << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return p;
}
} // namespace

CameraModel
CameraModel::fromK (const Eigen::Matrix3f& K, int width, int height, float pixel_offset)
{
  return CameraModel (K (0, 0), K (1, 1), K (0, 2), K (1, 2), width, height, pixel_offset);
}

Eigen::Matrix3f
CameraModel::K () const
{
  Eigen::Matrix3f k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool
CameraModel::isValid () const
{
  return std::isfinite (fx) && std::isfinite (fy) && std::isfinite (cx) && std::isfinite (cy) && fx > 0.f &&
         fy > 0.f && width > 0 && height > 0 && Rtilt.allFinite ();
}

Eigen::Matrix3f
CameraModel::cameraToUpright () const
{
  return Rtilt * flipYZ ();
}

bool
CameraModel::projectUpright (const Eigen::Vector3f& p_up, Eigen::Vector2f& uv, float& depth) const
{
  const Eigen::Vector3f p = toCamera (p_up);
  depth = p.z ();
  if (!(p.z () > 1e-6f))
    return false;
  uv = project (p);
  return true;
}

Eigen::Matrix3f
CameraModel::rtiltFromExtrinsics (const Eigen::Matrix3f& E)
{
  Eigen::Matrix3f b;
  b << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return flipYZ () * E * b;
}

Eigen::Matrix3f
CameraModel::extrinsicsFromRtilt (const Eigen::Matrix3f& Rtilt)
{
  Eigen::Matrix3f b;
  b << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return flipYZ ().transpose () * Rtilt * b.transpose ();
}

std::size_t
depthToPoints (const float* depth, const CameraModel& camera, PointFrame frame, float* xyz, float max_depth)
{
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  const Eigen::Matrix3f R = camera.cameraToUpright ();
  const bool up = frame == PointFrame::UPRIGHT;
  const float ifx = 1.f / camera.fx, ify = 1.f / camera.fy;
  const float ox = camera.pixel_offset - camera.cx, oy = camera.pixel_offset - camera.cy;
  std::size_t valid = 0;
  for (int v = 0; v < camera.height; ++v) {
    const float yv = (static_cast<float> (v) + oy) * ify;
    const float* drow = depth + static_cast<std::size_t> (v) * camera.width;
    float* out = xyz + static_cast<std::size_t> (v) * camera.width * 3;
    for (int u = 0; u < camera.width; ++u, out += 3) {
      const float z = drow[u];
      if (!(z > 0.f) || !(z <= max_depth)) {
        out[0] = out[1] = out[2] = nan;
        continue;
      }
      Eigen::Vector3f p ((static_cast<float> (u) + ox) * ifx * z, yv * z, z);
      if (up)
        p = R * p;
      out[0] = p.x ();
      out[1] = p.y ();
      out[2] = p.z ();
      ++valid;
    }
  }
  return valid;
}

} // namespace dss
} // namespace pcl
