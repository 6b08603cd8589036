/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/tensor.h>

#include <cstddef>

namespace pcl {
namespace dss {
/** \brief The small set of device-memory hooks Tensor uses for Device::CUDA storage.
 *
 * Implemented in nets/src/cuda/ (nets-gpu) when the library is built with CUDA (DSS_NETS_WITH_CUDA); otherwise
 * nets/src/device_memory_stub.cpp defines them to throw InvalidInput("... built without CUDA"). All calls run on the
 * legacy default stream and finish before returning (a gpu::Context's stream orders with them both ways).
 */
namespace device {

/** \brief True when the library was built with CUDA and at least one device is usable. Never throws. */
bool
available () noexcept;

/** \brief Allocate \a bytes of device memory (throws InvalidInput without CUDA, Exception when out of memory). */
void*
allocate (std::size_t bytes);

/** \brief Free memory from allocate() (nullptr is fine). Never throws. */
void
free (void* ptr) noexcept;

/** \brief Copy host -> device. */
void
copyToDevice (void* dst, const void* src, std::size_t bytes);

/** \brief Copy device -> host. */
void
copyToHost (void* dst, const void* src, std::size_t bytes);

/** \brief Copy device -> device. */
void
copyDeviceToDevice (void* dst, const void* src, std::size_t bytes);

/** \brief Set \a n elements of type \a t at device pointer \a dst to \a value. */
void
fill (void* dst, DType t, std::size_t n, float value);

/** \brief Convert \a n device elements from \a src (type \a st) to \a dst (type \a dt). */
void
convert (const void* src, DType st, void* dst, DType dt, std::size_t n);

} // namespace device
} // namespace dss
} // namespace pcl
