/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Host entry points of the CUDA TSDF kernels: raw pointers and POD structs only (no Eigen, PCL or OpenCV).
 */
#pragma once

#include "../tsdf_kernel.h"

#include <cstddef>
#include <cstdint>

struct CUstream_st; // cudaStream_t, declared as cuda_runtime_api.h does

namespace pcl {
namespace dss {
namespace detail {

/** \brief Device buffers of one TSDFCudaContext and the stream its work is queued on (opaque to the host code).
 * The caller makes the stream's device current around every call. */
struct TSDFCudaState;

/** \brief A state whose work goes to \a stream (the gpu::Context's; it must outlive the state). */
TSDFCudaState*
tsdfCudaCreate (CUstream_st* stream);

/** \brief Waits for the state's stream (not the device), then frees its buffers. */
void
tsdfCudaDestroy (TSDFCudaState* s) noexcept;

/** \brief Queue the copy of \a npix organised points (xyz) and optional colour (3 bytes each, may be null) to the
 * device; the host arrays may be reused when it returns (pageable copies are staged before they return). */
void
tsdfCudaUpload (TSDFCudaState* s, const float* points, const std::uint8_t* rgb, std::size_t npix);

/** \brief Queue the cell-grid build and the voxel kernel. \a grids: \a num_grids host structs (copied before the
 * call returns). */
void
tsdfCudaRun (TSDFCudaState* s, const TSDFCameraPOD& cam, const TSDFCellGridPOD& cells, std::size_t num_cells,
             const TSDFGridPOD* grids, std::size_t num_grids, const TSDFParamsPOD& prm, bool half);

/** \brief Queue the copy of the result (\a bytes, which must equal the result's size) to \a host; the caller waits
 * on the stream before reading it. */
void
tsdfCudaDownload (TSDFCudaState* s, void* host, std::size_t bytes);

/** \brief The device buffer of the last result and its size (\a bytes); does not wait. */
const void*
tsdfCudaResult (const TSDFCudaState* s, std::size_t& bytes);

} // namespace detail
} // namespace dss
} // namespace pcl
