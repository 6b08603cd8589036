/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_estimation.h>

#include <pcl/point_types.h> // pcl::traits::has_color_v

#include <cstdint>
#include <limits>
#include <vector>

namespace pcl {
namespace dss {

template <typename PointT>
void
TSDFEstimation<PointT>::compute (TSDFVolume& output)
{
  if (!input_)
    DSS_THROW (InvalidInput, "pcl::dss::TSDFEstimation::compute", "no input cloud (call setInputCloud)");
  if (!initCompute ())
    DSS_THROW (InvalidInput, "pcl::dss::TSDFEstimation::compute", "initCompute failed (see PCL's error above)");
  try {
    computeVolume (output);
  } catch (...) {
    deinitCompute ();
    throw;
  }
  deinitCompute ();
}

template <typename PointT>
void
TSDFEstimation<PointT>::computeVolume (TSDFVolume& output)
{
  const char* where = "pcl::dss::TSDFEstimation::compute";
  if (input_->empty ())
    DSS_THROW (InvalidInput, where, "the input cloud is empty");
  if (!has_camera_)
    DSS_THROW (InvalidInput, where, "no camera model (call setCameraModel)");
  if (!camera_.isValid ())
    DSS_THROW (InvalidInput, where, "invalid camera model");
  if (!input_->isOrganized () || static_cast<int> (input_->width) != camera_.width
      || static_cast<int> (input_->height) != camera_.height)
    DSS_THROW (InvalidInput, where,
               "the cloud (" + std::to_string (input_->width) + "x" + std::to_string (input_->height)
                   + ") must be organised with the camera's image size " + std::to_string (camera_.width) + "x"
                   + std::to_string (camera_.height));
  const std::size_t n = input_->size ();
  if (!fake_indices_) {
    if (indices_->empty ())
      DSS_THROW (InvalidInput, where, "the indices (setIndices) select no point");
    for (std::size_t t = 0; t < indices_->size (); ++t) {
      const auto idx = (*indices_)[t];
      if (idx < 0 || static_cast<std::size_t> (idx) >= n)
        DSS_THROW (InvalidInput, where,
                   "index " + std::to_string (idx) + " (entry " + std::to_string (t) + " of setIndices) is outside the "
                       + std::to_string (n) + " points of the cloud");
    }
  }

  TSDFGridVector grids;
  Eigen::Vector3i dims;
  if (use_boxes_) {
    dims = Eigen::Vector3i::Constant (box_dims_);
    grids = gridsFromBoxes (boxes_, padding_, dims);
    if (grids.empty ()) {
      TSDFOptions o = options_;
      output = TSDFVolume ();
      output.encoding = o.encoding;
      output.channels = numChannels (o.encoding);
      output.dims = dims;
      output.truncation = o.truncation;
      output.half = o.half;
      return;
    }
  } else {
    if (!scene_.isValid ())
      DSS_THROW (InvalidInput, where, "invalid scene grid (voxel size and dims must be positive, origin finite)");
    if (!std::isfinite (room_yaw_))
      DSS_THROW (InvalidInput, where, "room yaw is not finite");
    dims = scene_.dims;
    grids.push_back (TSDFGrid::fromVoxelGrid (scene_, room_yaw_));
  }

  // the organised pixel grid stays: points not in the indices are missing depth (NaN), like invalid ones
  std::vector<float> xyz (3 * n, std::numeric_limits<float>::quiet_NaN ());
  const Eigen::Matrix3f c2u = camera_.cameraToUpright ();
  const bool cam_frame = cloud_frame_ == PointFrame::CAMERA;
  auto convert = [&] (std::size_t i) {
    const PointT& p = (*input_)[i];
    Eigen::Vector3f q (p.x, p.y, p.z);
    if (!q.allFinite ())
      return;
    if (cam_frame)
      q = c2u * q;
    xyz[3 * i] = q.x ();
    xyz[3 * i + 1] = q.y ();
    xyz[3 * i + 2] = q.z ();
  };
  if (fake_indices_)
    for (std::size_t i = 0; i < n; ++i)
      convert (i);
  else
    for (const auto idx : *indices_)
      convert (static_cast<std::size_t> (idx));
  std::vector<std::uint8_t> rgb;
  if constexpr (pcl::traits::has_color_v<PointT>) {
    rgb.resize (3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const PointT& p = (*input_)[i];
      rgb[3 * i] = p.r;
      rgb[3 * i + 1] = p.g;
      rgb[3 * i + 2] = p.b;
    }
  }

  TSDFFrame frame;
  frame.points = xyz.data ();
  frame.rgb = rgb.empty () ? nullptr : rgb.data ();
  frame.camera = camera_;
  frame.world_to_camera = c2u.transpose ();
  computeTSDFOnDevice (device_, frame, grids, dims, options_, output, &workspace_);
}

} // namespace dss
} // namespace pcl
