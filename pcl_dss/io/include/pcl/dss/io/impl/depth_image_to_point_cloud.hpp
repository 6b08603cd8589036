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
  } else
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
  if (out.size () != n)
    out.resize (n);
  out.width = static_cast<std::uint32_t> (width_);
  out.height = static_cast<std::uint32_t> (height_);
  out.is_dense = false;

  // colour lookup: nearest colour pixel of the scaled pixel centre
  const bool has_rgb = rgb_ != nullptr;
  col_u_.clear ();
  if (has_rgb) {
    col_u_.resize (width_);
    const double sx = double (color_width_) / width_;
    for (int u = 0; u < width_; ++u)
      col_u_[u] = 3 * std::min (color_width_ - 1, static_cast<int> ((u + 0.5) * sx));
  }
  const double sy = has_rgb ? double (color_height_) / height_ : 0.0;

  // one pass, the same arithmetic as pcl::dss::depthToPoints (so both give the same floats): per-column x factors,
  // per-row y factor, R applied in the upright frame
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  const Eigen::Matrix3f R = cam.cameraToUpright ();
  const bool up = output_frame_ == PointFrame::UPRIGHT;
  const float ifx = 1.f / cam.fx, ify = 1.f / cam.fy;
  const float ox = cam.pixel_offset - cam.cx, oy = cam.pixel_offset - cam.cy;
  x_factor_.resize (width_);
  for (int u = 0; u < width_; ++u)
    x_factor_[u] = (static_cast<float> (u) + ox) * ifx;
  const float max_depth = max_depth_;
  std::size_t valid = 0;
  for (int v = 0; v < height_; ++v) {
    const float yv = (static_cast<float> (v) + oy) * ify;
    const float* drow = depth_ + static_cast<std::size_t> (v) * width_;
    PointT* orow = &out[static_cast<std::size_t> (v) * width_];
    const std::uint8_t* crow
        = has_rgb ? rgb_
                        + static_cast<std::size_t> (std::min (color_height_ - 1, static_cast<int> ((v + 0.5) * sy)))
                              * color_width_ * 3
                  : nullptr;
    for (int u = 0; u < width_; ++u) {
      PointT& q = orow[u];
      const float z = drow[u];
      if (!(z > 0.f) || !(z <= max_depth)) {
        q.x = q.y = q.z = nan;
      } else {
        Eigen::Vector3f p (x_factor_[u] * z, yv * z, z);
        if (up)
          p = R * p;
        q.x = p.x ();
        q.y = p.y ();
        q.z = p.z ();
        ++valid;
      }
      if constexpr (pcl::traits::has_color_v<PointT>) {
        if (has_rgb) {
          const std::uint8_t* c = crow + col_u_[u];
          q.r = c[0];
          q.g = c[1];
          q.b = c[2];
        } else {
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
