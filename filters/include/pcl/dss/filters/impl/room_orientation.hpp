/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/filters/impl/sampling.hpp>
#include <pcl/dss/filters/room_orientation.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl {
namespace dss {

template <typename PointT>
void
RoomOrientation<PointT>::compute (RoomLayout& layout)
{
  if (sample_) {
    layout_ = estimateRoomLayout (*sample_, params_);
    layout = layout_;
    return;
  }
  if (!input_)
    DSS_THROW (InvalidInput, "pcl::dss::RoomOrientation::compute", "no input cloud");
  if (normals_ && normals_->size () != input_->size ())
    DSS_THROW (InvalidInput, "pcl::dss::RoomOrientation::compute",
               "normals (" + std::to_string (normals_->size ()) + ") do not match the cloud ("
                   + std::to_string (input_->size ()) + " points)");
  if (!this->initCompute ())
    DSS_THROW (InvalidInput, "pcl::dss::RoomOrientation::compute", "invalid input or indices");
  const PointCloud& in = *input_;
  auto sample = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  NormalCloud::Ptr snormals;
  if (normals_)
    snormals = pcl::make_shared<NormalCloud> ();
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  auto copy = [&] (std::size_t i, pcl::PointXYZ& q) {
    const PointT& p = in[i];
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z)) {
      q.x = p.x;
      q.y = p.y;
      q.z = p.z;
    } else
      q.x = q.y = q.z = nan;
  };
  const bool organised
      = !normals_ && fake_indices_ && in.height > 1 && static_cast<std::size_t> (in.width) * in.height == in.size ();
  if (organised)
    detail::blockMedianSample (in, detail::sampleStride (in.width, params_.target_width),
                               std::numeric_limits<float>::max (), *sample);
  else {
    sample->reserve (indices_->size ());
    for (const auto i : *indices_) {
      pcl::PointXYZ q;
      copy (static_cast<std::size_t> (i), q);
      sample->push_back (q);
      if (snormals)
        snormals->push_back ((*normals_)[static_cast<std::size_t> (i)]);
    }
    sample->width = static_cast<std::uint32_t> (sample->size ());
    sample->height = 1;
    sample->is_dense = false;
  }
  this->deinitCompute ();
  layout_ = estimateRoomLayout (sample, snormals, params_);
  layout = layout_;
}

} // namespace dss
} // namespace pcl
