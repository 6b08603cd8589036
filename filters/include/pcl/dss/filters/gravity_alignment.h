/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/filters/manhattan.h>
#include <pcl/dss/filters/upright_sample.h>

#include <pcl/filters/filter.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <string>

namespace pcl {
namespace dss {

/** \brief Where the Rtilt of a \ref GravityAlignment comes from, or why there is none. */
enum class GravityStatus
{
  OK,        ///< Rtilt given by the caller (setRtilt, e.g. from a dataset's extrinsics): nothing estimated
  FLOOR,     ///< estimated from a RANSAC floor plane
  MANHATTAN, ///< estimated from the dominant vertical direction of the scene's normals (floor barely visible)
  FALLBACK,  ///< no usable planes: Rtilt = identity (the camera is assumed level), flagged
  FAILED     ///< too few valid points to say anything (fewer than min_points, all NaN, empty)
};

/** \brief Name of a status ("OK", "FLOOR", ...). */
const char*
toString (GravityStatus status);

/** \brief Parameters of gravity estimation (\ref estimateGravity, \ref GravityAlignment). */
struct GravityEstimationParams
{
  int min_points = 100;                ///< fewer valid input points: FAILED
  int target_width = 160;              ///< organised clouds are sampled with a stride leaving about this many columns
  float max_range = 20.f;              ///< points farther than this (m) from the camera are ignored
  float voxel_leaf = 0.05f;            ///< unorganised clouds: voxel grid leaf (m) before normal estimation
  float normal_radius = 0.12f;         ///< unorganised clouds: normal estimation radius (m)
  float normal_smoothing = 6.f;        ///< organised clouds: integral-image smoothing (pixels of the sample)
  int min_normals = 50;                ///< fewer normals: FALLBACK
  UpEstimationParams up;               ///< the Manhattan search (max_tilt_deg bounds the tilt that can be found)
  float floor_normal_deg = 15.f;       ///< an upward normal within this of up marks a floor candidate
  float floor_min_below = 0.3f;        ///< the floor lies at least this far (m) below the camera
  float floor_bin = 0.03f;             ///< height histogram bin (m) of the lowest-level search
  float floor_min_fraction = 0.04f;    ///< a floor needs this share of the sampled normals ...
  int floor_min_points = 150;          ///< ... and at least this many RANSAC inliers
  float floor_band = 0.1f;             ///< RANSAC candidates lie within this (m) of the floor level
  float floor_distance = 0.02f;        ///< RANSAC inlier distance (m)
  float floor_max_deviation_deg = 8.f; ///< the floor normal must lie within this of the Manhattan up
  float floor_alone_fraction = 0.15f;  ///< a floor with fewer inliers than this share of the normals is refined
                                       ///< together with the vertical RANSAC planes (walls)
  float status_inlier_deg = 10.f;      ///< a normal within this of up or of the horizon counts as on a Manhattan plane
  float min_support = 0.3f;            ///< MANHATTAN needs this share of normals on horizontal or vertical surfaces
  int min_horizontal = 30;             ///< ... or this many on horizontal surfaces
  int max_planes = 5;                  ///< MANHATTAN: vertical RANSAC planes that refine the up direction
  int plane_min_points = 100;          ///< ... each with at least this many inliers
  float plane_distance = 0.03f;        ///< ... inlier distance (m)
  int threads = 1;                     ///< for normal estimation of unorganised clouds
};

/** \brief The outcome of gravity estimation. */
struct GravityEstimate
{
  GravityStatus status = GravityStatus::FAILED;
  Eigen::Matrix3f Rtilt = Eigen::Matrix3f::Identity (); ///< tilt only: p_up = Rtilt * (x, z, -y)
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ ();       ///< estimated up in the (x, z, -y) frame
  float confidence = 0.f; ///< heuristic in [0, 1]: 1 for OK, >= 0.5 for FLOOR, < 0.5 for MANHATTAN, 0 otherwise
  int num_points = 0;     ///< valid input points seen
  int num_normals = 0;    ///< sampled points with normals
  int floor_inliers = 0;  ///< RANSAC inliers of the floor (0 when none was accepted)
  Eigen::Vector4f floor_plane = Eigen::Vector4f::Zero (); ///< floor in the (x, z, -y) frame, normal along up
  UpEstimate manhattan; ///< the Manhattan-frame estimate (also computed when the floor wins)
  std::string message;  ///< one line: what was used, or why it fell back / failed

  /** \brief Tilt angle (radians) of the estimate: between up and the camera's own up. */
  float
  tiltAngle () const;

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief PCL-free-of-templates core: estimate Rtilt from a (sampled) camera-frame cloud.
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

/** \brief The axis swap of DESIGN.md: camera (x, y, z) -> (x, z, -y). */
Eigen::Matrix3f
cameraToTiltFrame ();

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
