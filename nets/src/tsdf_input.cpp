/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tsdf_input.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/device_memory.h>
#ifdef DSS_NETS_WITH_CUDA_TSDF
#include <pcl/dss/features/tsdf_cuda.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/device.h>

#include <cuda_runtime_api.h>
#endif

#include <cstring>
#include <vector>

namespace pcl {
namespace dss {
namespace nets_detail {

namespace {

/** Element offset of slot \a slot of \a input after checking that \a count grids of \a n values fit there. */
std::size_t
slotOffset (const Tensor& input, int slot, std::size_t count, std::size_t n, const char* where)
{
  const Shape& s = input.shape ();
  if (s.size () != 5 || slot < 0 || static_cast<std::int64_t> (slot + count) > s[0]
      || static_cast<std::size_t> (s[1] * s[2] * s[3] * s[4]) != n)
    DSS_THROW (InvalidInput, where,
               std::to_string (count) + " volumes of " + std::to_string (n) + " values do not fit slot "
                   + std::to_string (slot) + " of the input " + shapeToString (s));
  return static_cast<std::size_t> (slot) * n;
}

void
requireCuda (const char* where)
{
  if (!TSDFInputBuilder::cudaAvailable ())
    DSS_THROW (InvalidInput, where, "device cuda requested, but this build has no CUDA TSDF or no GPU is usable");
}

} // namespace

#ifdef DSS_NETS_WITH_CUDA_TSDF
struct TSDFInputBuilder::Cuda
{
  explicit Cuda (std::shared_ptr<gpu::Context> c) : ctx (std::move (c)) {}
  TSDFCudaContext ctx;
};
#else
struct TSDFInputBuilder::Cuda
{
};
#endif

std::shared_ptr<gpu::Context>
TSDFInputBuilder::contextFor (TSDFDevice device, int device_index, std::shared_ptr<gpu::Context> given,
                              const char* where)
{
  if (device != TSDFDevice::CUDA)
    return nullptr;
  requireCuda (where);
#ifdef DSS_NETS_WITH_CUDA_TSDF
  if (given)
    return given;
  gpu::ContextOptions o;
  o.device = device_index;
  return gpu::Context::create (o);
#else
  (void)device_index;
  (void)given;
  return nullptr;
#endif
}

TSDFInputBuilder::TSDFInputBuilder (TSDFDevice device, int threads, std::shared_ptr<gpu::Context> context,
                                    const char* where)
    : device_ (device), threads_ (threads), where_ (where)
{
  if (device_ == TSDFDevice::CUDA) {
    requireCuda (where_);
    if (!context)
      DSS_THROW (InvalidInput, where_, "a CUDA volume builder needs the net's GPU context");
#ifdef DSS_NETS_WITH_CUDA_TSDF
    cuda_ = std::make_unique<Cuda> (std::move (context));
#endif
  }
}

TSDFInputBuilder::~TSDFInputBuilder () = default;

bool
TSDFInputBuilder::cudaAvailable ()
{
#ifdef DSS_NETS_WITH_CUDA_TSDF
  return TSDFCudaContext::deviceAvailable () && device::available ();
#else
  return false;
#endif
}

void
TSDFInputBuilder::compute (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                           TSDFOptions opt, bool half, bool on_host)
{
  opt.threads = threads_;
  last_grids_ = grids.size ();
  last_grid_values_ = static_cast<std::size_t> (numChannels (opt.encoding)) * dims.prod ();
  last_on_host_ = on_host || device_ == TSDFDevice::CPU;
  if (last_on_host_) {
    last_half_ = false;
    computeHost (frame, grids, dims, opt, host_);
    return;
  }
#ifdef DSS_NETS_WITH_CUDA_TSDF
  opt.half = half;
  last_half_ = half;
  cuda_->ctx.upload (frame);
  cuda_->ctx.run (grids, dims, opt);
#else
  (void)half;
  DSS_THROW (InvalidInput, where_, "built without the CUDA TSDF");
#endif
}

void
TSDFInputBuilder::computeHost (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                               TSDFOptions opt, TSDFVolume& out)
{
  opt.threads = threads_;
  opt.half = false;
  computeTSDF (frame, grids, dims, opt, out, workspace_);
}

void
TSDFInputBuilder::copyInto (std::size_t first, std::size_t count, Tensor& input, int slot)
{
  if (first + count > last_grids_)
    DSS_THROW (InvalidInput, where_,
               "grids " + std::to_string (first) + ".." + std::to_string (first + count) + " of a result of "
                   + std::to_string (last_grids_));
  if (last_on_host_) {
    copyHostInto (host_, first, count, input, slot, where_);
    return;
  }
#ifdef DSS_NETS_WITH_CUDA_TSDF
  const std::size_t n = last_grid_values_;
  const std::size_t offset = slotOffset (input, slot, count, n, where_);
  const DType src_type = last_half_ ? DType::Float16 : DType::Float32;
  // the TSDF, this copy and the net all run on the one stream of the shared context: no host wait in between
  const char* src = static_cast<const char*> (cuda_->ctx.deviceResultAsync ()) + first * n * dtypeSize (src_type);
  char* dst = static_cast<char*> (input.raw ()) + offset * dtypeSize (input.dtype ());
  if (src_type == input.dtype ()) {
    gpu::checkCuda (cudaMemcpyAsync (dst, src, count * n * dtypeSize (src_type), cudaMemcpyDeviceToDevice,
                                     cuda_->ctx.context ()->stream ()),
                    where_, "TSDF to the net's input");
  } else { // Tensor's conversion runs on the legacy stream, which waits for the context's stream
    device::convert (src, src_type, dst, input.dtype (), count * n);
  }
#else
  DSS_THROW (InvalidInput, where_, "built without the CUDA TSDF");
#endif
}

void
TSDFInputBuilder::copyHostInto (const TSDFVolume& volume, std::size_t first, std::size_t count, Tensor& input, int slot,
                                const char* where)
{
  if (first + count > volume.numGrids () || count == 0)
    DSS_THROW (InvalidInput, where,
               "the TSDF volume holds " + std::to_string (volume.numGrids ()) + " grids, grids "
                   + std::to_string (first) + ".." + std::to_string (first + count) + " asked for");
  const std::size_t n = static_cast<std::size_t> (volume.channels) * volume.voxelsPerGrid ();
  const std::size_t offset = slotOffset (input, slot, count, n, where);
  const DType src_type = volume.half ? DType::Float16 : DType::Float32;
  const void* src = volume.half ? static_cast<const void*> (volume.half_data.data () + first * n)
                                : static_cast<const void*> (volume.data.data () + first * n);
  char* dst = static_cast<char*> (input.raw ()) + offset * dtypeSize (input.dtype ());
  const std::size_t values = count * n;
  if (input.device () == Device::CPU) {
    convertHost (src, src_type, dst, input.dtype (), values);
    return;
  }
  if (src_type == input.dtype ()) {
    device::copyToDevice (dst, src, values * dtypeSize (src_type));
    return;
  }
  std::vector<std::uint8_t> tmp (values * dtypeSize (input.dtype ()));
  convertHost (src, src_type, tmp.data (), input.dtype (), values);
  device::copyToDevice (dst, tmp.data (), tmp.size ());
}

void
copyToBlob (const std::vector<float>& v, Tensor& t, std::vector<std::uint8_t>& scratch, const char* where)
{
  if (static_cast<std::size_t> (t.numel ()) != v.size ())
    DSS_THROW (InvalidInput, where, "batch array does not match blob " + t.toString ());
  if (t.device () == Device::CPU) {
    convertHost (v.data (), DType::Float32, t.raw (), t.dtype (), v.size ());
    return;
  }
  const void* src = v.data ();
  if (t.dtype () != DType::Float32) {
    scratch.resize (v.size () * dtypeSize (t.dtype ()));
    convertHost (v.data (), DType::Float32, scratch.data (), t.dtype (), v.size ());
    src = scratch.data ();
  }
  device::copyToDevice (t.raw (), src, v.size () * dtypeSize (t.dtype ()));
}

} // namespace nets_detail
} // namespace dss
} // namespace pcl
