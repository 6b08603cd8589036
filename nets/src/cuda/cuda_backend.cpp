/*
 * pcl_dss: the CUDA backend: layers from the registry, on one gpu::Context.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/registry.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/device.h>
#include <pcl/dss/nets/cuda_backend.h>

#include <cuda_runtime_api.h>

#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CUDABackend : public Backend
{
public:
  CUDABackend (DType storage, gpu::Context::Ptr ctx) : storage_ (storage), ctx_ (std::move (ctx)) {}
  Device
  device () const override
  {
    return Device::CUDA;
  }
  DType
  storage () const override
  {
    return storage_;
  }
  std::string
  name () const override
  {
    return std::string ("cuda-cudnn (") + toString (storage_) + ", device " + std::to_string (ctx_->device ()) + ")";
  }
  std::vector<std::string>
  layerTypes () const override
  {
    return layers::LayerRegistry::instance ().types (Device::CUDA);
  }
  Layer::Ptr
  createLayer (const LayerSpec& s) override
  {
    return layers::LayerRegistry::instance ().createCuda (s, LayerArgs{storage_, ctx_});
  }
  void
  synchronize () override
  {
    ctx_->synchronize ("pcl::dss::CUDABackend::synchronize");
  }
  std::size_t
  workspaceBytes () const override
  {
    return ctx_->workspaceBytes ();
  }
  gpu::Context::Ptr
  context () const
  {
    return ctx_;
  }

private:
  DType storage_;
  gpu::Context::Ptr ctx_;
};

} // namespace
} // namespace cuda

Backend::Ptr
makeCUDABackend (DType storage, gpu::Context::Ptr ctx)
{
  const char* fn = "pcl::dss::makeCUDABackend";
  if (!ctx) {
    if (!gpu::deviceAvailable ())
      DSS_THROW (InvalidInput, fn, "no CUDA device is usable");
    ctx = gpu::Context::create ();
  }
  // Tensors allocate on the current device: make it the context's
  gpu::checkCuda (cudaSetDevice (ctx->device ()), fn, "cudaSetDevice");
  return std::make_shared<cuda::CUDABackend> (storage, std::move (ctx));
}

gpu::Context::Ptr
cudaBackendContext (const Backend& backend)
{
  const auto* b = dynamic_cast<const cuda::CUDABackend*> (&backend);
  return b ? b->context () : nullptr;
}

bool
cudaBackendBuilt ()
{
  return true;
}

} // namespace dss
} // namespace pcl
