/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The counting device allocator (current and peak bytes per device) and DeviceBuffer.
 */
#include <pcl/dss/gpu/device.h>
#include <pcl/dss/gpu/memory.h>

#include <cuda_runtime_api.h>

#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace pcl {
namespace dss {
namespace gpu {

namespace {

struct Allocation
{
  std::size_t bytes;
  int device;
};

struct Accounting
{
  std::mutex mutex;
  std::unordered_map<void*, Allocation> live;
  std::vector<MemoryStats> per_device;
  MemoryStats&
  of (int device)
  {
    if (device >= static_cast<int> (per_device.size ()))
      per_device.resize (device + 1);
    return per_device[device];
  }
};

Accounting&
accounting ()
{
  static Accounting* a = new Accounting; // never destroyed: frees may come from other statics at exit
  return *a;
}

int
resolve (int device)
{
  if (device >= 0)
    return device;
  int d = 0;
  if (cudaGetDevice (&d) != cudaSuccess) {
    (void)cudaGetLastError ();
    d = 0;
  }
  return d;
}

} // namespace

void*
deviceMalloc (std::size_t bytes, const char* what)
{
  if (bytes == 0)
    bytes = 1;
  const int device = resolve (-1);
  void* p = nullptr;
  const cudaError_t e = cudaMalloc (&p, bytes);
  Accounting& a = accounting ();
  if (e != cudaSuccess) {
    std::size_t held;
    {
      std::lock_guard<std::mutex> lock (a.mutex);
      held = a.of (device).in_use;
    }
    std::size_t free_b = 0, total_b = 0;
    (void)cudaGetLastError ();
    if (cudaMemGetInfo (&free_b, &total_b) != cudaSuccess)
      (void)cudaGetLastError ();
    const std::string msg = "cannot allocate " + std::to_string (bytes) + " bytes of GPU memory for " + what + " ("
                            + std::to_string (held) + " held by pcl_dss, " + std::to_string (free_b)
                            + " free on device " + std::to_string (device) + ")";
    checkCuda (e, "pcl::dss::gpu::deviceMalloc", msg.c_str ());
  }
  std::lock_guard<std::mutex> lock (a.mutex);
  a.live[p] = Allocation{bytes, device};
  MemoryStats& s = a.of (device);
  s.in_use += bytes;
  if (s.in_use > s.peak)
    s.peak = s.in_use;
  return p;
}

void
deviceFree (void* ptr) noexcept
{
  if (!ptr)
    return;
  Accounting& a = accounting ();
  {
    std::lock_guard<std::mutex> lock (a.mutex);
    const auto it = a.live.find (ptr);
    if (it != a.live.end ()) {
      a.of (it->second.device).in_use -= it->second.bytes;
      a.live.erase (it);
    }
  }
  if (cudaFree (ptr) != cudaSuccess) // at process exit the runtime may be gone already
    (void)cudaGetLastError ();
}

MemoryStats
memoryStats (int device)
{
  Accounting& a = accounting ();
  std::lock_guard<std::mutex> lock (a.mutex);
  return a.of (resolve (device));
}

void
resetPeakMemory (int device)
{
  Accounting& a = accounting ();
  std::lock_guard<std::mutex> lock (a.mutex);
  MemoryStats& s = a.of (resolve (device));
  s.peak = s.in_use;
}

void
DeviceBuffer::reserve (std::size_t bytes, const char* what)
{
  if (bytes <= bytes_ && ptr_)
    return;
  release ();
  ptr_ = deviceMalloc (bytes, what);
  bytes_ = bytes;
}

void
DeviceBuffer::release () noexcept
{
  deviceFree (ptr_);
  ptr_ = nullptr;
  bytes_ = 0;
}

} // namespace gpu
} // namespace dss
} // namespace pcl
