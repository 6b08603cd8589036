/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_nets: filling a net's input blobs, shared by the RPN (one scene grid a frame) and the ORN (one
// 30^3 grid a proposal): TSDF volumes computed on the CPU or on CUDA and written into the image slots of a blob,
// and host arrays copied into blobs.

#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/nets/tensor.h>

#include <cstddef>
#include <memory>
#include <vector>

namespace pcl {
namespace dss {

namespace gpu {
class Context; // <pcl/dss/gpu/context.h>
} // namespace gpu

namespace nets_detail {

/** Computes the TSDF of a batch of grids on the CPU (a kept TSDFWorkspace) or on CUDA (a kept TSDFCudaContext on
 * the net's GPU context) and copies grids of the last result into slots of an input blob [B, C, X, Y, Z]. On CUDA
 * the result stays on the device and goes device to device into the blob on the context's stream (converted on
 * the device when the TSDF's float / half does not match the blob); nothing returns to the host. */
class TSDFInputBuilder
{
public:
  /** \a context: the GPU context of the net the volumes feed (CUDA; required there). \a where names the caller in
   * errors. Throws InvalidInput when CUDA is asked for and cannot be used. */
  TSDFInputBuilder (TSDFDevice device, int threads, std::shared_ptr<gpu::Context> context, const char* where);
  ~TSDFInputBuilder ();

  /** The GPU context for \a device (CUDA): \a given, else a new one on \a device_index; null on the CPU. Throws
   * InvalidInput naming \a where when CUDA is asked for and this build has no CUDA TSDF or no usable GPU. */
  static std::shared_ptr<gpu::Context>
  contextFor (TSDFDevice device, int device_index, std::shared_ptr<gpu::Context> given, const char* where);

  /** True when this build has the CUDA TSDF and a device is usable. */
  static bool
  cudaAvailable ();

  /** Compute the TSDF of \a grids for \a frame: into the host result (CPU, or \a on_host) or on the device, in
   * half precision there when \a half. All grids in one call. */
  void
  compute (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, TSDFOptions opt, bool half,
           bool on_host);

  /** The TSDF of \a grids computed on the CPU into \a out (float storage, the kept workspace). */
  void
  computeHost (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, TSDFOptions opt,
               TSDFVolume& out);

  /** The last result computed on the host. */
  const TSDFVolume&
  hostResult () const
  {
    return host_;
  }

  /** Copy grids [first, first + count) of the last result into slots [slot, slot + count) of \a input. */
  void
  copyInto (std::size_t first, std::size_t count, Tensor& input, int slot);

  /** Copy grids [first, first + count) of a host volume into slots [slot, slot + count) of \a input (host or CUDA
   * tensor); throws InvalidInput naming \a where when they do not fit. */
  static void
  copyHostInto (const TSDFVolume& volume, std::size_t first, std::size_t count, Tensor& input, int slot,
                const char* where);

private:
  TSDFDevice device_;
  int threads_;
  const char* where_;
  bool last_on_host_ = true;
  bool last_half_ = false;
  std::size_t last_grid_values_ = 0;
  std::size_t last_grids_ = 0;
  TSDFWorkspace workspace_;
  TSDFVolume host_;
  struct Cuda;
  std::unique_ptr<Cuda> cuda_;
};

/** Copy a host array into an input blob of the same element count, converted on the host (into \a scratch) when
 * the blob is not float32: one conversion pass and one upload, whatever the blob's type and device. Throws
 * InvalidInput naming \a where when the sizes differ. */
void
copyToBlob (const std::vector<float>& v, Tensor& t, std::vector<std::uint8_t>& scratch, const char* where);

} // namespace nets_detail
} // namespace dss
} // namespace pcl
