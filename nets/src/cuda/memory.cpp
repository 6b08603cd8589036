/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Device memory of the CUDA backend: a counting cudaMalloc/cudaFree pair (current and peak bytes), copies and
 * the shared scratch buffers.
 */
#include "cuda_ops.h"

#include <pcl/dss/common/error.h>

#include <cuda_runtime_api.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <mutex>
#include <string>
#include <unordered_map>

namespace pcl {
namespace dss {
namespace cuda {

namespace {

std::mutex g_mutex;
std::unordered_map<void*, std::size_t> g_sizes;
std::size_t g_in_use = 0;
std::size_t g_peak = 0;

constexpr int kSlots = 6;

struct Scratch
{
  std::array<void*, kSlots> ptr{};
  std::array<std::size_t, kSlots> size{};
  ~Scratch ()
  {
    // at process exit the runtime may already be gone; ignore errors
    for (void* p : ptr)
      if (p)
        (void)cudaFree (p);
  }
};
Scratch&
scratch ()
{
  static Scratch s;
  return s;
}

[[noreturn]] void
fail (const char* where, cudaError_t e, const std::string& what)
{
  (void)cudaGetLastError ();
  DSS_THROW (Exception, where, what + ": " + cudaGetErrorName (e) + " (" + cudaGetErrorString (e) + ")");
}

} // namespace

std::size_t
elemSize (ElemType t)
{
  return t == ElemType::F32 ? 4 : 2;
}

bool
deviceAvailable ()
{
  int n = 0;
  if (cudaGetDeviceCount (&n) != cudaSuccess) {
    (void)cudaGetLastError ();
    return false;
  }
  return n > 0;
}

void
checkLaunch (const char* where)
{
  const cudaError_t e = cudaGetLastError ();
  if (e != cudaSuccess)
    fail (where, e, "CUDA kernel launch failed");
}

void
synchronize (const char* where)
{
  const cudaError_t e = cudaDeviceSynchronize ();
  if (e != cudaSuccess)
    fail (where, e, "CUDA error");
}

void*
deviceMalloc (std::size_t bytes)
{
  if (bytes == 0)
    bytes = 1;
  void* p = nullptr;
  const cudaError_t e = cudaMalloc (&p, bytes);
  if (e != cudaSuccess) {
    std::size_t in_use;
    {
      std::lock_guard<std::mutex> lock (g_mutex);
      in_use = g_in_use;
    }
    fail ("pcl::dss::cuda::deviceMalloc", e,
          "cannot allocate " + std::to_string (bytes) + " bytes of GPU memory (" + std::to_string (in_use)
              + " held by pcl_dss)");
  }
  std::lock_guard<std::mutex> lock (g_mutex);
  g_sizes[p] = bytes;
  g_in_use += bytes;
  if (g_in_use > g_peak)
    g_peak = g_in_use;
  return p;
}

void
deviceFree (void* p)
{
  if (!p)
    return;
  {
    std::lock_guard<std::mutex> lock (g_mutex);
    auto it = g_sizes.find (p);
    if (it != g_sizes.end ()) {
      g_in_use -= it->second;
      g_sizes.erase (it);
    }
  }
  (void)cudaFree (p); // never throws: called from destructors
}

std::size_t
deviceBytesInUse ()
{
  std::lock_guard<std::mutex> lock (g_mutex);
  return g_in_use;
}

std::size_t
devicePeakBytes ()
{
  std::lock_guard<std::mutex> lock (g_mutex);
  return g_peak;
}

void
resetDevicePeak ()
{
  std::lock_guard<std::mutex> lock (g_mutex);
  g_peak = g_in_use;
}

void
copyToDevice (void* dst, const void* src, std::size_t bytes)
{
  if (bytes == 0)
    return;
  const cudaError_t e = cudaMemcpy (dst, src, bytes, cudaMemcpyHostToDevice);
  if (e != cudaSuccess)
    fail ("pcl::dss::cuda::copyToDevice", e, "copy of " + std::to_string (bytes) + " bytes failed");
}

void
copyToHost (void* dst, const void* src, std::size_t bytes)
{
  if (bytes == 0)
    return;
  const cudaError_t e = cudaMemcpy (dst, src, bytes, cudaMemcpyDeviceToHost);
  if (e != cudaSuccess)
    fail ("pcl::dss::cuda::copyToHost", e, "copy of " + std::to_string (bytes) + " bytes failed");
}

void
copyDeviceToDevice (void* dst, const void* src, std::size_t bytes)
{
  if (bytes == 0 || dst == src)
    return;
  const cudaError_t e = cudaMemcpyAsync (dst, src, bytes, cudaMemcpyDeviceToDevice, 0);
  if (e != cudaSuccess)
    fail ("pcl::dss::cuda::copyDeviceToDevice", e, "copy of " + std::to_string (bytes) + " bytes failed");
}

void
copy2D (void* dst, std::size_t dst_pitch, const void* src, std::size_t src_pitch, std::size_t row_bytes,
        std::size_t rows)
{
  if (rows == 0 || row_bytes == 0)
    return;
  const cudaError_t e
      = cudaMemcpy2DAsync (dst, dst_pitch, src, src_pitch, row_bytes, rows, cudaMemcpyDeviceToDevice, 0);
  if (e != cudaSuccess)
    fail ("pcl::dss::cuda::copy2D", e, "strided copy failed");
}

void*
workspace (std::size_t bytes, int slot)
{
  if (slot < 0 || slot >= kSlots)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::workspace", "slot " + std::to_string (slot) + " out of range");
  Scratch& s = scratch ();
  if (bytes == 0)
    bytes = 1;
  if (s.size[slot] < bytes) {
    // grow by at least 25% so a slowly growing sequence does not reallocate every call
    const std::size_t want = std::max (bytes, s.size[slot] + s.size[slot] / 4);
    if (s.ptr[slot])
      deviceFree (s.ptr[slot]);
    s.ptr[slot] = nullptr;
    s.size[slot] = 0;
    s.ptr[slot] = deviceMalloc (want);
    s.size[slot] = want;
  }
  return s.ptr[slot];
}

void
releaseWorkspaces ()
{
  Scratch& s = scratch ();
  for (int i = 0; i < kSlots; ++i) {
    deviceFree (s.ptr[i]);
    s.ptr[i] = nullptr;
    s.size[i] = 0;
  }
}

} // namespace cuda
} // namespace dss
} // namespace pcl
