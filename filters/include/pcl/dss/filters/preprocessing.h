/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/room_orientation.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>

#include <string>

namespace pcl {
namespace dss {

/** \brief What \ref Preprocessing found for one cloud. */
struct PreprocessingResult
{
  GravityEstimate gravity; ///< the gravity stage's estimate (status OK with a given Rtilt)
  bool gravity_ok = false; ///< false: the gravity stage failed (too few points, or no cue without fallback)
  RoomLayout room;         ///< yaw and floor of the upright cloud
  bool room_ok = false;    ///< false: the room stage failed (\ref error says why); gravity is still valid
  std::string error;       ///< why a stage failed (one line), empty otherwise
  double gravity_ms = 0.0; ///< wall time of the gravity stage
  double room_ms = 0.0;    ///< wall time of the room stage

  /** \brief Rtilt of the upright frame (tilt only): p_up = Rtilt * (x, z, -y). */
  const Eigen::Matrix3f&
  Rtilt () const
  {
    return gravity.Rtilt;
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief The tools' preprocessing stage: a camera-frame cloud -> gravity -> room.
 *
 * Runs \ref GravityAlignment (the tilt estimated from the cloud, or the frame's own Rtilt given with
 * \ref setRtilt), then \ref RoomOrientation on the upright cloud, which reuses the gravity stage's sample and
 * normals (\ref GravityAlignment::getUprightSample; none with a given Rtilt, then the room stage samples the
 * upright cloud itself). The output is the upright cloud (x right, y forward, z up); \ref getResult has Rtilt,
 * the room yaw and the floor. Indices set on this stage are passed on to the gravity stage (which keeps the indexed
 * points only).
 *
 * \code
 * pcl::dss::Preprocessing<pcl::PointXYZRGB> pre;
 * pre.setInputCloud (camera_cloud);
 * pcl::PointCloud<pcl::PointXYZRGB> upright;
 * pre.compute (upright);
 * const float yaw = pre.getResult ().room.yaw;
 * \endcode
 */
template <typename PointT> class Preprocessing : public pcl::PCLBase<PointT>
{
protected:
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;
  using pcl::PCLBase<PointT>::fake_indices_;

public:
  using PointCloud = pcl::PointCloud<PointT>;
  using Ptr = pcl::shared_ptr<Preprocessing<PointT>>;
  using ConstPtr = pcl::shared_ptr<const Preprocessing<PointT>>;

  Preprocessing () = default;

  /** \brief Use this Rtilt (the frame's own, e.g. SUN RGB-D extrinsics) instead of estimating the tilt. */
  void
  setRtilt (const Eigen::Matrix3f& Rtilt)
  {
    rtilt_ = Rtilt;
    fixed_rtilt_ = true;
  }

  /** \brief Estimate the tilt again (the default). */
  void
  clearRtilt ()
  {
    fixed_rtilt_ = false;
  }

  /** \brief True if a given Rtilt is used. */
  bool
  hasFixedRtilt () const
  {
    return fixed_rtilt_;
  }

  /** \brief Parameters of the gravity estimate. */
  void
  setGravityParams (const GravityEstimationParams& params)
  {
    gravity_params_ = params;
  }
  /** \brief Parameters of the gravity estimate. */
  const GravityEstimationParams&
  getGravityParams () const
  {
    return gravity_params_;
  }

  /** \brief Parameters of the room stage. */
  void
  setRoomParams (const RoomLayoutParams& params)
  {
    room_params_ = params;
  }
  /** \brief Parameters of the room stage. */
  const RoomLayoutParams&
  getRoomParams () const
  {
    return room_params_;
  }

  /** \brief A scene without gravity cue gets identity and FALLBACK (true, the default) or fails (false). */
  void
  setAllowFallback (bool allow)
  {
    allow_fallback_ = allow;
  }
  /** \brief See \ref setAllowFallback. */
  bool
  getAllowFallback () const
  {
    return allow_fallback_;
  }

  /** \brief CPU threads of both stages (their normal estimation); overrides the threads of both parameter sets. */
  void
  setNumberOfThreads (int threads)
  {
    threads_ = threads;
  }

  /** \brief Gravity, then room: \a upright gets the upright cloud (the input's organisation kept unless indices
   * are set). A failing room stage does not throw: the result says room_ok = false and why.
   * \throws InvalidInput if there is no input or the gravity stage fails (\ref getResult still holds its estimate
   * and the reason). */
  void
  compute (PointCloud& upright);

  /** \brief What the last compute() found. */
  const PreprocessingResult&
  getResult () const
  {
    return result_;
  }

  /** \brief The gravity stage's sample of the last compute() (null with a given Rtilt or after a failure). */
  const UprightSample::ConstPtr&
  getUprightSample () const
  {
    return sample_;
  }

protected:
  GravityEstimationParams gravity_params_;
  RoomLayoutParams room_params_;
  Eigen::Matrix3f rtilt_ = Eigen::Matrix3f::Identity ();
  bool fixed_rtilt_ = false;
  bool allow_fallback_ = true;
  int threads_ = 1;
  PreprocessingResult result_;
  UprightSample::ConstPtr sample_;

public:
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

} // namespace dss
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl/dss/filters/impl/preprocessing.hpp>
#endif
