/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/camera.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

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
  return std::isfinite (fx) && std::isfinite (fy) && std::isfinite (cx) && std::isfinite (cy) && fx > 0.f && fy > 0.f
         && width > 0 && height > 0 && Rtilt.allFinite ();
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

void
PixelFactors::setCamera (const CameraModel& camera)
{
  const float ifx = 1.f / camera.fx, ox = camera.pixel_offset - camera.cx;
  ify_ = 1.f / camera.fy;
  oy_ = camera.pixel_offset - camera.cy;
  x_.resize (static_cast<std::size_t> (std::max (0, camera.width)));
  for (std::size_t u = 0; u < x_.size (); ++u)
    x_[u] = (static_cast<float> (u) + ox) * ifx;
}

int
depthRowToPoints (const float* depth_row, int width, const float* x_factor, float y_factor, const Eigen::Matrix3f* R,
                  float max_depth, float* x, float* y, float* z)
{
  // m = 1 for a valid depth, NaN for a hole: one multiply keeps every valid value's bits (-0 and inf too), and two
  // single-comparison selects vectorise where (z > 0 && z <= max) does not (GCC 12)
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  int valid = 0;
  if (R == nullptr) {
    for (int u = 0; u < width; ++u) {
      const float d = depth_row[u];
      const float m = (d > 0.f ? 1.f : nan) * (d <= max_depth ? 1.f : nan);
      x[u] = x_factor[u] * d * m;
      y[u] = y_factor * d * m;
      z[u] = d * m;
      valid += m == 1.f;
    }
    return valid;
  }
  const float r00 = (*R) (0, 0), r01 = (*R) (0, 1), r02 = (*R) (0, 2), r10 = (*R) (1, 0), r11 = (*R) (1, 1),
              r12 = (*R) (1, 2), r20 = (*R) (2, 0), r21 = (*R) (2, 1), r22 = (*R) (2, 2);
  for (int u = 0; u < width; ++u) {
    const float d = depth_row[u];
    const float m = (d > 0.f ? 1.f : nan) * (d <= max_depth ? 1.f : nan);
    const float px = x_factor[u] * d, py = y_factor * d;
    // Eigen's order for R * p: (r_i0 x + r_i1 y) + r_i2 z
    x[u] = (r00 * px + r01 * py + r02 * d) * m;
    y[u] = (r10 * px + r11 * py + r12 * d) * m;
    z[u] = (r20 * px + r21 * py + r22 * d) * m;
    valid += m == 1.f;
  }
  return valid;
}

std::size_t
depthToPoints (const float* depth, const CameraModel& camera, PointFrame frame, float* xyz, float max_depth)
{
  const Eigen::Matrix3f R = camera.cameraToUpright ();
  const int w = camera.width;
  PixelFactors f;
  f.setCamera (camera);
  std::vector<float> buf (3 * static_cast<std::size_t> (w));
  float *bx = buf.data (), *by = bx + w, *bz = by + w;
  std::size_t valid = 0;
  for (int v = 0; v < camera.height; ++v) {
    valid += static_cast<std::size_t> (depthRowToPoints (depth + static_cast<std::size_t> (v) * w, w, f.columns (),
                                                         f.row (v), frame == PointFrame::UPRIGHT ? &R : nullptr,
                                                         max_depth, bx, by, bz));
    float* out = xyz + static_cast<std::size_t> (v) * w * 3;
    for (int u = 0; u < w; ++u) {
      out[3 * u] = bx[u];
      out[3 * u + 1] = by[u];
      out[3 * u + 2] = bz[u];
    }
  }
  return valid;
}

} // namespace dss
} // namespace pcl
