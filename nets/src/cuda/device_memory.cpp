/*
 * pcl_dss: the device-memory hooks of Tensor (pcl/dss/nets/device_memory.h) on pcl_dss_gpu's counted allocator and
 * the backend's kernels. Tensor has no context: its copies, fills and conversions run on the legacy default stream
 * and finish before returning. A context's stream is created blocking, so it orders with them both ways.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda_ops.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/device.h>
#include <pcl/dss/gpu/memory.h>
#include <pcl/dss/nets/device_memory.h>

namespace pcl {
namespace dss {
namespace device {

namespace {

cuda::ElemType
elem (DType t)
{
  switch (t) {
  case DType::Float16:
    return cuda::ElemType::F16;
  case DType::BFloat16:
    return cuda::ElemType::BF16;
  default:
    return cuda::ElemType::F32;
  }
}

void
waitLegacy (const char* where)
{
  gpu::checkCuda (cudaStreamSynchronize (nullptr), where, "CUDA error");
}

} // namespace

bool
available () noexcept
{
  return gpu::deviceAvailable ();
}

void*
allocate (std::size_t bytes)
{
  if (!gpu::deviceAvailable ())
    DSS_THROW (InvalidInput, "pcl::dss::device::allocate", "CUDA tensor requested but no CUDA device is usable");
  return gpu::deviceMalloc (bytes, "a tensor");
}

void
free (void* ptr) noexcept
{
  gpu::deviceFree (ptr);
}

void
copyToDevice (void* dst, const void* src, std::size_t bytes)
{
  if (bytes > 0)
    gpu::checkCuda (cudaMemcpy (dst, src, bytes, cudaMemcpyHostToDevice), "pcl::dss::device::copyToDevice",
                    "host to device copy");
}

void
copyToHost (void* dst, const void* src, std::size_t bytes)
{
  if (bytes > 0)
    gpu::checkCuda (cudaMemcpy (dst, src, bytes, cudaMemcpyDeviceToHost), "pcl::dss::device::copyToHost",
                    "device to host copy");
}

void
copyDeviceToDevice (void* dst, const void* src, std::size_t bytes)
{
  cuda::copyDeviceToDevice (nullptr, dst, src, bytes);
  waitLegacy ("pcl::dss::device::copyDeviceToDevice");
}

void
fill (void* dst, DType t, std::size_t n, float value)
{
  cuda::fill (nullptr, elem (t), dst, static_cast<std::int64_t> (n), value);
  waitLegacy ("pcl::dss::device::fill");
}

void
convert (const void* src, DType st, void* dst, DType dt, std::size_t n)
{
  cuda::cast (nullptr, elem (st), src, elem (dt), dst, static_cast<std::int64_t> (n));
  waitLegacy ("pcl::dss::device::convert");
}

} // namespace device
} // namespace dss
} // namespace pcl
