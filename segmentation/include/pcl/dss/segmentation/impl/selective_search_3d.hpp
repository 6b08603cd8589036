/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/segmentation/selective_search_3d.h>

#include <pcl/common/io.h>
#include <pcl/type_traits.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

template <typename PointT>
void
SelectiveSearch3D<PointT>::compute (std::vector<OrientedBox3D>& proposals)
{
  static const char* where = "pcl::dss::SelectiveSearch3D::compute";
  proposals.clear ();
  if (!input_)
    DSS_THROW (InvalidInput, where, "no input cloud");
  if (input_->empty ())
    DSS_THROW (InvalidInput, where, "empty input cloud");
  if (input_->height < 2 || static_cast<std::size_t> (input_->width) * input_->height != input_->size ())
    DSS_THROW (InvalidInput, where,
               "the input cloud is not organised (" + std::to_string (input_->width) + " x "
                   + std::to_string (input_->height) + ", " + std::to_string (input_->size ())
                   + " points); 3D Selective Search needs the depth image's grid");
  if (!this->initCompute ())
    DSS_THROW (InvalidInput, where, "invalid input or indices");
  // with user indices, the points outside them count as missing depth (the image grid stays)
  std::vector<char> used (input_->size (), fake_indices_ ? 1 : 0);
  if (!fake_indices_)
    for (const auto i : *indices_) {
      if (i < 0 || static_cast<std::size_t> (i) >= input_->size ())
        DSS_THROW (InvalidInput, where,
                   "index " + std::to_string (i) + " outside the cloud of " + std::to_string (input_->size ())
                       + " points");
      used[static_cast<std::size_t> (i)] = 1;
    }
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  cloud.resize (input_->size ());
  cloud.width = input_->width;
  cloud.height = input_->height;
  cloud.is_dense = false;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < input_->size (); ++i) {
    const PointT& p = (*input_)[i];
    pcl::PointXYZRGB& q = cloud[i];
    if (used[i] && std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z)) {
      q.x = p.x;
      q.y = p.y;
      q.z = p.z;
      ++valid;
    } else
      q.x = q.y = q.z = nan;
    if constexpr (pcl::traits::has_color<PointT>::value) {
      q.r = p.r;
      q.g = p.g;
      q.b = p.b;
    } else
      q.r = q.g = q.b = 128;
  }
  if (valid < static_cast<std::size_t> (std::max (1, params_.min_valid_points)))
    DSS_THROW (InvalidInput, where,
               "only " + std::to_string (valid) + " finite points of " + std::to_string (input_->size ()) + " (need "
                   + std::to_string (std::max (1, params_.min_valid_points)) + ")");
  float yaw = room_yaw_, floor = floor_height_;
  if (!has_yaw_ || !has_floor_) {
    auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
    pcl::copyPointCloud (cloud, *xyz);
    RoomOrientation<pcl::PointXYZ> ro;
    ro.setInputCloud (xyz);
    RoomLayout layout;
    ro.compute (layout);
    if (!has_yaw_)
      yaw = layout.yaw;
    if (!has_floor_)
      floor = layout.floor_height;
  }
  proposals = selectiveSearch3D (cloud, yaw, floor, params_, &result_);
  this->deinitCompute ();
}

} // namespace dss
} // namespace pcl
