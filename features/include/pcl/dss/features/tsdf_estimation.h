/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/frame.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>

#include <memory>

namespace pcl {
namespace dss {

/** \brief Truncated signed distance features of an organised RGB-D cloud (Deep Sliding Shapes, section 3.1).
 *
 * Computes a TSDFVolume either over the scene grid (VoxelGrid::sceneDefault(): 208 x 208 x 100 at 2.5 cm, axes
 * along the room: \ref setRoomYaw) or over a batch of oriented boxes (each padded by 1.25, 30^3 voxels along the
 * box basis), on the CPU or with CUDA. The input cloud must be organised with the camera's image size (the sign of
 * a voxel comes from projecting it into that image); it is given in the upright frame (default) or in the camera
 * frame (\ref setCloudFrame). NaN points are missing depth.
 *
 * PCL's contract: compute() runs initCompute(), the work, then deinitCompute(). Indices (setIndices) are honoured:
 * only the indexed points feed the TSDF, and the cloud keeps its pixel grid, the other pixels counting as missing
 * depth (so they neither give nearest points nor make voxels behind a surface). An index outside the cloud or an
 * empty index list is an InvalidInput.
 *
 * \code
 * pcl::dss::TSDFEstimation<pcl::PointXYZRGB> est;
 * est.setInputCloud (cloud);            // organised, upright frame
 * est.setCameraModel (frame.camera);    // intrinsics + Rtilt
 * est.setEncoding (pcl::dss::TSDFEncoding::DIRECTIONAL);
 * pcl::dss::TSDFVolume vol;
 * est.compute (vol);                    // 3 x 208 x 208 x 100
 * \endcode
 */
template <typename PointT> class TSDFEstimation : public pcl::PCLBase<PointT>
{
public:
  using Ptr = pcl::shared_ptr<TSDFEstimation<PointT>>;
  using ConstPtr = pcl::shared_ptr<const TSDFEstimation<PointT>>;
  using PointCloud = pcl::PointCloud<PointT>;
  using PointCloudConstPtr = typename PointCloud::ConstPtr;
  using pcl::PCLBase<PointT>::setInputCloud;
  using pcl::PCLBase<PointT>::getInputCloud;

  TSDFEstimation () = default;

  /** \brief The camera that took the cloud: intrinsics, image size (= cloud size) and Rtilt. */
  void
  setCameraModel (const CameraModel& camera)
  {
    camera_ = camera;
    has_camera_ = true;
  }

  /** \brief The camera model. */
  const CameraModel&
  getCameraModel () const
  {
    return camera_;
  }

  /** \brief Frame of the input points: PointFrame::UPRIGHT (default; p_up = Rtilt * (x, z, -y)) or
   * PointFrame::CAMERA (converted with the camera model). */
  void
  setCloudFrame (PointFrame frame)
  {
    cloud_frame_ = frame;
  }

  /** \brief Frame of the input points. */
  PointFrame
  getCloudFrame () const
  {
    return cloud_frame_;
  }

  /** \brief Compute over one scene grid (default VoxelGrid::sceneDefault()); its origin is in the room frame. */
  void
  setSceneGrid (const VoxelGrid& grid)
  {
    scene_ = grid;
    use_boxes_ = false;
  }

  /** \brief The scene grid. */
  const VoxelGrid&
  getSceneGrid () const
  {
    return scene_;
  }

  /** \brief Room yaw (radians): the scene grid's x axis points at this angle about +z in the upright frame, i.e.
   * points are rotated by -yaw before they meet the grid, and the distance channels are along the room axes. */
  void
  setRoomYaw (float yaw)
  {
    room_yaw_ = yaw;
  }

  /** \brief The room yaw (radians). */
  float
  getRoomYaw () const
  {
    return room_yaw_;
  }

  /** \brief Compute over a batch of oriented boxes (upright frame) instead of the scene grid: each box padded by
   * \a padding, \a dims voxels along each basis row. An empty batch gives an empty volume. */
  void
  setBoxes (const OrientedBox3DVector& boxes, float padding = 1.25f, int dims = 30)
  {
    boxes_ = boxes;
    padding_ = padding;
    box_dims_ = dims;
    use_boxes_ = true;
  }

  /** \brief The boxes (used when \ref usesBoxes). */
  const OrientedBox3DVector&
  getBoxes () const
  {
    return boxes_;
  }

  /** \brief True after setBoxes, false after setSceneGrid. */
  bool
  usesBoxes () const
  {
    return use_boxes_;
  }

  /** \brief The channels to compute (default DIRECTIONAL). */
  void
  setEncoding (TSDFEncoding e)
  {
    options_.encoding = e;
  }

  /** \brief The encoding. */
  TSDFEncoding
  getEncoding () const
  {
    return options_.encoding;
  }

  /** \brief Truncation in voxels (default 2, the paper's). */
  void
  setTruncation (float voxels)
  {
    options_.truncation = voxels;
  }

  /** \brief Truncation in voxels. */
  float
  getTruncation () const
  {
    return options_.truncation;
  }

  /** \brief Store IEEE half instead of float. */
  void
  setHalfPrecision (bool half)
  {
    options_.half = half;
  }

  /** \brief Whether half precision is stored. */
  bool
  getHalfPrecision () const
  {
    return options_.half;
  }

  /** \brief CPU (default) or CUDA (throws at compute if this build has no CUDA). */
  void
  setDevice (TSDFDevice d)
  {
    device_ = d;
  }

  /** \brief The device. */
  TSDFDevice
  getDevice () const
  {
    return device_;
  }

  /** \brief CPU threads (0 = OpenMP's default). */
  void
  setNumberOfThreads (int n)
  {
    options_.threads = n;
  }

  /** \brief Compute the volume (initCompute, the TSDF of the indexed points, deinitCompute). Throws InvalidInput
   * for a missing, empty or unorganised cloud, bad indices, a missing or mismatching camera, an invalid grid or box,
   * or CUDA asked for in a build without it. */
  void
  compute (TSDFVolume& output);

protected:
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;
  using pcl::PCLBase<PointT>::fake_indices_;
  using pcl::PCLBase<PointT>::initCompute;
  using pcl::PCLBase<PointT>::deinitCompute;

  /** \brief The work of compute(), between initCompute and deinitCompute. */
  void
  computeVolume (TSDFVolume& output);

  CameraModel camera_;                           ///< intrinsics + Rtilt
  bool has_camera_ = false;                      ///< setCameraModel was called
  PointFrame cloud_frame_ = PointFrame::UPRIGHT; ///< frame of input_
  VoxelGrid scene_ = VoxelGrid::sceneDefault (); ///< scene grid (room frame)
  float room_yaw_ = 0.f;                         ///< room yaw (radians)
  OrientedBox3DVector boxes_;                    ///< box batch
  float padding_ = 1.25f;                        ///< box padding factor
  int box_dims_ = 30;                            ///< voxels per box axis
  bool use_boxes_ = false;                       ///< boxes instead of the scene grid
  TSDFOptions options_;                          ///< encoding, truncation, precision, threads
  TSDFDevice device_ = TSDFDevice::CPU;          ///< where to compute
  TSDFWorkspace workspace_; ///< scratch memory (CPU, or the CUDA context), kept between calls to compute

public:
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Run the CPU core or, in builds with CUDA, the CUDA one (throws InvalidInput otherwise), each with the
 * scratch memory of \a workspace when given (for CUDA: the context and device buffers it keeps). */
void
computeTSDFOnDevice (TSDFDevice device, const TSDFFrame& frame, const TSDFGridVector& grids,
                     const Eigen::Vector3i& dims, const TSDFOptions& opt, TSDFVolume& out,
                     TSDFWorkspace* workspace = nullptr);

/** \brief True if this build of pcl_dss_features can run the CUDA TSDF (a device may still be missing). */
bool
tsdfCudaCompiledIn ();

} // namespace dss
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl/dss/features/impl/tsdf_estimation.hpp>
#endif
