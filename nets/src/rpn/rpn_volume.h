/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_nets' RPN: the scene TSDF written straight into a net's input blob, shared by the
// RegionProposalNetwork core and RPNTrainer.

#include "tsdf_input.h"

#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/nets/rpn/rpn_model.h>
#include <pcl/dss/nets/tensor.h>

#include <memory>

namespace pcl {
namespace dss {
namespace rpn_detail {

/** Builds room-aligned scene TSDFs on the CPU or on CUDA and puts them into image slot b of an input blob
 * [B, C, X, Y, Z] (nets_detail::TSDFInputBuilder with the grid of the model: on CUDA the result goes device to
 * device into the blob; nothing returns to the host). */
class VolumeBuilder
{
public:
  /** \a context: the GPU context of the net the volumes feed (CUDA; required there): the TSDF runs on its stream. */
  VolumeBuilder (const RPNModelConfig& config, TSDFDevice device, int threads,
                 std::shared_ptr<gpu::Context> context = nullptr);
  ~VolumeBuilder ();

  /** The GPU context for \a run (CUDA): run.context, else a new one on run.device_index; null on the CPU. Throws
   * InvalidInput when CUDA is asked for and this build has no CUDA TSDF or no usable GPU. */
  static std::shared_ptr<gpu::Context>
  contextFor (const RPNRunOptions& run);

  /** True when this build has the CUDA TSDF and a device is usable. */
  static bool
  cudaAvailable ();

  /** The TSDF of an organised upright cloud into slot \a image of \a input (host or CUDA tensor). */
  void
  buildInto (const float* upright_xyz, const CameraModel& camera, float room_yaw, Tensor& input, int image);

  /** A TSDF volume computed on the CPU (the data workers' path when training on the CPU). */
  void
  buildHost (const float* upright_xyz, const CameraModel& camera, float room_yaw, TSDFVolume& out);

  /** Copy grid 0 of a host volume into slot \a image of \a input; throws InvalidInput when it does not fit. */
  static void
  copyInto (const TSDFVolume& volume, Tensor& input, int image);

private:
  RPNModelConfig config_;
  nets_detail::TSDFInputBuilder builder_;
};

} // namespace rpn_detail
} // namespace dss
} // namespace pcl
