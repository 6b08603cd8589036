/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Context: one stream, lazily created cuDNN / cuBLASLt handles, scratch slots and per-library state.
 */
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/device.h>
#include <pcl/dss/gpu/memory.h>

#include <cublasLt.h>
#include <cuda_runtime_api.h>
#include <cudnn.h>

#include <mutex>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace gpu {

namespace {

const char* const kWhere = "pcl::dss::gpu::Context";

void
checkCudnn (cudnnStatus_t s, const char* what)
{
  if (s != CUDNN_STATUS_SUCCESS)
    throw CudaError (std::string ("[") + kWhere + "] " + what + ": " + cudnnGetErrorString (s), static_cast<int> (s));
}

void
checkCublas (cublasStatus_t s, const char* what)
{
  if (s != CUBLAS_STATUS_SUCCESS)
    throw CudaError (std::string ("[") + kWhere + "] " + what + ": cuBLAS status "
                         + std::to_string (static_cast<int> (s)),
                     static_cast<int> (s));
}

/** One cuBLASLt handle per device for the whole process: cublasLtCreate hands every caller the same handle anyway
 * (seen with CUDA 13), so a context that destroyed "its" handle would pull it from under the others. The handle holds
 * no stream (cuBLASLt takes it per call) and lives until the process ends. */
cublasLtContext*
processCublasLt (int device)
{
  static std::mutex mutex;
  static std::vector<cublasLtHandle_t> handles;
  std::lock_guard<std::mutex> lock (mutex);
  if (device >= static_cast<int> (handles.size ()))
    handles.resize (device + 1, nullptr);
  if (!handles[device]) {
    cublasLtHandle_t h = nullptr;
    checkCublas (cublasLtCreate (&h), "cublasLtCreate");
    handles[device] = h;
  }
  return handles[device];
}

} // namespace

Context::DeviceGuard::DeviceGuard (int device) : device_ (device)
{
  checkCuda (cudaGetDevice (&previous_), kWhere, "cudaGetDevice");
  if (previous_ != device_)
    checkCuda (cudaSetDevice (device_), kWhere, "cudaSetDevice");
}

Context::DeviceGuard::~DeviceGuard ()
{
  if (previous_ >= 0 && previous_ != device_ && cudaSetDevice (previous_) != cudaSuccess)
    (void)cudaGetLastError ();
}

Context::Ptr
Context::create (const ContextOptions& opt)
{
  const int n = deviceCount ();
  if (opt.device < 0 || opt.device >= n)
    DSS_THROW (InvalidInput, kWhere,
               "no CUDA device " + std::to_string (opt.device) + " (" + std::to_string (n) + " usable devices)");
  return Ptr (new Context (opt));
}

Context::Context (const ContextOptions& opt) : options_ (opt)
{
  DeviceGuard guard (options_.device);
  checkCuda (cudaStreamCreate (&stream_), kWhere, "cudaStreamCreate");
  const cudaError_t e = cudaEventCreateWithFlags (&event_, cudaEventDisableTiming);
  if (e != cudaSuccess) {
    (void)cudaStreamDestroy (stream_);
    checkCuda (e, kWhere, "cudaEventCreate");
  }
}

Context::~Context ()
{
  try {
    DeviceGuard guard (options_.device);
    if (cudaStreamSynchronize (stream_) != cudaSuccess)
      (void)cudaGetLastError ();
    states_.clear (); // library state (plans) before the handles it was made with
    for (int i = 0; i < kWorkspaceSlots; ++i)
      deviceFree (workspace_[i]);
    if (cudnn_)
      cudnnDestroy (cudnn_);
    cudaEventDestroy (event_);
    cudaStreamDestroy (stream_);
  } catch (...) { // the runtime may be shutting down at process exit
  }
}

cudnnContext*
Context::cudnn ()
{
  if (!cudnn_) {
    DeviceGuard guard (options_.device);
    cudnnHandle_t h = nullptr;
    checkCudnn (cudnnCreate (&h), "cudnnCreate");
    const cudnnStatus_t s = cudnnSetStream (h, stream_);
    if (s != CUDNN_STATUS_SUCCESS) {
      cudnnDestroy (h);
      checkCudnn (s, "cudnnSetStream");
    }
    cudnn_ = h;
  }
  return cudnn_;
}

cublasLtContext*
Context::cublasLt ()
{
  if (!cublaslt_) {
    DeviceGuard guard (options_.device);
    cublaslt_ = processCublasLt (options_.device);
  }
  return cublaslt_;
}

void*
Context::workspace (std::size_t bytes, int slot)
{
  if (slot < 0 || slot >= kWorkspaceSlots)
    DSS_THROW (InvalidInput, kWhere,
               "workspace slot " + std::to_string (slot) + " out of 0.." + std::to_string (kWorkspaceSlots - 1));
  if (bytes == 0)
    return workspace_[slot];
  if (bytes > workspace_bytes_[slot]) {
    DeviceGuard guard (options_.device);
    synchronize ("pcl::dss::gpu::Context::workspace"); // queued work may still read the old buffer
    deviceFree (workspace_[slot]);
    workspace_[slot] = nullptr;
    workspace_bytes_[slot] = 0;
    workspace_[slot] = deviceMalloc (bytes, "a context workspace");
    workspace_bytes_[slot] = bytes;
  }
  return workspace_[slot];
}

std::size_t
Context::workspaceBytes () const
{
  std::size_t b = 0;
  for (std::size_t s : workspace_bytes_)
    b += s;
  return b;
}

void
Context::releaseWorkspaces ()
{
  DeviceGuard guard (options_.device);
  synchronize ("pcl::dss::gpu::Context::releaseWorkspaces");
  for (int i = 0; i < kWorkspaceSlots; ++i) {
    deviceFree (workspace_[i]);
    workspace_[i] = nullptr;
    workspace_bytes_[i] = 0;
  }
}

void
Context::synchronize (const char* where) const
{
  checkCuda (cudaStreamSynchronize (stream_), where, "CUDA error in queued work");
}

void
Context::waitFor (const Context& other)
{
  if (&other == this)
    return;
  checkCuda (cudaEventRecord (event_, other.stream_), kWhere, "cudaEventRecord");
  checkCuda (cudaStreamWaitEvent (stream_, event_, 0), kWhere, "cudaStreamWaitEvent");
}

} // namespace gpu
} // namespace dss
} // namespace pcl
