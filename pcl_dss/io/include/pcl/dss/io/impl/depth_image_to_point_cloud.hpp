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

  // row by row through depthRowToPoints, depthToPoints' own row kernel (so both give the same floats): per-column x
  // factors, per-row y factor, R applied in the upright frame
  const Eigen::Matrix3f R = cam.cameraToUpright ();
  const Eigen::Matrix3f* rot = output_frame_ == PointFrame::UPRIGHT ? &R : nullptr;
  factors_.setCamera (cam);
  row_xyz_.resize (3 * static_cast<std::size_t> (width_));
  float *rx = row_xyz_.data (), *ry = rx + width_, *rz = ry + width_;
  std::size_t valid = 0;
  for (int v = 0; v < height_; ++v) {
    valid += static_cast<std::size_t> (depthRowToPoints (depth_ + static_cast<std::size_t> (v) * width_, width_,
                                                         factors_.columns (), factors_.row (v), rot, max_depth_, rx, ry,
                                                         rz));
    PointT* orow = &out[static_cast<std::size_t> (v) * width_];
    const std::uint8_t* crow
        = has_rgb ? rgb_
                        + static_cast<std::size_t> (std::min (color_height_ - 1, static_cast<int> ((v + 0.5) * sy)))
                              * color_width_ * 3
                  : nullptr;
    for (int u = 0; u < width_; ++u) {
      PointT& q = orow[u];
      q.x = rx[u];
      q.y = ry[u];
      q.z = rz[u];
      if constexpr (pcl::traits::has_color_v<PointT>) {
        // one 32-bit store (PCL's rgba: b in the low byte, then g, r, a) instead of four byte stores
        const std::uint8_t* c = has_rgb ? crow + col_u_[u] : default_rgb_;
        q.rgba = 0xff000000u | (std::uint32_t (c[0]) << 16) | (std::uint32_t (c[1]) << 8) | std::uint32_t (c[2]);
      }
    }
  }
  return valid;
}

} // namespace dss
} // namespace pcl
