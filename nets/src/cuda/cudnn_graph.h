/*
 * pcl_dss: the cuDNN graph (backend) API as the CUDA backend's convolutions use it: descriptors, operation graphs
 * and execution plans of one convolution problem (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "cuda_ops.h"

#include <cudnn.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace cuda {
namespace cudnn {

/** Throws pcl::dss::Exception "[pcl::dss::cuda::conv] what: status (cuDNN's last error)" unless \a s is success. */
void
check (cudnnStatus_t s, const char* what);

/** Owns one backend descriptor. */
class Desc
{
public:
  explicit Desc (cudnnBackendDescriptorType_t t) { check (cudnnBackendCreateDescriptor (t, &d_), "create descriptor"); }
  ~Desc ()
  {
    if (d_)
      cudnnBackendDestroyDescriptor (d_);
  }
  Desc (const Desc&) = delete;
  Desc&
  operator= (const Desc&)
      = delete;
  cudnnBackendDescriptor_t
  get () const
  {
    return d_;
  }
  void
  set (cudnnBackendAttributeName_t name, cudnnBackendAttributeType_t type, std::int64_t count, const void* values,
       const char* what)
  {
    check (cudnnBackendSetAttribute (d_, name, type, count, values), what);
  }
  void
  setDesc (cudnnBackendAttributeName_t name, const Desc& other, const char* what)
  {
    cudnnBackendDescriptor_t o = other.get ();
    set (name, CUDNN_TYPE_BACKEND_DESCRIPTOR, 1, &o, what);
  }
  void
  finalize (const char* what)
  {
    check (cudnnBackendFinalize (d_), what);
  }
  cudnnStatus_t
  tryFinalize ()
  {
    return cudnnBackendFinalize (d_);
  }

private:
  cudnnBackendDescriptor_t d_ = nullptr;
};

enum class Kind
{
  Fwd,
  BwdData,
  BwdFilter
};

struct Plan
{
  std::unique_ptr<Desc> plan;
  std::int64_t workspace = 0;
  std::vector<std::int64_t> uids;
  bool fused = false;
  std::string engine;
  std::string config; ///< engine index and numerical notes (the same config from two heuristics is tried once)
};

/** Builds the operation graph of \a kind and up to \a max_plans candidate plans; empty when no engine takes
 * it. */
std::vector<std::unique_ptr<Plan>>
buildPlans (cudnnHandle_t handle, Kind kind, ElemType t, const ConvShape& s, bool bias, bool relu,
            const std::int64_t align[4], std::size_t max_plans);

} // namespace cudnn
} // namespace cuda
} // namespace dss
} // namespace pcl
