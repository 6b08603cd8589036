/*
 * pcl_dss: pictures of a TSDF volume shared by the tools (dss_tsdf, dss_demo): its near-surface voxels as a
 * coloured cloud and splatted into the camera image. Header-only; needs pcl_dss_features, PCL and OpenCV.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/camera.h>
#include <pcl/dss/features/tsdf_volume.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <limits>

namespace pcl {
namespace dss {
namespace samples {

/** \brief The voxels of every grid of \a vol with a surface point within the truncation distance
 * (nearSurfaceVoxels), as points at their centres: red behind the surface, blue in front, brighter nearer to it. */
inline pcl::PointCloud<pcl::PointXYZRGB>
nearSurfaceCloud (const TSDFVolume& vol)
{
  pcl::PointCloud<pcl::PointXYZRGB> out;
  for (std::size_t g = 0; g < vol.numGrids (); ++g)
    for (const TSDFSurfaceVoxel& v : nearSurfaceVoxels (vol, g, vol.truncation)) {
      pcl::PointXYZRGB q;
      q.x = v.center.x (), q.y = v.center.y (), q.z = v.center.z ();
      const auto s = static_cast<std::uint8_t> (255.f * (1.f - 0.6f * v.magnitude / vol.truncation));
      q.r = v.behind ? s : 40;
      q.g = 40;
      q.b = v.behind ? 40 : s;
      out.push_back (q);
    }
  out.width = static_cast<std::uint32_t> (out.size ());
  out.height = 1;
  return out;
}

/** \brief Upright-frame \a points splatted (3 x 3 pixels, z-buffered: nearest first) into \a cam's image over a
 * dimmed copy of the organised cloud \a frame (pixel (u, v) at index v * cam.width + u). Returns a BGR image. */
inline cv::Mat
renderSplats (const pcl::PointCloud<pcl::PointXYZRGB>& points, const pcl::PointCloud<pcl::PointXYZRGB>& frame,
              const CameraModel& cam)
{
  cv::Mat img (cam.height, cam.width, CV_8UC3, cv::Scalar (0, 0, 0));
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const auto& p = frame[static_cast<std::size_t> (v) * cam.width + u];
      if (std::isfinite (p.x))
        img.at<cv::Vec3b> (v, u) = cv::Vec3b (p.b / 3, p.g / 3, p.r / 3);
    }
  cv::Mat zbuf (cam.height, cam.width, CV_32F, cv::Scalar (std::numeric_limits<float>::infinity ()));
  for (const auto& q : points) {
    Eigen::Vector2f uv;
    float z;
    if (!cam.projectUpright (Eigen::Vector3f (q.x, q.y, q.z), uv, z))
      continue;
    if (!(uv.x () >= -2.f && uv.x () < cam.width + 1.f && uv.y () >= -2.f && uv.y () < cam.height + 1.f))
      continue; // no pixel of its splat is in the image (and the int conversion below stays defined)
    const int u0 = static_cast<int> (std::floor (uv.x () + 0.5f)), v0 = static_cast<int> (std::floor (uv.y () + 0.5f));
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const int u = u0 + du, v = v0 + dv;
        if (u < 0 || v < 0 || u >= cam.width || v >= cam.height || zbuf.at<float> (v, u) <= z)
          continue;
        zbuf.at<float> (v, u) = z;
        img.at<cv::Vec3b> (v, u) = cv::Vec3b (q.b, q.g, q.r);
      }
  }
  return img;
}

} // namespace samples
} // namespace dss
} // namespace pcl
