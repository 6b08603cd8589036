/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/gpu/context.h>

#include <memory>

namespace pcl {
namespace dss {

/** \brief The CUDA TSDF: the same function as computeTSDF (bit-for-bit in float and in half), with the cell grid
 * built on the GPU (counting sort of the points by cell: atomic counts, cub scan, scatter; a summed-area table of
 * the counts lets empty search boxes return at once) and one thread per voxel, z fastest (coalesced).
 *
 * Keeps its device buffers between calls: upload a frame once, then run any number of grid batches. All work is
 * queued on the stream of its gpu::Context (\ref context), in order; \ref run returns without waiting, and the host
 * waits on that stream only (\ref download, \ref synchronize, \ref deviceResult, a buffer that grows, destruction).
 * A context is used by one thread at a time; two threads use two contexts (on one device or two). Throws
 * pcl::dss::Exception (gpu::CudaError) on a CUDA error and InvalidInput on bad input (see validateTSDFInput).
 */
class TSDFCudaContext
{
public:
  using Ptr = std::shared_ptr<TSDFCudaContext>;
  using ConstPtr = std::shared_ptr<const TSDFCudaContext>;

  /** \brief A TSDF context whose work goes to \a context's stream (on its device); null: a context of its own on
   * device 0. \throw InvalidInput when there is no CUDA device. */
  explicit TSDFCudaContext (gpu::Context::Ptr context = nullptr);
  ~TSDFCudaContext ();
  TSDFCudaContext (const TSDFCudaContext&) = delete;
  TSDFCudaContext&
  operator= (const TSDFCudaContext&)
      = delete;

  /** \brief True if a CUDA device can be used (false on machines without a GPU or driver). */
  static bool
  deviceAvailable ();

  /** \brief The GPU context the work is queued on (shared with the caller that gave it). */
  const gpu::Context::Ptr&
  context () const;

  /** \brief Copy the frame's points (and colour) to the device (queued; the host arrays may be reused when it
   * returns). The frame is remembered for \ref run (its camera and transform; the host arrays are not read again). */
  void
  upload (const TSDFFrame& frame);

  /** \brief Queue the TSDF of \a grids for the uploaded frame (cell grid build + voxel kernel); the result stays
   * on the device until \ref download. */
  void
  run (const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt);

  /** \brief Wait for the queued work and copy the last result into \a out (metadata included). */
  void
  download (TSDFVolume& out);

  /** \brief Wait for the queued work (the context's stream). */
  void
  synchronize ();

  /** \brief The last result in device memory, laid out as \ref download gives it (grid, channel, i, j, k; k
   * fastest; float, or IEEE half with TSDFOptions::half), without waiting: valid in stream order, i.e. for work
   * queued afterwards on the stream of \ref context (a kernel, cudaMemcpyAsync; another gpu::Context first calls
   * waitFor on this one). For consumers on the GPU (the nets): no host round trip, and a device-to-device copy
   * instead of the download. Valid until the next \ref run or the context's destruction; throws InvalidInput when
   * nothing was computed. */
  const void*
  deviceResultAsync () const;

  /** \brief \ref deviceResultAsync after waiting for the queued work: for users of the pointer outside the
   * context's stream (another stream, the legacy default stream, a host-side copy). */
  const void*
  deviceResult ();

  /** \brief Bytes of \ref deviceResult (0 when nothing was computed). */
  std::size_t
  resultBytes () const;

  /** \brief upload + run + download. */
  void
  compute (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt,
           TSDFVolume& out);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/** \brief One-shot CUDA TSDF (creates a TSDFCudaContext and its gpu::Context). */
void
computeTSDFCuda (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                 const TSDFOptions& opt, TSDFVolume& out);

/** \brief CUDA TSDF with the context kept in \a workspace (TSDFWorkspace::deviceContext, a TSDFCudaContext created
 * on the first call with a gpu::Context of its own): a loop over frames allocates device memory only when a frame or
 * result grows. */
void
computeTSDFCuda (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                 const TSDFOptions& opt, TSDFVolume& out, TSDFWorkspace& workspace);

} // namespace dss
} // namespace pcl
