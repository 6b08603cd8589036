/*
 * pcl_dss: what the CUDA backend's kernel families share: launch geometry, loads and stores of fp32 / fp16 / bf16
 * storage (fp32 arithmetic), the element-type dispatch, the host side of block reductions. Raw pointers only (no
 * PCL / Eigen / OpenCV headers). Included by kernels/*.cu only.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "cuda/cuda_ops.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/device.h>

#include <cuda_bf16.h>
#include <cuda_fp16.h>
#include <cuda_runtime_api.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

namespace pcl {
namespace dss {
namespace cuda {
namespace kernels {

constexpr int kThreads = 256;

inline unsigned
gridFor (std::int64_t n)
{
  const std::int64_t b = (n + kThreads - 1) / kThreads;
  return static_cast<unsigned> (std::min<std::int64_t> (std::max<std::int64_t> (b, 1), 1 << 20));
}

__device__ __forceinline__ float
ld (const float* p, std::int64_t i)
{
  return p[i];
}
__device__ __forceinline__ float
ld (const __half* p, std::int64_t i)
{
  return __half2float (p[i]);
}
__device__ __forceinline__ float
ld (const __nv_bfloat16* p, std::int64_t i)
{
  return __bfloat162float (p[i]);
}
__device__ __forceinline__ void
st (float* p, std::int64_t i, float v)
{
  p[i] = v;
}
__device__ __forceinline__ void
st (__half* p, std::int64_t i, float v)
{
  p[i] = __float2half_rn (v);
}
__device__ __forceinline__ void
st (__nv_bfloat16* p, std::int64_t i, float v)
{
  p[i] = __float2bfloat16_rn (v);
}

// Reads an optional auxiliary array (labels, weights, targets) of any element type.
__device__ __forceinline__ float
ldAux (int aux_t, const void* p, std::int64_t i, float fallback)
{
  if (!p)
    return fallback;
  switch (aux_t) {
  case 1:
    return ld (static_cast<const __half*> (p), i);
  case 2:
    return ld (static_cast<const __nv_bfloat16*> (p), i);
  default:
    return ld (static_cast<const float*> (p), i);
  }
}

#define DSS_GRID_LOOP(i, n)                                                                                            \
  for (std::int64_t i = blockIdx.x * static_cast<std::int64_t> (blockDim.x) + threadIdx.x; i < (n);                    \
       i += static_cast<std::int64_t> (blockDim.x) * gridDim.x)

// Calls f(T*) with the pointer type of the element type (a generic lambda instantiated three times).
template <typename F>
void
dispatch (ElemType t, F&& f)
{
  switch (t) {
  case ElemType::F32:
    f (static_cast<float*> (nullptr));
    break;
  case ElemType::F16:
    f (static_cast<__half*> (nullptr));
    break;
  case ElemType::BF16:
    f (static_cast<__nv_bfloat16*> (nullptr));
    break;
  }
}

template <typename T>
__global__ void
kAccumF32 (std::int64_t n, const float* x, float b, T* y)
{
  DSS_GRID_LOOP (i, n) st (y, i, b == 0.f ? x[i] : x[i] + b * ld (y, i));
}

inline unsigned
reduceBlocks (std::int64_t n)
{
  return static_cast<unsigned> (
      std::min<std::int64_t> (std::max<std::int64_t> ((n + kThreads - 1) / kThreads, 1), 1024));
}

inline std::vector<float>
fetch (cudaStream_t stream, const float* d, std::size_t count)
{
  // a copy into pageable memory returns when it is complete; the synchronisation makes that explicit
  std::vector<float> h (count);
  gpu::checkCuda (cudaMemcpyAsync (h.data (), d, count * sizeof (float), cudaMemcpyDeviceToHost, stream),
                  "pcl::dss::cuda::fetch", "copy of the partial sums");
  gpu::checkCuda (cudaStreamSynchronize (stream), "pcl::dss::cuda::fetch", "CUDA error in queued work");
  return h;
}

inline void
checkCount (std::int64_t n, const char* where)
{
  if (n < 0)
    DSS_THROW (InvalidInput, where, "negative element count");
}

} // namespace kernels
} // namespace cuda
} // namespace dss
} // namespace pcl
