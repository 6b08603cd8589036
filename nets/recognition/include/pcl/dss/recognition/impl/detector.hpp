/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/recognition/detector.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <sys/stat.h>

namespace pcl {
namespace dss {

namespace detector_detail {
inline double
msSince (std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now () - t0).count ();
}
inline bool
isFolder (const std::string& path)
{
  struct stat st
  {
  };
  return ::stat (path.c_str (), &st) == 0 && S_ISDIR (st.st_mode);
}
} // namespace detector_detail

template <typename PointT>
Detector<PointT>::Detector (RegionProposalNetwork::Ptr rpn, ObjectRecognitionNetwork::Ptr orn,
                            ObjectRecognitionNetwork::Ptr orn_depth)
    : rpn_ (std::move (rpn)), orn_ (std::move (orn)), orn_depth_ (std::move (orn_depth))
{
  if (!rpn_ || !orn_)
    DSS_THROW (InvalidInput, "pcl::dss::Detector", "needs an RPN and an ORN");
  if (orn_depth_ && orn_depth_->config ().hasImage ())
    DSS_THROW (InvalidInput, "pcl::dss::Detector", "the depth-only ORN has a 2D branch");
}

template <typename PointT>
typename Detector<PointT>::Ptr
Detector<PointT>::load (const std::string& folder, const DetectorOptions& options)
{
  if (!detector_detail::isFolder (folder))
    throw IOError (folder, "not a detector model folder (missing or not a folder)");
  for (const char* sub : {"rpn", "orn"})
    if (!detector_detail::isFolder (folder + "/" + sub))
      throw IOError (folder, std::string ("a detector model folder holds rpn/ and orn/; ") + sub + "/ is missing");
  RPNRunOptions ro;
  ro.device = options.device;
  ro.storage = options.storage;
  ro.device_index = options.device_index;
  ro.threads = options.threads;
  ORNRunOptions oo;
  oo.device = options.device;
  oo.storage = options.storage;
  oo.device_index = options.device_index;
  oo.threads = options.threads;
  oo.max_batch = options.max_batch;
  auto rpn = RegionProposalNetwork::load (folder + "/rpn", ro);
  if (options.top > 0) {
    RpnProposalOptions po = rpn->config ().proposals;
    po.top_total = options.top;
    rpn->setProposalOptions (po);
  }
  auto orn = ObjectRecognitionNetwork::load (folder + "/orn", oo);
  ObjectRecognitionNetwork::Ptr depth;
  if (detector_detail::isFolder (folder + "/orn_depth"))
    depth = ObjectRecognitionNetwork::load (folder + "/orn_depth", oo);
  try {
    return Ptr (new Detector<PointT> (rpn, orn, depth));
  } catch (const InvalidInput& e) {
    throw IOError (folder + "/orn_depth", e.what ());
  }
}

template <typename PointT>
void
Detector<PointT>::compute (OrientedBox3DVector& boxes)
{
  static const char* where = "pcl::dss::Detector::compute";
  const auto t0 = std::chrono::steady_clock::now ();
  boxes.clear ();
  result_ = DetectorResult ();
  if (!input_ || input_->empty ())
    DSS_THROW (InvalidInput, where, "no input cloud");
  if (!camera_.isValid ())
    DSS_THROW (InvalidInput, where, "no valid camera (setCamera)");
  if (!input_->isOrganized () || static_cast<int> (input_->width) != camera_.width
      || static_cast<int> (input_->height) != camera_.height)
    DSS_THROW (InvalidInput, where,
               "the cloud (" + std::to_string (input_->width) + " x " + std::to_string (input_->height)
                   + ") is not organised as the camera's image (" + std::to_string (camera_.width) + " x "
                   + std::to_string (camera_.height) + ")");
  ObjectRecognitionNetwork& orn = has_color_ || !orn_depth_ ? *orn_ : *orn_depth_;
  if (!has_color_ && orn.config ().hasImage ())
    DSS_THROW (InvalidInput, where,
               "the frame has no colour and the ORN has the 2D branch: add a depth-only ORN as orn_depth/ of the "
               "model folder");
  preprocessing_.setInputCloud (input_);
  preprocessing_.compute (upright_);
  result_.pre = preprocessing_.getResult ();
  result_.preprocess_ms = detector_detail::msSince (t0);
  CameraModel camera = camera_;
  camera.Rtilt = result_.pre.Rtilt ();
  const float yaw = result_.pre.room_ok ? result_.pre.room.yaw : 0.f;
  const std::size_t n = upright_.size ();
  std::vector<float> xyz (3 * n);
  std::vector<std::uint8_t> rgb (3 * n);
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  for (std::size_t i = 0; i < n; ++i) {
    const PointT& p = upright_[i];
    const bool ok = std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z);
    xyz[3 * i] = ok ? p.x : nan;
    xyz[3 * i + 1] = ok ? p.y : nan;
    xyz[3 * i + 2] = ok ? p.z : nan;
    rgb[3 * i] = p.r;
    rgb[3 * i + 1] = p.g;
    rgb[3 * i + 2] = p.b;
  }
  auto t1 = std::chrono::steady_clock::now ();
  const RPNResult proposals = rpn_->compute (xyz.data (), camera, yaw);
  result_.rpn_ms = detector_detail::msSince (t1);
  result_.num_proposals = proposals.boxes.size ();
  t1 = std::chrono::steady_clock::now ();
  ORNFrame frame;
  frame.upright_xyz = xyz.data ();
  frame.rgb = has_color_ ? rgb.data () : nullptr;
  frame.camera = camera;
  result_.used_color = has_color_ && orn.config ().hasImage ();
  const ORNResult r = orn.compute (frame, proposals.boxes);
  result_.orn_ms = detector_detail::msSince (t1);
  result_.orn_tsdf_ms = r.tsdf_ms;
  result_.orn_net_ms = r.net_ms;
  result_.orn_post_ms = r.post_ms;
  boxes = r.detections.boxes;
  result_.boxes = boxes;
  result_.total_ms = detector_detail::msSince (t0);
}

} // namespace dss
} // namespace pcl

#define PCL_INSTANTIATE_Detector(T) template class PCL_EXPORTS pcl::dss::Detector<T>;
