/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_nets' RPN: the scene TSDF written straight into a net's input blob, shared by the
// RegionProposalNetwork core and RPNTrainer.

#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/nets/rpn/rpn_model.h>
#include <pcl/dss/nets/tensor.h>

#include <memory>

namespace pcl {
namespace dss {
namespace rpn_detail {

/** Builds room-aligned scene TSDFs on the CPU (a kept TSDFWorkspace) or on CUDA (a kept TSDFCudaContext) and puts
 * them into image slot b of an input blob [B, C, X, Y, Z]. On CUDA the result goes device to device into the blob
 * (converted to its dtype on the device when the TSDF's float / half does not match); nothing returns to the host. */
class VolumeBuilder
{
public:
  VolumeBuilder (const RPNModelConfig& config, TSDFDevice device, int threads);
  ~VolumeBuilder ();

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
  TSDFDevice device_;
  int threads_;
  TSDFWorkspace workspace_;
  TSDFVolume host_;
  struct Cuda;
  std::unique_ptr<Cuda> cuda_;
};

} // namespace rpn_detail
} // namespace dss
} // namespace pcl
