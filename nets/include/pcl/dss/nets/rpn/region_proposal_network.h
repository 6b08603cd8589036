/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/rpn/rpn_model.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

namespace gpu {
class Context; // <pcl/dss/gpu/context.h> (pcl_dss_gpu, built with CUDA only)
} // namespace gpu

/** \brief Where and how an RPN runs. */
struct RPNRunOptions
{
  TSDFDevice device = TSDFDevice::CPU; ///< CPU (oneDNN or plain loops) or CUDA (TSDF and net on the GPU)
  DType storage = DType::Float16;      ///< activation storage on CUDA (the CPU always uses float32)
  int device_index = 0;                ///< CUDA device (when no context is given)
  /** \brief The GPU context the TSDF and the net share (CUDA): one stream, so the TSDF's result feeds the net in
   * stream order with no host wait. Null: one is made on device_index. */
  std::shared_ptr<gpu::Context> context;
  int threads = 0;                     ///< CPU threads of the TSDF, the backend, the anchors (0: all cores)
};

/** \brief Proposals of one frame, best first. */
struct RPNResult
{
  OrientedBox3DVector boxes;                     ///< upright frame, oriented by the room; score = object probability
  std::vector<int> anchor_type;                  ///< per box: its anchor type (index into RPNModelConfig::anchor_types)
  std::vector<std::int64_t> anchor;              ///< per box: its anchor (AnchorSet index layout)
  std::size_t num_anchors = 0;                   ///< anchors of the grid
  std::size_t num_non_empty = 0;                 ///< anchors left after empty-anchor removal (num_anchors without it)
  double tsdf_ms = 0, net_ms = 0, decode_ms = 0; ///< wall time of the stages (tsdf_ms 0 for a given volume)
};

/** \brief The PCL-free core of the 3D Region Proposal Network (Song & Xiao 2016, section 3): the room-aligned
 * scene TSDF of a frame through a two-level 3D ConvNet, a two-class softmax per anchor, empty-anchor removal with
 * a 3D integral image of the points, box regression and 3D NMS per anchor type (pcl_dss_common's
 * decodeRpnProposals) -> at most 2000 scored boxes.
 *
 * A model is a folder (docs/rpn.md): model.json (RPNModelConfig), spec.json (the net, Input "data" of
 * [1, channels, grid dims]) and weights.safetensors. On CUDA the TSDF is computed on the device and copied into
 * the net's input blob device to device (TSDFCudaContext::deviceResult, no host round trip); the four head blobs
 * come back to the host for the softmax and the decoding. One object runs on one thread at a time.
 *
 * \code
 * auto rpn = pcl::dss::RegionProposalNetwork::load ("models/rpn_compact_synth");
 * pcl::dss::RPNResult r = rpn->compute (upright_xyz.data (), camera, room_yaw);
 * \endcode
 */
class RegionProposalNetwork
{
public:
  using Ptr = std::shared_ptr<RegionProposalNetwork>;
  using ConstPtr = std::shared_ptr<const RegionProposalNetwork>;

  /** \brief A net of \a spec (its input set from \a config) with weights initialised from \a seed.
   * \throws InvalidInput for a spec that lacks the input or a head, heads whose shapes do not fit the anchors of
   * \a config, or a device that cannot be used. */
  RegionProposalNetwork (const nlohmann::json& spec, const RPNModelConfig& config,
                         const RPNRunOptions& options = RPNRunOptions (), std::uint64_t seed = 1);
  ~RegionProposalNetwork ();
  RegionProposalNetwork (const RegionProposalNetwork&) = delete;
  RegionProposalNetwork&
  operator= (const RegionProposalNetwork&)
      = delete;

  /** \brief Load a model folder. Throws IOError naming the file: a missing folder, model.json, spec.json or
   * weights file, a malformed or unsupported model.json, a spec whose input does not match the grid, and weights
   * that do not fit the spec (the tensor and both shapes, a missing or an extra tensor). */
  static Ptr
  load (const std::string& folder, const RPNRunOptions& options = RPNRunOptions ());

  /** \brief Write the model folder atomically (a temporary sibling folder renamed into place; an existing folder
   * is replaced): model.json, spec.json and the weights stored as config ().weights_storage. */
  void
  save (const std::string& folder) const;

  /** \brief Write the three files of a model folder into the existing folder \a folder (each file atomically). */
  static void
  writeModelFiles (const std::string& folder, const nlohmann::json& spec, const RPNModelConfig& config, const Net& net);

  /** \brief The model's configuration. */
  const RPNModelConfig&
  config () const
  {
    return config_;
  }
  /** \brief Change how proposals are decoded (NMS threshold, top per type, top overall). */
  void
  setProposalOptions (const RpnProposalOptions& options)
  {
    config_.proposals = options;
  }
  /** \brief Whether empty anchors are dropped before decoding (the model's setting by default; off: the paper's
   * ablation, every anchor decoded). */
  void
  setEmptyAnchorRemoval (bool remove)
  {
    config_.remove_empty = remove;
  }
  /** \brief The inference spec (input of one volume). */
  const nlohmann::json&
  spec () const
  {
    return spec_;
  }
  /** \brief The net (its weights can be replaced with loadWeights). */
  Net&
  net ()
  {
    return *net_;
  }
  const RPNRunOptions&
  options () const
  {
    return options_;
  }

  /** \brief Proposals from a ready scene volume: \a volume must hold one grid of the model's dims and encoding
   * (rpnSceneGrids of \a room_yaw); \a upright_points are the frame's points (non-finite ones are skipped) for the
   * empty-anchor counts. Throws InvalidInput on a volume that does not fit the model. */
  RPNResult
  compute (const TSDFVolume& volume, const std::vector<Eigen::Vector3f>& upright_points, float room_yaw);

  /** \brief Proposals from an organised upright cloud (3 floats a pixel, camera.width x camera.height, NaN =
   * missing; CameraModel::cameraToUpright takes camera points there) and the room yaw: the scene TSDF is built on
   * the model's device. Throws InvalidInput for an empty or all-invalid cloud or a bad camera. */
  RPNResult
  compute (const float* upright_xyz, const CameraModel& camera, float room_yaw);

private:
  void
  checkHeads () const;
  RPNResult
  decodeHeads (const std::vector<Eigen::Vector3f>& upright_points, float room_yaw);

  struct Impl;
  nlohmann::json spec_;
  RPNModelConfig config_;
  RPNRunOptions options_;
  Net::Ptr net_;
  std::unique_ptr<Impl> impl_;
};

} // namespace dss
} // namespace pcl
