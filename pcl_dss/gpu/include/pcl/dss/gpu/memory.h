/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstddef>
#include <utility>

namespace pcl {
namespace dss {
namespace gpu {

/** \brief Device memory held by pcl_dss's allocator on one device. */
struct MemoryStats
{
  /** \brief Bytes allocated now. */
  std::size_t in_use = 0;
  /** \brief High-water mark of in_use since the start or the last resetPeakMemory(). */
  std::size_t peak = 0;
};

/** \brief cudaMalloc on the current device with accounting (MemoryStats). \a what names the buffer in the error.
 * \throw CudaError "[where] cannot allocate N bytes of GPU memory for <what> (M held by pcl_dss, F free)". */
void*
deviceMalloc (std::size_t bytes, const char* what = "a buffer");

/** \brief Frees memory from deviceMalloc (nullptr is fine). Never throws. */
void
deviceFree (void* ptr) noexcept;

/** \brief The allocator's counts for \a device (-1: the current device). */
MemoryStats
memoryStats (int device = -1);

/** \brief Sets \a device's high-water mark to its current use (-1: the current device). */
void
resetPeakMemory (int device = -1);

/** \brief A growable device allocation (RAII). reserve() grows it, dropping the content; it never shrinks until
 * release(). Movable, not copyable. */
class DeviceBuffer
{
public:
  DeviceBuffer () = default;
  explicit DeviceBuffer (std::size_t bytes, const char* what = "a buffer") { reserve (bytes, what); }
  ~DeviceBuffer () { release (); }
  DeviceBuffer (DeviceBuffer&& o) noexcept
      : ptr_ (std::exchange (o.ptr_, nullptr)), bytes_ (std::exchange (o.bytes_, 0))
  {}
  DeviceBuffer&
  operator= (DeviceBuffer&& o) noexcept
  {
    if (this != &o) {
      release ();
      ptr_ = std::exchange (o.ptr_, nullptr);
      bytes_ = std::exchange (o.bytes_, 0);
    }
    return *this;
  }
  DeviceBuffer (const DeviceBuffer&) = delete;
  DeviceBuffer&
  operator= (const DeviceBuffer&)
      = delete;

  /** \brief At least \a bytes (content lost when it grows). The caller makes sure no queued work still uses the old
   * allocation (cudaFree waits for the device anyway). */
  void
  reserve (std::size_t bytes, const char* what = "a buffer");

  /** \brief Frees the allocation. */
  void
  release () noexcept;

  void*
  data () const
  {
    return ptr_;
  }
  template <typename T>
  T*
  as () const
  {
    return static_cast<T*> (ptr_);
  }
  std::size_t
  bytes () const
  {
    return bytes_;
  }

private:
  void* ptr_ = nullptr;
  std::size_t bytes_ = 0;
};

} // namespace gpu
} // namespace dss
} // namespace pcl
