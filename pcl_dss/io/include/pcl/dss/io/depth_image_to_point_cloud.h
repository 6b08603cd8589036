/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/frame.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Back-projects a depth image (+ optional colour) into an organised point cloud.
 *
 * The output has the depth image's width x height, NaN points where depth is missing (0, NaN or beyond the
 * maximum depth) and is_dense = false. Points are in the camera frame (x right, y down, z forward) or the upright
 * frame (Rtilt applied; see DESIGN.md). Colour of another resolution than the depth is registered by scaling pixel
 * coordinates (nearest colour pixel of ((u + 0.5) * cw / w, (v + 0.5) * ch / h)). The core is
 * pcl::dss::depthToPoints (the same floats, computed in one pass). For point types without colour (PointXYZ) the colour
 * is ignored.
 *
 * \code
 * pcl::dss::DepthImageToPointCloud<pcl::PointXYZRGB> d2c;
 * d2c.setInputFrame (frame);
 * d2c.setOutputFrame (pcl::dss::PointFrame::UPRIGHT);
 * pcl::PointCloud<pcl::PointXYZRGB> cloud;
 * d2c.compute (cloud);
 * \endcode
 */
template <typename PointT> class DepthImageToPointCloud
{
public:
  using Ptr = std::shared_ptr<DepthImageToPointCloud<PointT>>;
  using ConstPtr = std::shared_ptr<const DepthImageToPointCloud<PointT>>;
  using PointCloud = pcl::PointCloud<PointT>;

  /** \brief An empty converter: set a frame, or a depth image and a camera model, then compute. */
  DepthImageToPointCloud () = default;

  /** \brief Use the depth, colour and camera of \a frame (the frame is referenced, not copied: keep it alive
   * until compute() returns). */
  void
  setInputFrame (const RGBDFrame& frame);

  /** \brief Depth in metres, row-major \a width x \a height (referenced, not copied); 0/NaN = missing. */
  void
  setDepthImage (const float* depth, int width, int height);

  /** \brief 8-bit RGB interleaved, row-major \a width x \a height (referenced, not copied); nullptr = no colour. */
  void
  setColorImage (const std::uint8_t* rgb, int width, int height);

  /** \brief Intrinsics (and Rtilt for the upright frame). Its width/height are taken from the depth image. */
  void
  setCameraModel (const CameraModel& camera)
  {
    camera_ = camera;
  }

  /** \brief The camera model in use. */
  const CameraModel&
  getCameraModel () const
  {
    return camera_;
  }

  /** \brief Frame of the output points (default CAMERA). */
  void
  setOutputFrame (PointFrame frame)
  {
    output_frame_ = frame;
  }

  /** \brief Frame of the output points. */
  PointFrame
  getOutputFrame () const
  {
    return output_frame_;
  }

  /** \brief Depths beyond \a max_depth metres become NaN points (default 8 m, as SUN RGB-D). */
  void
  setMaxDepth (float max_depth)
  {
    max_depth_ = max_depth;
  }

  /** \brief The maximum depth in metres. */
  float
  getMaxDepth () const
  {
    return max_depth_;
  }

  /** \brief Colour for points when no colour image is set (packed as r, g, b; default white). */
  void
  setDefaultColor (std::uint8_t r, std::uint8_t g, std::uint8_t b)
  {
    default_rgb_[0] = r;
    default_rgb_[1] = g;
    default_rgb_[2] = b;
  }

  /** \brief Convert. \a out becomes an organised cloud (width x height of the depth), is_dense = false.
   * \return the number of valid (finite) points
   * \throws InvalidInput if no depth is set, the camera model is invalid or the colour pointer is null with a
   * non-zero size. */
  std::size_t
  compute (PointCloud& out);

private:
  const float* depth_ = nullptr;
  int width_ = 0, height_ = 0;
  const std::uint8_t* rgb_ = nullptr;
  int color_width_ = 0, color_height_ = 0;
  CameraModel camera_;
  PointFrame output_frame_ = PointFrame::CAMERA;
  float max_depth_ = 8.f;
  std::uint8_t default_rgb_[3] = {255, 255, 255};
  bool depth_size_mismatch_ = false; ///< setInputFrame got a frame whose depth size disagrees with its camera
  bool color_size_mismatch_ = false; ///< setInputFrame got a frame whose rgb size disagrees with its colour size
  std::vector<int> col_u_;           ///< scratch: byte offset of each column's colour pixel in a colour row
  PixelFactors factors_;             ///< scratch: the back-projection factors of the camera
  std::vector<float> row_xyz_;       ///< scratch: one row's x, y and z (depthRowToPoints)
};

/** \brief Convenience: the organised XYZRGB cloud of \a frame in \a point_frame (max depth 8 m). */
pcl::PointCloud<pcl::PointXYZRGB>::Ptr
frameToCloud (const RGBDFrame& frame, PointFrame point_frame = PointFrame::UPRIGHT);

/** \brief Convenience: the valid points of \a frame in \a point_frame as plain vectors (no PCL in the caller). */
std::vector<Eigen::Vector3f>
frameToPoints (const RGBDFrame& frame, PointFrame point_frame = PointFrame::UPRIGHT, float max_depth = 8.f);

} // namespace dss
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl/dss/io/impl/depth_image_to_point_cloud.hpp>
#endif
