/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/anchor_occupancy.h>
#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/frame.h>
#include <pcl/dss/common/rpn_proposals.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/nets/tensor.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Version of model.json that this library writes and reads (docs/rpn.md, "The model folder"). */
constexpr int kRPNModelFormatVersion = 1;

/** \brief File names inside an RPN model folder. */
constexpr const char* kRPNModelFile = "model.json";
constexpr const char* kRPNSpecFile = "spec.json";
constexpr const char* kRPNWeightsFile = "weights.safetensors";

/** \brief Blob names the RPN specs use: the input volume and the two levels' heads (models/rpn_*.json). */
constexpr const char* kRPNInputBlob = "data";
constexpr const char* kRPNScoreBlob[2] = {"score_l1", "score_l2"};
constexpr const char* kRPNBBoxBlob[2] = {"bbox_l1", "bbox_l2"};

/** \brief What an RPN model is besides its layers and weights: the scene grid, the TSDF encoding, the anchors,
 * empty-anchor removal and proposal decoding, the weights' storage type and how it was trained (model.json).
 *
 * The anchors are derived from the grid: the first anchor centre is the grid's minimum corner, the stride four
 * voxels (the heads sit after two 2x poolings) and floor(dims / 4) + 1 positions per axis, which for the paper's
 * grid (208 x 208 x 100 at 2.5 cm from (-2.6, 0.4, -1.5)) gives its 53 x 53 x 26 anchor grid at 0.1 m. */
struct RPNModelConfig
{
  VoxelGrid grid = VoxelGrid::sceneDefault ();                ///< the scene volume in the room frame
  TSDFEncoding encoding = TSDFEncoding::DIRECTIONAL;          ///< TSDF channels fed to the net
  float truncation = 2.f;                                     ///< TSDF truncation (voxels)
  std::vector<AnchorType> anchor_types = paperAnchorTypes (); ///< level-1 types first, then level 2
  bool remove_empty = true;                                   ///< drop empty anchors before decoding (and in training)
  EmptyAnchorOptions empty;                                   ///< the emptiness threshold
  RpnProposalOptions proposals;                               ///< NMS per type, top per type, top overall
  DType weights_storage = DType::Float32;                     ///< element type of weights.safetensors
  nlohmann::json training = nlohmann::json::object ();        ///< free-form: commands, log file, iterations, seeds

  /** \brief The anchor set of this grid (see the class description). */
  AnchorSet
  anchorSet () const;

  /** \brief Shape of the net's input for \a batch volumes: [batch, channels, dims.x, dims.y, dims.z]. */
  Shape
  inputShape (int batch = 1) const;

  /** \brief Number of anchor types of level \a level (1 or 2). */
  int
  typesOfLevel (int level) const;

  /** \brief Throws InvalidInput naming \a origin and the problem (invalid grid, no anchor type of a level, a level
   * other than 1 or 2, level 2 before level 1, bad truncation or thresholds). */
  void
  validate (const std::string& origin) const;

  /** \brief model.json's content (format version included; \a spec and \a weights name the other two files). */
  nlohmann::json
  toJson () const;

  /** \brief Parse model.json; throws IOError naming \a origin and the key on a missing key, a wrong type or a
   * version other than kRPNModelFormatVersion. */
  static RPNModelConfig
  fromJson (const nlohmann::json& j, const std::string& origin);
};

/** \brief A copy of \a spec whose Input layer "data" has \a input_shape. Throws InvalidInput when the spec has no
 * such layer or lacks one of the four head blobs (kRPNScoreBlob, kRPNBBoxBlob). */
nlohmann::json
rpnSpecWithInput (const nlohmann::json& spec, const Shape& input_shape);

/** \brief The training net of an RPN: \a spec with its input set for \a batch volumes of \a config, and per level
 * the inputs "label_l<n>" [batch, A P] (1 object, 0 background, -1 not sampled), "target_l<n>" and "bw_l<n>"
 * [batch, 6 A, positions] (regression targets and their weights) and the losses: a softmax log loss
 * "cls_loss_l<n>" over the scores reshaped to [batch, 2, A P] (normalised by the sampled anchors) and a smooth
 * L1 loss "reg_loss_l<n>" over the offsets (normalised by the sum of the weights). The loss weights are 1. Head
 * layers without a "weight_std" start from a Gaussian of std 0.01. */
nlohmann::json
rpnTrainingSpec (const nlohmann::json& spec, const RPNModelConfig& config, int batch);

/** \brief The TSDF frame of an organised upright cloud (3 floats a pixel, NaN = missing) seen by \a camera
 * (its Rtilt takes camera points upright): world_to_camera = camera.cameraToUpright ()^T. */
TSDFFrame
tsdfFrameFromUpright (const float* upright_xyz, const CameraModel& camera);

/** \brief The room yaw the RPN uses for \a room_yaw: the same room directions (a Manhattan room is the same
 * turned by 90 degrees), the one in [-pi/4, pi/4) so that the scene grid (y forward from the camera) covers
 * what the camera sees. A yaw of the synthetic generator or of pcl_dss_filters' room estimate may be any angle. */
float
rpnRoomYaw (float room_yaw);

/** \brief The scene grid of \a config turned by rpnRoomYaw (\a room_yaw), as the TSDF takes it. */
TSDFGridVector
rpnSceneGrids (const RPNModelConfig& config, float room_yaw);

/** \brief TSDF options of \a config (encoding, truncation) with \a threads CPU threads and float or half storage. */
TSDFOptions
rpnTSDFOptions (const RPNModelConfig& config, int threads, bool half);

/** \brief The finite points of an organised cloud of \a n points (3 floats each), for empty-anchor removal. */
std::vector<Eigen::Vector3f>
finitePoints (const float* xyz, std::size_t n);

/** \brief Two-class softmax of one level's scores [2 A, P] (channel a background, A + a object) into \a prob
 * (same layout): the probabilities decodeRpnProposals takes. */
void
rpnSoftmax (const float* score, int num_types, std::size_t positions, float* prob);

} // namespace dss
} // namespace pcl
