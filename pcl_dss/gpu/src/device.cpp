/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Device probe and CUDA error checks of the GPU runtime.
 */
#include <pcl/dss/gpu/device.h>

#include <cuda_runtime_api.h>

#include <string>

namespace pcl {
namespace dss {
namespace gpu {

int
deviceCount () noexcept
{
  int n = 0;
  if (cudaGetDeviceCount (&n) != cudaSuccess) {
    (void)cudaGetLastError ();
    return 0;
  }
  return n;
}

bool
deviceAvailable () noexcept
{
  return deviceCount () > 0;
}

DeviceProperties
deviceProperties (int device)
{
  if (device < 0 || device >= deviceCount ())
    DSS_THROW (InvalidInput, "pcl::dss::gpu::deviceProperties",
               "no CUDA device " + std::to_string (device) + " (" + std::to_string (deviceCount ())
                   + " usable devices)");
  cudaDeviceProp p{};
  checkCuda (cudaGetDeviceProperties (&p, device), "pcl::dss::gpu::deviceProperties", "cudaGetDeviceProperties");
  DeviceProperties d;
  d.name = p.name;
  d.total_memory = p.totalGlobalMem;
  d.multiprocessors = p.multiProcessorCount;
  d.major = p.major;
  d.minor = p.minor;
  return d;
}

void
checkCuda (int status, const char* where, const char* what)
{
  if (status == cudaSuccess)
    return;
  const auto e = static_cast<cudaError_t> (status);
  (void)cudaGetLastError (); // clear the sticky error of a failed launch or allocation
  throw CudaError (std::string ("[") + where + "] " + what + ": " + cudaGetErrorName (e) + " (" + cudaGetErrorString (e)
                       + ")",
                   status);
}

void
checkLaunch (const char* where)
{
  checkCuda (cudaGetLastError (), where, "CUDA kernel launch failed");
}

} // namespace gpu
} // namespace dss
} // namespace pcl
