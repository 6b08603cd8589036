/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/detection_postprocess.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/orn/orn_model.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

namespace gpu {
class Context; // <pcl/dss/gpu/context.h> (pcl_dss_gpu, built with CUDA only)
} // namespace gpu

/** \brief Where and how an ORN runs. */
struct ORNRunOptions
{
  TSDFDevice device = TSDFDevice::CPU; ///< CPU (oneDNN or plain loops) or CUDA (TSDF and net on the GPU)
  DType storage = DType::Float16;      ///< activation storage on CUDA (the CPU always uses float32)
  int device_index = 0;                ///< CUDA device (when no context is given)
  /** \brief The GPU context the TSDF and the net share (CUDA); null: one is made on device_index. An RPN and an
   * ORN given the same context run on one stream. */
  std::shared_ptr<gpu::Context> context;
  int threads = 0;     ///< CPU threads of the TSDF and the backend (0: all cores)
  int max_batch = 500; ///< proposals a forward pass (the grids of all proposals are built in one TSDF call)
};

/** \brief One frame as the ORN sees it. */
struct ORNFrame
{
  const float* upright_xyz = nullptr; ///< organised upright cloud, 3 floats a pixel, NaN = missing
  const std::uint8_t* rgb = nullptr;  ///< 8-bit RGB, 3 bytes a pixel (needed by models with the 2D branch)
  CameraModel camera;                 ///< intrinsics, image size, Rtilt (cameraToUpright)
};

/** \brief The ORN's output for the proposals of one frame. */
struct ORNResult
{
  std::vector<float> scores;                   ///< per proposal, kNumOrnClasses logits (class-major: scores[20 i + c])
  std::vector<float> offsets;                  ///< per proposal, kNumOrnClasses x 6 normalised box offsets
  Detections detections;                       ///< post-processed: softmax, regression, size pruning, per-class NMS
  double tsdf_ms = 0, net_ms = 0, post_ms = 0; ///< wall time of the stages
};

/** \brief The PCL-free core of the Object Recognition Network (Song & Xiao 2016, section 4): each proposal's
 * TSDF (30^3 over the box padded by 1.25) through a 3D ConvNet, with a models with the 2D branch the ROI-pooled
 * features of the proposal's tight 2D box on a 2D ConvNet of the colour image, joint fc layers, 20 class scores
 * and per-class box offsets, then pcl_dss_common's postprocessDetections with the model's normalisation and size
 * statistics.
 *
 * A model is a folder (docs/orn.md): model.json (ORNModelConfig), spec.json and weights.safetensors. The grids of
 * all proposals are computed in one TSDF call; on CUDA they stay on the device and go device to device into the
 * net's input, batch by batch (ORNRunOptions::max_batch), on the context's stream. One object runs on one thread
 * at a time.
 *
 * \code
 * auto orn = pcl::dss::ObjectRecognitionNetwork::load ("models/orn_compact_synth");
 * pcl::dss::ORNResult r = orn->compute (frame, rpn_result.boxes);
 * \endcode
 */
class ObjectRecognitionNetwork
{
public:
  using Ptr = std::shared_ptr<ObjectRecognitionNetwork>;
  using ConstPtr = std::shared_ptr<const ObjectRecognitionNetwork>;

  /** \brief A net of \a spec (its inputs set from \a config) with weights initialised from \a seed.
   * \throws InvalidInput for a spec that lacks an input or a head, heads of the wrong size, a 2D branch that does
   * not match the config, bad options or a device that cannot be used. */
  ObjectRecognitionNetwork (const nlohmann::json& spec, const ORNModelConfig& config,
                            const ORNRunOptions& options = ORNRunOptions (), std::uint64_t seed = 1);
  ~ObjectRecognitionNetwork ();
  ObjectRecognitionNetwork (const ObjectRecognitionNetwork&) = delete;
  ObjectRecognitionNetwork&
  operator= (const ObjectRecognitionNetwork&)
      = delete;

  /** \brief Load a model folder. Throws IOError naming the file: a missing folder or file, a malformed model.json,
   * a spec that does not fit it, weights that do not fit the spec. */
  static Ptr
  load (const std::string& folder, const ORNRunOptions& options = ORNRunOptions ());

  /** \brief Write the model folder atomically (an existing folder is replaced). */
  void
  save (const std::string& folder) const;

  /** \brief Write the three files of a model folder into the existing folder \a folder (each file atomically). */
  static void
  writeModelFiles (const std::string& folder, const nlohmann::json& spec, const ORNModelConfig& config, const Net& net);

  const ORNModelConfig&
  config () const
  {
    return config_;
  }
  /** \brief Replace the normalisation and size statistics (the trainer sets them before saving). */
  void
  setConfig (const ORNModelConfig& config);
  /** \brief Post-processing options (box regression and size pruning switches for the paper's ablations). */
  void
  setPostprocessOptions (const DetectionPostprocessOptions& options)
  {
    post_ = options;
  }
  const DetectionPostprocessOptions&
  postprocessOptions () const
  {
    return post_;
  }
  /** \brief The inference spec (inputs of one proposal). */
  const nlohmann::json&
  spec () const
  {
    return spec_;
  }
  /** \brief The net. */
  Net&
  net ()
  {
    return *net_;
  }
  const ORNRunOptions&
  options () const
  {
    return options_;
  }

  /** \brief Scores, offsets and detections for \a proposals (upright frame) of \a frame. No proposals: an empty
   * result. Throws InvalidInput for a frame without points or a bad camera, a model with the 2D branch and a frame
   * without colour, and invalid proposals (naming the index). */
  ORNResult
  compute (const ORNFrame& frame, const OrientedBox3DVector& proposals);

private:
  void
  checkHeads () const;
  void
  setBatch (int batch);

  struct Impl;
  nlohmann::json spec_;
  ORNModelConfig config_;
  ORNRunOptions options_;
  DetectionPostprocessOptions post_;
  Net::Ptr net_;
  int batch_ = 1;
  std::unique_ptr<Impl> impl_;
};

} // namespace dss
} // namespace pcl
