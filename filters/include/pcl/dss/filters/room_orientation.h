/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/filters/manhattan.h>
#include <pcl/dss/filters/upright_sample.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

namespace pcl {
namespace dss {

/** \brief Parameters of \ref estimateRoomLayout / \ref RoomOrientation. */
struct RoomLayoutParams
{
  int min_points = 100;          ///< fewer valid points: compute() throws InvalidInput
  int target_width = 160;        ///< organised clouds are sampled with a stride leaving about this many columns
  float voxel_leaf = 0.05f;      ///< unorganised clouds: voxel grid leaf (m)
  float normal_radius = 0.12f;   ///< unorganised clouds: normal estimation radius (m)
  float normal_smoothing = 6.f;  ///< organised clouds: integral-image smoothing (pixels of the sample)
  int max_given_normals = 40000; ///< given normals are strided down to about this many
  YawEstimationParams yaw;       ///< the yaw histogram
  bool yaw_area_weights = true;  ///< weight wall normals by the squared range (the surface area they stand for) ...
  float yaw_min_range = 1.f;     ///< ... with the range clamped to [yaw_min_range, yaw_max_range] (m)
  float yaw_max_range = 6.f;
  int max_planes = 6;                ///< vertical RANSAC planes that refine the histogram's yaw (0: histogram only)
  int plane_min_points = 100;        ///< ... each with at least this many inliers
  float plane_distance = 0.03f;      ///< ... inlier distance (m)
  float floor_normal_deg = 15.f;     ///< upward normals (facing the camera) within this of +z are floor candidates ...
  float floor_min_below = 0.3f;      ///< ... that lie at least this far (m) below the camera (z < -floor_min_below)
  float floor_bin = 0.03f;           ///< height histogram bin (m)
  float floor_min_fraction = 0.015f; ///< a floor needs this share of the sampled normals ...
  int floor_min_points = 100;        ///< ... and at least this many RANSAC inliers
  float floor_band = 0.1f;           ///< RANSAC candidates lie within this (m) of the floor level
  float floor_distance = 0.02f;      ///< RANSAC inlier distance (m)
  float floor_eps_deg = 5.f;         ///< the floor plane's normal lies within this of +z
  float floor_below_margin = 0.1f;   ///< a plane is no floor when more points than allowed lie this far (m) below it:
  int floor_max_below_points = 30;   ///< ... more than this many ...
  float floor_max_below_fraction = 0.003f; ///< ... or this share of the valid points (then: flagged percentile)
  float fallback_percentile = 0.01f;       ///< no floor plane: the floor is this quantile of z (flagged)
  int threads = 1;
};

/** \brief Room yaw and floor height of an upright scene. */
struct RoomLayout
{
  float yaw = 0.f;               ///< radians in [-pi/4, pi/4): room axes are yaw + k pi/2 about z (anchors' room_yaw)
  bool yaw_valid = false;        ///< false: too few wall normals (yaw = 0 then)
  float yaw_confidence = 0.f;    ///< share of wall normals that support the yaw
  int yaw_support = 0;           ///< wall normals near the yaw
  int yaw_planes = 0;            ///< RANSAC wall planes that refined the yaw (0: histogram estimate)
  float floor_height = 0.f;      ///< z of the floor in the upright frame (m; the camera is at z = 0)
  bool floor_from_plane = false; ///< false: floor_height is a low percentile of z (no floor plane found), flagged
  int floor_inliers = 0;         ///< RANSAC inliers of the floor plane
  int floor_points_below = 0;    ///< valid points more than floor_below_margin below the lowest horizontal plane found
  Eigen::Vector4f floor_plane = Eigen::Vector4f::Zero (); ///< (a, b, c, d), normal up
  int num_points = 0;                                     ///< valid input points
  int num_normals = 0;                                    ///< sampled points with normals

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Core of \ref RoomOrientation on a PointXYZ cloud in the upright frame.
 * \param[in] cloud upright points; organised clouds are sampled as they are (stride applied by the caller)
 * \param[in] normals optional normals of \a cloud (same size, any orientation); computed when null
 * \throws InvalidInput when fewer than params.min_points points are valid, or normals do not match the cloud
 */
RoomLayout
estimateRoomLayout (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                    const pcl::PointCloud<pcl::Normal>::ConstPtr& normals,
                    const RoomLayoutParams& params = RoomLayoutParams ());

/** \brief \ref estimateRoomLayout on a sample whose normals are known (e.g. \ref GravityAlignment::getUprightSample):
 * nothing is sampled and no normal is computed.
 * \param[in] sample upright points (\a sample.cloud: every sampled point, for the floor's checks and fallback) and
 *            the points with normals (\a sample.points, \a sample.normals: unit normals facing the camera)
 * \throws InvalidInput when a member is null, points and normals differ in size, or fewer than params.min_points
 *         points of \a sample.cloud are valid
 */
RoomLayout
estimateRoomLayout (const UprightSample& sample, const RoomLayoutParams& params = RoomLayoutParams ());

/** \brief The room's major horizontal directions (yaw) and the floor height of an upright cloud.
 *
 * Yaw: the histogram of the wall normals' angles modulo 90 degrees, refined by a circular mean
 * (\ref estimateRoomYaw). Floor: the lowest large horizontal plane (the lowest well-supported level of upward
 * normals, then pcl::SACSegmentationFromNormals with a plane normal near +z); when none is found, a low percentile
 * of z, flagged by floor_from_plane = false. Normals are computed (integral images on organised clouds, voxel grid
 * + normal estimation otherwise) unless given with \ref setInputNormals, or the whole sample is taken from the
 * gravity stage (\ref setUprightSample). Used by the anchors (room_yaw) and by 3D Selective Search.
 */
template <typename PointT> class RoomOrientation : public pcl::PCLBase<PointT>
{
protected:
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;
  using pcl::PCLBase<PointT>::fake_indices_;

public:
  using PointCloud = pcl::PointCloud<PointT>;
  using NormalCloud = pcl::PointCloud<pcl::Normal>;
  using Ptr = pcl::shared_ptr<RoomOrientation<PointT>>;
  using ConstPtr = pcl::shared_ptr<const RoomOrientation<PointT>>;

  RoomOrientation () = default;

  /** \brief The upright cloud. Forgets a sample set with \ref setUprightSample (it belongs to another cloud). */
  void
  setInputCloud (const typename PointCloud::ConstPtr& cloud) override
  {
    sample_.reset ();
    pcl::PCLBase<PointT>::setInputCloud (cloud);
  }

  /** \brief Use the gravity stage's sample of this frame (\ref GravityAlignment::getUprightSample) instead of
   * sampling the input cloud and computing normals again: compute() then reads neither the input cloud, its indices
   * nor \ref setInputNormals, and the sample's normals are the gravity stage's (its normal parameters, not these).
   * Set it after setInputCloud, which forgets it; null: sample the input again. */
  void
  setUprightSample (const UprightSample::ConstPtr& sample)
  {
    sample_ = sample;
  }
  /** \brief See \ref setUprightSample. */
  const UprightSample::ConstPtr&
  getUprightSample () const
  {
    return sample_;
  }

  /** \brief Normals of the input cloud (same size; e.g. from a pcl::NormalEstimation run); null: computed. */
  void
  setInputNormals (const NormalCloud::ConstPtr& normals)
  {
    normals_ = normals;
  }

  /** \brief Parameters. */
  void
  setParams (const RoomLayoutParams& params)
  {
    params_ = params;
  }
  /** \brief Parameters. */
  const RoomLayoutParams&
  getParams () const
  {
    return params_;
  }

  /** \brief Estimate yaw and floor height. \throws InvalidInput on no input (neither cloud nor sample), fewer than
   * min_points valid points, mismatched normals or an incomplete sample. */
  void
  compute (RoomLayout& layout);

  /** \brief Result of the last compute(). */
  const RoomLayout&
  getLayout () const
  {
    return layout_;
  }
  /** \brief Room yaw (radians, [-pi/4, pi/4)) of the last compute(). */
  float
  getYaw () const
  {
    return layout_.yaw;
  }
  /** \brief Floor height (m) of the last compute(). */
  float
  getFloorHeight () const
  {
    return layout_.floor_height;
  }
  /** \brief False when the last floor height is a percentile fallback. */
  bool
  isFloorFromPlane () const
  {
    return layout_.floor_from_plane;
  }

protected:
  NormalCloud::ConstPtr normals_;
  UprightSample::ConstPtr sample_;
  RoomLayoutParams params_;
  RoomLayout layout_;
};

} // namespace dss
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl/dss/filters/impl/room_orientation.hpp>
#endif
