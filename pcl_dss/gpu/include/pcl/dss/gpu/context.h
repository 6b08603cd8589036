/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/gpu/options.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <typeindex>
#include <unordered_map>

// The CUDA libraries' opaque handle types, declared so that this header needs no CUDA header (the same declarations
// as cuda_runtime_api.h, cudnn.h and cublasLt.h make).
struct CUstream_st;
struct CUevent_st;
struct cudnnContext;
struct cublasLtContext;

namespace pcl {
namespace dss {
namespace gpu {

/** \brief The GPU state of one device for one user (a detector, a trainer, a test): a CUDA stream, the cuDNN handle
 * bound to it, the cuBLASLt handle, scratch workspaces and per-library state (plan caches). Every kernel and library
 * call of pcl_dss takes the stream of the context it was given, so TSDF, RPN and ORN chain on one stream without host
 * round trips, two contexts share a device without sharing state (the stateless cuBLASLt handle aside), and one
 * context per GPU trains data-parallel.
 *
 * The stream is created with the default flags: it orders with the legacy default stream (synchronous cudaMemcpy
 * and friends), so host copies made outside the context never race with its work. A context is used by one thread at
 * a time; two threads use two contexts. Handles are created on first use.
 */
class Context
{
public:
  using Ptr = std::shared_ptr<Context>;
  using ConstPtr = std::shared_ptr<const Context>;

  /** \brief A context on \a opt.device. \throw pcl::dss::InvalidInput when no such CUDA device exists; CudaError on
   * a CUDA failure. */
  static Ptr
  create (const ContextOptions& opt = ContextOptions ());

  ~Context ();
  Context (const Context&) = delete;
  Context&
  operator= (const Context&)
      = delete;

  /** \brief The CUDA device index. */
  int
  device () const
  {
    return options_.device;
  }

  /** \brief The options the context was created with (after the environment overrides of ContextOptions). */
  const ContextOptions&
  options () const
  {
    return options_;
  }

  /** \brief The context's stream (cudaStream_t). */
  CUstream_st*
  stream () const
  {
    return stream_;
  }

  /** \brief The cuDNN handle, bound to stream() (created on first use). */
  cudnnContext*
  cudnn ();

  /** \brief The cuBLASLt handle of the device: one per device and process, shared by its contexts (cublasLtCreate
   * returns the same handle to every caller; it holds no stream, which cuBLASLt takes per call). */
  cublasLtContext*
  cublasLt ();

  /** \brief Scratch buffer \a slot (0 .. kWorkspaceSlots - 1) of at least \a bytes, grown on demand (the stream is
   * waited for before an old buffer is freed), kept until releaseWorkspaces(). Work queued on stream() may use it
   * until the next call with the same slot and a larger size. */
  void*
  workspace (std::size_t bytes, int slot = 0);

  /** \brief Bytes held by the workspaces. */
  std::size_t
  workspaceBytes () const;

  /** \brief Frees every workspace (after waiting for the stream). */
  void
  releaseWorkspaces ();

  /** \brief Waits for the work queued on stream(); throws CudaError naming \a where on an asynchronous error. */
  void
  synchronize (const char* where) const;

  /** \brief Makes this context's stream wait for the work queued so far on \a other's stream (an event: no host
   * wait), the hand-over between two contexts on one device. */
  void
  waitFor (const Context& other);

  /** \brief Makes \a device current for the calling thread while the guard lives (and restores the previous one). */
  class DeviceGuard
  {
  public:
    explicit DeviceGuard (int device);
    ~DeviceGuard ();
    DeviceGuard (const DeviceGuard&) = delete;
    DeviceGuard&
    operator= (const DeviceGuard&)
        = delete;

  private:
    int previous_ = -1;
    int device_ = -1;
  };

  /** \brief Per-context state of type \a T (a plan cache, say), default-constructed on first use and destroyed with
   * the context, before its handles. One instance per type and context. */
  template <typename T>
  T&
  state ()
  {
    auto& slot = states_[std::type_index (typeid (T))];
    if (!slot)
      slot = std::shared_ptr<void> (new T (), [] (void* p) { delete static_cast<T*> (p); });
    return *static_cast<T*> (slot.get ());
  }

  /** \brief Number of scratch slots. */
  static constexpr int kWorkspaceSlots = 8;

private:
  explicit Context (const ContextOptions& opt);

  ContextOptions options_;
  CUstream_st* stream_ = nullptr;
  CUevent_st* event_ = nullptr;
  cudnnContext* cudnn_ = nullptr;
  cublasLtContext* cublaslt_ = nullptr;
  void* workspace_[kWorkspaceSlots] = {};
  std::size_t workspace_bytes_[kWorkspaceSlots] = {};
  std::unordered_map<std::type_index, std::shared_ptr<void>> states_;
};

} // namespace gpu
} // namespace dss
} // namespace pcl
