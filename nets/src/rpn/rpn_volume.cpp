/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "rpn_volume.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/device_memory.h>
#ifdef DSS_RPN_WITH_CUDA
#include <pcl/dss/features/tsdf_cuda.h>
#endif

#include <cstring>
#include <vector>

namespace pcl {
namespace dss {
namespace rpn_detail {

namespace {

/** Element offset of slot \a image of \a input after checking that \a n values of \a channels x dims fit it. */
std::size_t
slotOffset (const Tensor& input, int image, std::size_t n, const char* where)
{
  const Shape& s = input.shape ();
  if (s.size () != 5 || image < 0 || image >= s[0] || static_cast<std::size_t> (s[1] * s[2] * s[3] * s[4]) != n)
    DSS_THROW (InvalidInput, where,
               "a volume of " + std::to_string (n) + " values does not fit image " + std::to_string (image)
                   + " of the input " + shapeToString (s));
  return static_cast<std::size_t> (image) * n;
}

} // namespace

#ifdef DSS_RPN_WITH_CUDA
struct VolumeBuilder::Cuda
{
  TSDFCudaContext ctx;
};
#else
struct VolumeBuilder::Cuda
{
};
#endif

VolumeBuilder::VolumeBuilder (const RPNModelConfig& config, TSDFDevice device, int threads)
    : config_ (config), device_ (device), threads_ (threads)
{
  if (device_ == TSDFDevice::CUDA) {
    if (!cudaAvailable ())
      DSS_THROW (InvalidInput, "pcl::dss::RegionProposalNetwork",
                 "device cuda requested, but this build has no CUDA TSDF or no GPU is usable");
    cuda_ = std::make_unique<Cuda> ();
  }
}

VolumeBuilder::~VolumeBuilder () = default;

bool
VolumeBuilder::cudaAvailable ()
{
#ifdef DSS_RPN_WITH_CUDA
  return TSDFCudaContext::deviceAvailable () && device::available ();
#else
  return false;
#endif
}

void
VolumeBuilder::buildHost (const float* upright_xyz, const CameraModel& camera, float room_yaw, TSDFVolume& out)
{
  computeTSDF (tsdfFrameFromUpright (upright_xyz, camera), rpnSceneGrids (config_, room_yaw), config_.grid.dims,
               rpnTSDFOptions (config_, threads_, false), out, workspace_);
}

void
VolumeBuilder::buildInto (const float* upright_xyz, const CameraModel& camera, float room_yaw, Tensor& input, int image)
{
  if (device_ == TSDFDevice::CPU || input.device () == Device::CPU) {
    buildHost (upright_xyz, camera, room_yaw, host_);
    copyInto (host_, input, image);
    return;
  }
#ifdef DSS_RPN_WITH_CUDA
  static const char* where = "pcl::dss::RegionProposalNetwork::compute";
  const bool half = input.dtype () == DType::Float16;
  const std::size_t n = static_cast<std::size_t> (numChannels (config_.encoding)) * config_.grid.numVoxels ();
  const std::size_t offset = slotOffset (input, image, n, where);
  cuda_->ctx.upload (tsdfFrameFromUpright (upright_xyz, camera));
  cuda_->ctx.run (rpnSceneGrids (config_, room_yaw), config_.grid.dims, rpnTSDFOptions (config_, threads_, half));
  const void* src = cuda_->ctx.deviceResult (); // waits for the TSDF; the copy below runs after it
  char* dst = static_cast<char*> (input.raw ()) + offset * dtypeSize (input.dtype ());
  if (half || input.dtype () == DType::Float32)
    device::copyDeviceToDevice (dst, src, n * dtypeSize (input.dtype ()));
  else
    device::convert (src, DType::Float32, dst, input.dtype (), n);
#else
  DSS_THROW (InvalidInput, "pcl::dss::RegionProposalNetwork::compute", "built without the CUDA TSDF");
#endif
}

void
VolumeBuilder::copyInto (const TSDFVolume& volume, Tensor& input, int image)
{
  static const char* where = "pcl::dss::RegionProposalNetwork::compute";
  if (volume.numGrids () < 1)
    DSS_THROW (InvalidInput, where, "the TSDF volume holds no grid");
  const std::size_t n = static_cast<std::size_t> (volume.channels) * volume.voxelsPerGrid ();
  const std::size_t offset = slotOffset (input, image, n, where);
  const DType src_type = volume.half ? DType::Float16 : DType::Float32;
  const void* src = volume.half ? static_cast<const void*> (volume.half_data.data ())
                                : static_cast<const void*> (volume.data.data ());
  char* dst = static_cast<char*> (input.raw ()) + offset * dtypeSize (input.dtype ());
  if (input.device () == Device::CPU) {
    convertHost (src, src_type, dst, input.dtype (), n);
    return;
  }
  if (src_type == input.dtype ()) {
    device::copyToDevice (dst, src, n * dtypeSize (src_type));
    return;
  }
  std::vector<std::uint8_t> tmp (n * dtypeSize (input.dtype ()));
  convertHost (src, src_type, tmp.data (), input.dtype (), n);
  device::copyToDevice (dst, tmp.data (), tmp.size ());
}

} // namespace rpn_detail
} // namespace dss
} // namespace pcl
