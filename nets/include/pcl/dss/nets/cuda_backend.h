/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/backend.h>

#include <cstddef>

namespace pcl {
namespace dss {

/** \brief The CUDA backend (cuDNN graph API for convolutions, cuBLAS(Lt) for fc layers) with activations
 * stored as \a storage (Float32, Float16 or BFloat16; fp32 accumulation), on CUDA device \a device_index.
 * Implemented in nets/src/cuda/; without CUDA (or without a usable device) it throws InvalidInput. */
Backend::Ptr
makeCUDABackend (DType storage = DType::Float16, int device_index = 0);

/** \brief True when the library was built with the CUDA backend (a device may still be missing at run time).
 */
bool
cudaBackendBuilt ();

/** \brief GPU memory held by pcl_dss_nets' device allocator (CUDA tensors and the backend's scratch buffers;
 * not cuDNN's / cuBLAS's own handles). */
struct CudaMemoryStats
{
  /** \brief Bytes allocated now. */
  std::size_t in_use = 0;
  /** \brief High-water mark of in_use since the start or the last resetCudaPeakMemory(). */
  std::size_t peak = 0;
};

/** \brief The allocator's counters (zeros without CUDA). */
CudaMemoryStats
cudaMemoryStats ();

/** \brief Restart the high-water mark at the current use (no-op without CUDA). */
void
resetCudaPeakMemory ();

/** \brief Free the backend's shared scratch buffers (they grow again on demand; no-op without CUDA). */
void
releaseCudaWorkspaces ();

} // namespace dss
} // namespace pcl
