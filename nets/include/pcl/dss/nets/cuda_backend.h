/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/backend.h>

namespace pcl {
namespace dss {

/** \brief The CUDA backend (cuDNN graph API for convolutions, cuBLAS(Lt) for fc layers) with activations stored
 *  as \a storage (Float32, Float16 or BFloat16; fp32 accumulation), on CUDA device \a device_index. Implemented in
 *  nets/src/cuda/; without CUDA (or without a usable device) it throws InvalidInput. */
Backend::Ptr
makeCUDABackend (DType storage = DType::Float16, int device_index = 0);

/** \brief True when the library was built with the CUDA backend (a device may still be missing at run time). */
bool
cudaBackendBuilt ();

} // namespace dss
} // namespace pcl
