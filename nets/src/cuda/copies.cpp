/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Device copies of the CUDA backend, each on the stream it is given.
 */
#include "cuda_ops.h"

#include <pcl/dss/gpu/device.h>

#include <string>

namespace pcl {
namespace dss {
namespace cuda {

namespace {

void
copy (cudaStream_t stream, void* dst, const void* src, std::size_t bytes, cudaMemcpyKind kind, const char* where)
{
  if (bytes == 0 || dst == src)
    return;
  gpu::checkCuda (cudaMemcpyAsync (dst, src, bytes, kind, stream), where,
                  ("copy of " + std::to_string (bytes) + " bytes").c_str ());
}

} // namespace

void
copyToDevice (cudaStream_t stream, void* dst, const void* src, std::size_t bytes)
{
  copy (stream, dst, src, bytes, cudaMemcpyHostToDevice, "pcl::dss::cuda::copyToDevice");
}

void
copyToHost (cudaStream_t stream, void* dst, const void* src, std::size_t bytes)
{
  copy (stream, dst, src, bytes, cudaMemcpyDeviceToHost, "pcl::dss::cuda::copyToHost");
}

void
copyDeviceToDevice (cudaStream_t stream, void* dst, const void* src, std::size_t bytes)
{
  copy (stream, dst, src, bytes, cudaMemcpyDeviceToDevice, "pcl::dss::cuda::copyDeviceToDevice");
}

void
copy2D (cudaStream_t stream, void* dst, std::size_t dst_pitch, const void* src, std::size_t src_pitch,
        std::size_t row_bytes, std::size_t rows)
{
  if (rows == 0 || row_bytes == 0)
    return;
  gpu::checkCuda (cudaMemcpy2DAsync (dst, dst_pitch, src, src_pitch, row_bytes, rows, cudaMemcpyDeviceToDevice, stream),
                  "pcl::dss::cuda::copy2D", "strided copy");
}

} // namespace cuda
} // namespace dss
} // namespace pcl
