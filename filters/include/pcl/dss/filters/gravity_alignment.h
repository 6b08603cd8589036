/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/filters/gravity_core.h>
#include <pcl/dss/filters/manhattan.h>
#include <pcl/dss/filters/upright_sample.h>

#include <pcl/filters/filter.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

namespace pcl {
namespace dss {

/** \brief Estimate Rtilt from a (sampled) camera-frame cloud: its normals (PCL), then the PCL-free core
 * \ref estimateGravityFromNormals with PCL's RANSAC as its plane fitter.
 *
 * \param[in] cloud points in the camera frame (x right, y down, z forward); organised (height > 1, sampled as it
 *            is, any stride already applied) or not (voxel-downsampled inside). NaN points allowed. Normals and
 *            planes are worked out in the (x, z, -y) frame, which Rtilt then rotates upright.
 * \param[in] params thresholds
 * \param[out] sample optional: unless the status is FAILED, the points of \a cloud and the ones with normals,
 *             with their normals, rotated into the upright frame of the estimate (Rtilt * (x, z, -y)); emptied
 *             (null members) on FAILED
 * Never throws for bad clouds: the status says FAILED or FALLBACK (Rtilt identity) with a message.
 */
GravityEstimate
estimateGravity (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                 const GravityEstimationParams& params = GravityEstimationParams (), UprightSample* sample = nullptr);

/** \brief Rotates a camera-frame cloud into the upright frame (x right, y forward, z up) of DESIGN.md.
 *
 * p_up = Rtilt * (x, z, -y). Rtilt is either given (\ref setRtilt: datasets with extrinsics; status OK) or
 * estimated from the input at each filter() call: normals of a sampled cloud (integral images on organised clouds,
 * voxel grid + normal estimation otherwise), the Manhattan up direction (\ref estimateUpDirection), then the
 * lowest large horizontal plane by RANSAC (pcl::SACSegmentationFromNormals): its normal is gravity (FLOOR); when the
 * floor is barely visible the Manhattan direction is used (MANHATTAN); a scene without planes gets identity and
 * FALLBACK, or an exception when \ref setAllowFallback (false). Fewer than min_points valid points is FAILED and
 * filter() throws pcl::dss::InvalidInput. Rtilt holds tilt only: the minimal rotation taking up to +z.
 *
 * Without user indices the output keeps the input's organisation (NaN points stay NaN); with indices it holds the
 * indexed points only. All fields other than x, y, z (colour) are copied.
 */
template <typename PointT> class GravityAlignment : public pcl::Filter<PointT>
{
protected:
  using PointCloud = typename pcl::Filter<PointT>::PointCloud;
  using pcl::Filter<PointT>::filter_name_;
  using pcl::Filter<PointT>::input_;
  using pcl::Filter<PointT>::indices_;
  using pcl::Filter<PointT>::fake_indices_;

public:
  using Ptr = pcl::shared_ptr<GravityAlignment<PointT>>;
  using ConstPtr = pcl::shared_ptr<const GravityAlignment<PointT>>;

  /** \brief Estimating filter with default parameters. */
  GravityAlignment () { filter_name_ = "GravityAlignment"; }

  /** \brief Use this Rtilt (tilt only, as a dataset gives it) instead of estimating one; status becomes OK. */
  void
  setRtilt (const Eigen::Matrix3f& Rtilt);

  /** \brief Forget a given Rtilt: the next filter() estimates again. */
  void
  clearRtilt ()
  {
    fixed_rtilt_ = false;
  }

  /** \brief True if an Rtilt was given with \ref setRtilt. */
  bool
  hasFixedRtilt () const
  {
    return fixed_rtilt_;
  }

  /** \brief The Rtilt used by the last filter() (or given). */
  const Eigen::Matrix3f&
  getRtilt () const
  {
    return estimate_.Rtilt;
  }

  /** \brief The full rotation camera frame -> upright frame: Rtilt * [1 0 0; 0 0 1; 0 -1 0]. */
  Eigen::Matrix3f
  getCameraToUpright () const
  {
    return estimate_.Rtilt * cameraToTiltFrame ();
  }

  /** \brief Status of the last filter() / \ref estimate. */
  GravityStatus
  getStatus () const
  {
    return estimate_.status;
  }

  /** \brief Confidence of the last estimate (see GravityEstimate::confidence). */
  float
  getConfidence () const
  {
    return estimate_.confidence;
  }

  /** \brief Everything the last estimate found. */
  const GravityEstimate&
  getEstimate () const
  {
    return estimate_;
  }

  /** \brief Estimation parameters. */
  void
  setParams (const GravityEstimationParams& params)
  {
    params_ = params;
  }
  /** \brief Estimation parameters. */
  const GravityEstimationParams&
  getParams () const
  {
    return params_;
  }

  /** \brief If false, a FALLBACK estimate makes filter() throw instead of returning a level-camera cloud. */
  void
  setAllowFallback (bool allow)
  {
    allow_fallback_ = allow;
  }
  /** \brief See \ref setAllowFallback (default true). */
  bool
  getAllowFallback () const
  {
    return allow_fallback_;
  }

  /** \brief Threads for normal estimation of unorganised clouds. */
  void
  setNumberOfThreads (int threads)
  {
    params_.threads = threads;
  }

  /** \brief Estimate Rtilt from the input cloud (and indices) without filtering; never throws for bad clouds.
   * With a fixed Rtilt this returns OK at once. */
  GravityStatus
  estimate ();

  /** \brief The sampled points and normals the last estimate ran on, in its upright frame (the frame filter()
   * rotates into), for \ref RoomOrientation::setUprightSample. Null before any estimate, after a FAILED one and
   * with a given Rtilt (nothing sampled). Each estimate makes a new sample: a pointer kept stays valid. */
  UprightSample::ConstPtr
  getUprightSample () const
  {
    return sample_;
  }

protected:
  /** \brief Estimates (unless fixed) and rotates. */
  void
  applyFilter (PointCloud& output) override;

  /** \brief The sampled camera-frame cloud the estimate runs on. */
  pcl::PointCloud<pcl::PointXYZ>::Ptr
  makeSample () const;

  /** \brief Estimates from makeSample () into estimate_ and sample_. */
  void
  estimateFromSample ();

  GravityEstimationParams params_;
  GravityEstimate estimate_;
  UprightSample::ConstPtr sample_; ///< of the last estimate
  bool fixed_rtilt_ = false;
  bool allow_fallback_ = true;
};

} // namespace dss
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl/dss/filters/impl/gravity_alignment.hpp>
#endif
