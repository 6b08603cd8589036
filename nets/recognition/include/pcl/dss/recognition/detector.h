/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/filters/preprocessing.h>
#include <pcl/dss/nets/orn/object_recognition_network.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>

#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Where and how a Detector runs its nets. */
struct DetectorOptions
{
  TSDFDevice device = TSDFDevice::CPU; ///< CPU or CUDA (TSDF, RPN and ORN)
  DType storage = DType::Float16;      ///< activation storage on CUDA
  int device_index = 0;                ///< CUDA device
  int threads = 0;                     ///< CPU threads (0: all cores)
  int max_batch = 500;                 ///< ORN proposals a forward pass
  int top = 0;                         ///< RPN proposals handed to the ORN (0: the RPN model's, 2000)
};

/** \brief What a Detector's last compute () did. */
struct DetectorResult
{
  OrientedBox3DVector boxes;     ///< detections, upright frame of the estimated (or given) Rtilt
  PreprocessingResult pre;       ///< gravity and room
  std::size_t num_proposals = 0; ///< RPN proposals handed to the ORN
  bool used_color = false;       ///< the ORN's 2D branch saw the colour image
  double preprocess_ms = 0, rpn_ms = 0, orn_ms = 0, total_ms = 0;
  double orn_tsdf_ms = 0, orn_net_ms = 0, orn_post_ms = 0; ///< orn_ms split by stage

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Deep Sliding Shapes as one PCL pipeline stage: an organised cloud in the camera frame (its colours the
 * colour image) -> gravity and room (Preprocessing) -> the upright cloud's scene TSDF -> RegionProposalNetwork ->
 * each proposal's TSDF (and 2D box) -> ObjectRecognitionNetwork -> post-processed amodal boxes.
 *
 * A model folder holds `rpn/` and `orn/` (the nets' model folders), optionally `orn_depth/`, a depth-only ORN used
 * for clouds without colour (setHasColor (false)); without it such a cloud fails with a clear error when `orn/` has
 * the 2D branch.
 *
 * \code
 * auto det = pcl::dss::Detector<pcl::PointXYZRGB>::load ("models/dss_compact_synth");
 * det->setCamera (camera);           // intrinsics of the organised cloud
 * det->setInputCloud (cloud);        // camera frame, organised
 * pcl::dss::OrientedBox3DVector boxes;
 * det->compute (boxes);
 * \endcode
 */
template <typename PointT> class Detector : public pcl::PCLBase<PointT>
{
public:
  using PointCloud = pcl::PointCloud<PointT>;
  using Ptr = pcl::shared_ptr<Detector<PointT>>;
  using ConstPtr = pcl::shared_ptr<const Detector<PointT>>;
  using pcl::PCLBase<PointT>::input_;

  /** \brief A detector of these nets (orn_depth may be null). */
  Detector (RegionProposalNetwork::Ptr rpn, ObjectRecognitionNetwork::Ptr orn,
            ObjectRecognitionNetwork::Ptr orn_depth = nullptr);

  /** \brief Load `rpn/`, `orn/` and (if present) `orn_depth/` of \a folder. \throws IOError naming the folder or
   * file that is missing or bad. */
  static Ptr
  load (const std::string& folder, const DetectorOptions& options = DetectorOptions ());

  /** \brief Intrinsics and image size of the input cloud (its Rtilt is ignored: see setRtilt). */
  void
  setCamera (const CameraModel& camera)
  {
    camera_ = camera;
  }
  /** \brief Use this Rtilt instead of estimating the tilt (e.g. SUN RGB-D's, to score against its ground truth). */
  void
  setRtilt (const Eigen::Matrix3f& Rtilt)
  {
    preprocessing_.setRtilt (Rtilt);
  }
  /** \brief Estimate the tilt again (the default). */
  void
  clearRtilt ()
  {
    preprocessing_.clearRtilt ();
  }
  /** \brief Whether the cloud's colours are a real image (false: a depth-only frame; the depth-only ORN runs). */
  void
  setHasColor (bool has)
  {
    has_color_ = has;
  }
  /** \brief The preprocessing stage (its parameters). */
  Preprocessing<PointT>&
  preprocessing ()
  {
    return preprocessing_;
  }

  /** \brief Detect: \a boxes get the detections (upright frame, label, name, score).
   * \throws InvalidInput for no input, an unorganised cloud or one whose size is not the camera's, a failing
   * gravity stage, or a frame without colour and no depth-only ORN. */
  void
  compute (OrientedBox3DVector& boxes);

  /** \brief What the last compute () did (stage times included). */
  const DetectorResult&
  getResult () const
  {
    return result_;
  }
  /** \brief The upright cloud of the last compute (). */
  const PointCloud&
  getUprightCloud () const
  {
    return upright_;
  }

private:
  RegionProposalNetwork::Ptr rpn_;
  ObjectRecognitionNetwork::Ptr orn_, orn_depth_;
  Preprocessing<PointT> preprocessing_;
  CameraModel camera_;
  bool has_color_ = true;
  PointCloud upright_;
  DetectorResult result_;

public:
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

} // namespace dss
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl/dss/recognition/impl/detector.hpp>
#endif
