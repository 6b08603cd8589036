/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>

#include <cstddef>
#include <string>

namespace pcl {
namespace dss {
namespace gpu {

/** \brief A CUDA runtime, driver, cuDNN or cuBLAS call failed. what() is "[where] what: NAME (description)". */
class CudaError : public Exception
{
public:
  CudaError (const std::string& message, int code) : Exception (message), code_ (code) {}
  /** \brief The library's status code (cudaError_t, cudnnStatus_t, cublasStatus_t). */
  int
  code () const
  {
    return code_;
  }

private:
  int code_;
};

/** \brief Number of usable CUDA devices (0 without a GPU or driver); never throws. */
int
deviceCount () noexcept;

/** \brief True when a CUDA device is usable (deviceCount() > 0); never throws. GPU tests skip when false. */
bool
deviceAvailable () noexcept;

/** \brief What a device is. */
struct DeviceProperties
{
  std::string name;
  std::size_t total_memory = 0;
  int multiprocessors = 0;
  int major = 0, minor = 0;
};

/** \brief Properties of device \a device. \throw InvalidInput when there is no such device. */
DeviceProperties
deviceProperties (int device);

/** \brief Throws CudaError "[where] what: NAME (description)" when \a status (a cudaError_t) is not cudaSuccess,
 * after clearing the sticky last error. */
void
checkCuda (int status, const char* where, const char* what);

/** \brief Throws CudaError when the last kernel launch failed (cudaGetLastError). */
void
checkLaunch (const char* where);

} // namespace gpu
} // namespace dss
} // namespace pcl
