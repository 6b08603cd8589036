/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>


#include <algorithm>
#include <limits>
#include <string>

namespace pcl {
namespace dss {

template <typename PointT>
void
DepthImageToPointCloud<PointT>::setInputFrame (const RGBDFrame& frame)
{
  setDepthImage (frame.depth.data (), frame.camera.width, frame.camera.height);
  if (frame.depth.size () != static_cast<std::size_t> (frame.camera.width) * frame.camera.height)
    depth_size_mismatch_ = true;
  camera_ = frame.camera;
  if (!frame.rgb.empty ()) {
    setColorImage (frame.rgb.data (), frame.color_width, frame.color_height);
    if (frame.rgb.size () != static_cast<std::size_t> (frame.color_width) * frame.color_height * 3)
      color_size_mismatch_ = true;
  }
  else
    setColorImage (nullptr, 0, 0);
}

template <typename PointT>
void
DepthImageToPointCloud<PointT>::setDepthImage (const float* depth, int width, int height)
{
  depth_ = depth;
  width_ = width;
  height_ = height;
  depth_size_mismatch_ = false;
}

template <typename PointT>
void
DepthImageToPointCloud<PointT>::setColorImage (const std::uint8_t* rgb, int width, int height)
{
  rgb_ = rgb;
  color_width_ = width;
  color_height_ = height;
  color_size_mismatch_ = false;
}

template <typename PointT>
std::size_t
DepthImageToPointCloud<PointT>::compute (PointCloud& out)
{
  const std::string where = "[pcl::dss::DepthImageToPointCloud::compute] ";
  if (depth_ == nullptr || width_ <= 0 || height_ <= 0)
    throw InvalidInput (where + "no depth image set");
  if (depth_size_mismatch_)
    throw InvalidInput (where + "the frame's depth has not camera.width x camera.height values");
  if (color_size_mismatch_)
    throw InvalidInput (where + "the frame's rgb has not 3 x color_width x color_height bytes");
  if (rgb_ == nullptr && (color_width_ != 0 || color_height_ != 0))
    throw InvalidInput (where + "null colour image with a non-zero size");
  if (rgb_ != nullptr && (color_width_ <= 0 || color_height_ <= 0))
    throw InvalidInput (where + "colour image with a non-positive size");
  CameraModel cam = camera_;
  cam.width = width_;
  cam.height = height_;
  if (!cam.isValid ())
    throw InvalidInput (where + "invalid camera model (set one with setCameraModel or setInputFrame)");

  const std::size_t n = static_cast<std::size_t> (width_) * height_;
  xyz_.resize (3 * n);
  const std::size_t valid = depthToPoints (depth_, cam, output_frame_, xyz_.data (), max_depth_);

  out.resize (n);
  out.width = static_cast<std::uint32_t> (width_);
  out.height = static_cast<std::uint32_t> (height_);
  out.is_dense = false;

  // colour lookup: nearest colour pixel of the scaled pixel centre
  std::vector<int> col_u, col_v;
  const bool has_rgb = rgb_ != nullptr;
  if (has_rgb) {
    col_u.resize (width_);
    col_v.resize (height_);
    const double sx = double (color_width_) / width_, sy = double (color_height_) / height_;
    for (int u = 0; u < width_; ++u)
      col_u[u] = std::min (color_width_ - 1, static_cast<int> ((u + 0.5) * sx));
    for (int v = 0; v < height_; ++v)
      col_v[v] = std::min (color_height_ - 1, static_cast<int> ((v + 0.5) * sy));
  }

  const float* p = xyz_.data ();
  for (int v = 0; v < height_; ++v) {
    const std::uint8_t* crow =
        has_rgb ? rgb_ + static_cast<std::size_t> (col_v[v]) * color_width_ * 3 : nullptr;
    for (int u = 0; u < width_; ++u, p += 3) {
      PointT& q = out[static_cast<std::size_t> (v) * width_ + u];
      q.x = p[0];
      q.y = p[1];
      q.z = p[2];
      if constexpr (pcl::traits::has_color_v<PointT>) {
        if (has_rgb) {
          const std::uint8_t* c = crow + 3 * static_cast<std::size_t> (col_u[u]);
          q.r = c[0];
          q.g = c[1];
          q.b = c[2];
        }
        else {
          q.r = default_rgb_[0];
          q.g = default_rgb_[1];
          q.b = default_rgb_[2];
        }
        q.a = 255;
      }
    }
  }
  return valid;
}

} // namespace dss
} // namespace pcl
