/*
 * pcl_dss: the device-memory hooks of Tensor (pcl/dss/nets/device_memory.h) on top of the CUDA backend's counted
 * allocator and kernels.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda_ops.h"

#include <pcl/dss/common/error.h>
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
} // namespace

bool
available () noexcept
{
  return cuda::deviceAvailable ();
}

void*
allocate (std::size_t bytes)
{
  if (!cuda::deviceAvailable ())
    DSS_THROW (InvalidInput, "pcl::dss::device::allocate", "CUDA tensor requested but no CUDA device is usable");
  return cuda::deviceMalloc (bytes);
}

void
free (void* ptr) noexcept
{
  cuda::deviceFree (ptr);
}

void
copyToDevice (void* dst, const void* src, std::size_t bytes)
{
  cuda::copyToDevice (dst, src, bytes);
}

void
copyToHost (void* dst, const void* src, std::size_t bytes)
{
  cuda::copyToHost (dst, src, bytes);
}

void
copyDeviceToDevice (void* dst, const void* src, std::size_t bytes)
{
  cuda::copyDeviceToDevice (dst, src, bytes);
  cuda::synchronize ("pcl::dss::device::copyDeviceToDevice");
}

void
fill (void* dst, DType t, std::size_t n, float value)
{
  cuda::fill (elem (t), dst, static_cast<std::int64_t> (n), value);
  cuda::synchronize ("pcl::dss::device::fill");
}

void
convert (const void* src, DType st, void* dst, DType dt, std::size_t n)
{
  cuda::cast (elem (st), src, elem (dt), dst, static_cast<std::int64_t> (n));
  cuda::synchronize ("pcl::dss::device::convert");
}

} // namespace device
} // namespace dss
} // namespace pcl
