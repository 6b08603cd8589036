/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/backend.h>

#include <memory>

namespace pcl {
namespace dss {

namespace gpu {
class Context; // <pcl/dss/gpu/context.h> (pcl_dss_gpu, built with CUDA only)
} // namespace gpu

/** \brief The CUDA backend (cuDNN graph API for convolutions, cuBLASLt for fc layers) with activations stored as
 * \a storage (Float32, Float16 or BFloat16; fp32 accumulation), running on \a ctx: every kernel, copy and library
 * call of its layers takes the context's stream, cuDNN / cuBLASLt handles, workspaces and plan cache, and the
 * convolutions are planned by ctx->options().conv. Null: a context of its own on device 0 with ContextOptions().
 * Two backends on one context share its plans and scratch (one thread at a time); two threads use two contexts.
 * The context's device becomes the calling thread's current device (tensors allocate there).
 * Implemented in nets/src/cuda/; without CUDA (or without a usable device) it throws InvalidInput. */
Backend::Ptr
makeCUDABackend (DType storage = DType::Float16, std::shared_ptr<gpu::Context> ctx = nullptr);

/** \brief The context a backend from makeCUDABackend runs on (nullptr for any other backend). */
std::shared_ptr<gpu::Context>
cudaBackendContext (const Backend& backend);

/** \brief True when the library was built with the CUDA backend (a device may still be missing at run time).
 */
bool
cudaBackendBuilt ();

} // namespace dss
} // namespace pcl
