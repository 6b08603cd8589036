/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/impl/sampling.hpp>

#include <pcl/common/transforms.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl {
namespace dss {

template <typename PointT>
void
GravityAlignment<PointT>::setRtilt (const Eigen::Matrix3f& Rtilt)
{
  if (!Rtilt.allFinite () || !(Rtilt * Rtilt.transpose ()).isApprox (Eigen::Matrix3f::Identity (), 1e-3f)
      || Rtilt.determinant () < 0.f)
    DSS_THROW (InvalidInput, "pcl::dss::GravityAlignment::setRtilt", "Rtilt is not a rotation matrix");
  fixed_rtilt_ = true;
  sample_.reset ();
  estimate_ = GravityEstimate ();
  estimate_.status = GravityStatus::OK;
  estimate_.Rtilt = Rtilt;
  estimate_.up = upFromRtilt (Rtilt);
  estimate_.confidence = 1.f;
  estimate_.message = "Rtilt given";
}

template <typename PointT>
pcl::PointCloud<pcl::PointXYZ>::Ptr
GravityAlignment<PointT>::makeSample () const
{
  auto sample = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  const PointCloud& in = *input_;
  const float r2 = params_.max_range * params_.max_range;
  // Points stay in the camera frame here: the organised normal estimation wants z = depth. estimateGravity goes to
  // (x, z, -y) through the rotation it applies to its sampled points and normals.
  auto keep = [&] (const PointT& p) {
    return std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z) && p.x * p.x + p.y * p.y + p.z * p.z <= r2;
  };
  const bool organised
      = fake_indices_ && in.height > 1 && static_cast<std::size_t> (in.width) * in.height == in.size ();
  if (organised)
    detail::blockMedianSample (in, detail::sampleStride (in.width, params_.target_width), params_.max_range, *sample);
  else {
    sample->reserve (indices_->size ());
    for (const auto i : *indices_) {
      const PointT& p = in[static_cast<std::size_t> (i)];
      if (keep (p))
        sample->push_back (pcl::PointXYZ (p.x, p.y, p.z));
    }
    sample->width = static_cast<std::uint32_t> (sample->size ());
    sample->height = 1;
    sample->is_dense = true;
  }
  return sample;
}

template <typename PointT>
void
GravityAlignment<PointT>::estimateFromSample ()
{
  auto sample = pcl::make_shared<UprightSample> ();
  estimate_ = estimateGravity (makeSample (), params_, sample.get ());
  sample_ = sample->cloud ? sample : nullptr;
}

template <typename PointT>
GravityStatus
GravityAlignment<PointT>::estimate ()
{
  if (fixed_rtilt_)
    return GravityStatus::OK;
  sample_.reset ();
  if (!this->initCompute ()) {
    estimate_ = GravityEstimate ();
    estimate_.message = "no input cloud";
    return estimate_.status;
  }
  estimateFromSample ();
  this->deinitCompute ();
  return estimate_.status;
}

template <typename PointT>
void
GravityAlignment<PointT>::applyFilter (PointCloud& output)
{
  if (!fixed_rtilt_) {
    estimateFromSample ();
    if (estimate_.status == GravityStatus::FAILED)
      DSS_THROW (InvalidInput, "pcl::dss::GravityAlignment::applyFilter", estimate_.message);
    if (estimate_.status == GravityStatus::FALLBACK && !allow_fallback_)
      DSS_THROW (InvalidInput, "pcl::dss::GravityAlignment::applyFilter",
                 "no gravity estimate (" + estimate_.message + ") and fallback disabled");
  }
  Eigen::Affine3f T = Eigen::Affine3f::Identity ();
  T.linear () = getCameraToUpright ();
  if (!fake_indices_) {
    pcl::transformPointCloud (*input_, *indices_, output, T, true);
    return;
  }
  // pcl::transformPointCloud's result, in one pass over the cloud instead of a copy and then a pass rotating it:
  // each point is copied with all its fields and, if finite, gets PCL's transform of its coordinates
  const PointCloud& in = *input_;
  output.header = in.header;
  output.is_dense = in.is_dense;
  output.sensor_origin_ = in.sensor_origin_;
  output.sensor_orientation_ = in.sensor_orientation_;
  output.points.clear ();
  output.points.reserve (in.size ());
  const pcl::detail::Transformer<float> tf (T.matrix ());
  for (const PointT& p : in.points) {
    PointT q = p;
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      tf.se3 (p.data, q.data);
    output.points.push_back (q);
  }
  output.width = in.width;
  output.height = in.height;
}

} // namespace dss
} // namespace pcl
