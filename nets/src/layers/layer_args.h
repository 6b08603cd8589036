/*
 * pcl_dss: the arguments each backend hands the layer factories of the registry, declared for the layer headers
 * (cpu/cpu_common.h and cuda/cuda_layer.h define them; not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

namespace pcl {
namespace dss {
namespace cpu {
struct LayerArgs; ///< the CPU backend's oneDNN context and scratch
} // namespace cpu
namespace cuda {
struct LayerArgs; ///< the CUDA backend's storage dtype and gpu::Context
} // namespace cuda
} // namespace dss
} // namespace pcl
