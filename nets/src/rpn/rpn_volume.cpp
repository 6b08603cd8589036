/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "rpn_volume.h"

namespace pcl {
namespace dss {
namespace rpn_detail {

namespace {
const char* const kWhere = "pcl::dss::RegionProposalNetwork";
} // namespace

std::shared_ptr<gpu::Context>
VolumeBuilder::contextFor (const RPNRunOptions& run)
{
  return nets_detail::TSDFInputBuilder::contextFor (run.device, run.device_index, run.context, kWhere);
}

VolumeBuilder::VolumeBuilder (const RPNModelConfig& config, TSDFDevice device, int threads,
                              std::shared_ptr<gpu::Context> context)
    : config_ (config), builder_ (device, threads, std::move (context), kWhere)
{}

VolumeBuilder::~VolumeBuilder () = default;

bool
VolumeBuilder::cudaAvailable ()
{
  return nets_detail::TSDFInputBuilder::cudaAvailable ();
}

void
VolumeBuilder::buildHost (const float* upright_xyz, const CameraModel& camera, float room_yaw, TSDFVolume& out)
{
  builder_.computeHost (tsdfFrameFromUpright (upright_xyz, camera), rpnSceneGrids (config_, room_yaw),
                        config_.grid.dims, rpnTSDFOptions (config_, 0, false), out);
}

void
VolumeBuilder::buildInto (const float* upright_xyz, const CameraModel& camera, float room_yaw, Tensor& input, int image)
{
  const bool on_host = input.device () == Device::CPU;
  builder_.compute (tsdfFrameFromUpright (upright_xyz, camera), rpnSceneGrids (config_, room_yaw), config_.grid.dims,
                    rpnTSDFOptions (config_, 0, false), input.dtype () == DType::Float16, on_host);
  builder_.copyInto (0, 1, input, image);
}

void
VolumeBuilder::copyInto (const TSDFVolume& volume, Tensor& input, int image)
{
  nets_detail::TSDFInputBuilder::copyHostInto (volume, 0, 1, input, image, "pcl::dss::RegionProposalNetwork::compute");
}

} // namespace rpn_detail
} // namespace dss
} // namespace pcl
