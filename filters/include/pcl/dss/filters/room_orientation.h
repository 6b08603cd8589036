/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/filters/manhattan.h>
#include <pcl/dss/filters/room_core.h>
#include <pcl/dss/filters/upright_sample.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

namespace pcl {
namespace dss {

/** \brief Yaw and floor of a PointXYZ cloud in the upright frame: its normals (PCL), then the PCL-free core
 * \ref estimateRoomLayoutFromNormals with PCL's RANSAC as its plane fitter.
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
 *
 * compute() runs initCompute, the estimate, deinitCompute. Indices are honoured: only the indexed points (and their
 * given normals) are used, sampled as an unorganised cloud; with an upright sample neither the cloud nor its indices
 * are read (the sample is the gravity stage's, of its own input).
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
