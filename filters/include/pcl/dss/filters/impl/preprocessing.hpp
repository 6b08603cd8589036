/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/filters/preprocessing.h>

#include <chrono>

namespace pcl {
namespace dss {

namespace detail {
inline double
preprocessingNow ()
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now ().time_since_epoch ()).count ();
}
} // namespace detail

template <typename PointT>
void
Preprocessing<PointT>::compute (PointCloud& upright)
{
  result_ = PreprocessingResult ();
  sample_.reset ();
  if (!input_)
    DSS_THROW (InvalidInput, "pcl::dss::Preprocessing::compute", "no input cloud");
  if (!this->initCompute ())
    DSS_THROW (InvalidInput, "pcl::dss::Preprocessing::compute", "invalid input or indices");
  const bool user_indices = !fake_indices_;
  const pcl::IndicesPtr indices = indices_;
  this->deinitCompute ();

  GravityAlignment<PointT> ga;
  ga.setInputCloud (input_);
  if (user_indices)
    ga.setIndices (indices);
  GravityEstimationParams gp = gravity_params_;
  gp.threads = threads_;
  ga.setParams (gp);
  ga.setAllowFallback (allow_fallback_);
  ga.setNumberOfThreads (threads_);
  if (fixed_rtilt_)
    ga.setRtilt (rtilt_);
  const double t0 = detail::preprocessingNow ();
  try {
    ga.filter (upright);
  } catch (const InvalidInput& e) {
    result_.gravity = ga.getEstimate ();
    result_.error = e.what ();
    throw;
  }
  result_.gravity = ga.getEstimate ();
  result_.gravity_ok = true;
  sample_ = ga.getUprightSample ();
  const double t1 = detail::preprocessingNow ();
  result_.gravity_ms = 1e3 * (t1 - t0);

  RoomOrientation<PointT> ro;
  RoomLayoutParams rp = room_params_;
  rp.threads = threads_;
  ro.setParams (rp);
  // the upright cloud is the caller's: referenced, not copied (ro ends with this call)
  ro.setInputCloud (typename PointCloud::ConstPtr (&upright, [] (const PointCloud*) {}));
  // an estimated Rtilt: yaw and floor reuse the estimate's sampled points and normals (null with a given Rtilt)
  ro.setUprightSample (sample_);
  try {
    ro.compute (result_.room);
    result_.room_ok = true;
  } catch (const InvalidInput& e) {
    result_.error = e.what ();
  }
  result_.room_ms = 1e3 * (detail::preprocessingNow () - t1);
}

} // namespace dss
} // namespace pcl

#define PCL_INSTANTIATE_Preprocessing(T) template class PCL_EXPORTS pcl::dss::Preprocessing<T>;
