/*
 * pcl_dss: what the CPU implementations of the layers share: their factory arguments, the backend's
 * scratch buffers, checked float pointers and the fused-ReLU mask (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/layer.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace pcl {
namespace dss {
namespace cpu {

/** \brief Growing scratch buffers shared by the layers of one CPU backend (layers run one at a time). */
class Workspace
{
public:
  /** \brief Buffer \a slot with at least \a bytes (contents undefined; grows, never shrinks). */
  void*
  get (int slot, std::size_t bytes);
  /** \brief Bytes held. */
  std::size_t
  bytes () const;
  /** \brief Drop every buffer. */
  void
  clear ();

private:
  std::vector<std::unique_ptr<Storage>> slots_;
};

/** \brief Opaque oneDNN context (engine, stream) of a backend (cpu/onednn_common.h). */
struct DnnlContext;
/** \brief The oneDNN context of a new backend (nullptr without oneDNN). */
std::shared_ptr<DnnlContext>
makeDnnlContext ();

/** \brief What the CPU backend hands every layer factory: its oneDNN context (null without oneDNN) and scratch. */
struct LayerArgs
{
  std::shared_ptr<DnnlContext> dnnl;
  Workspace* workspace = nullptr;
};

/** \brief dy masked by the fused ReLU (y > 0) into \a out (may equal dy's buffer only when not const). */
void
reluMask (const float* y, const float* dy, float* out, std::int64_t n);

/** \brief Checked float host pointer of a blob's data (the CPU backend stores float32). */
inline float*
fp (Tensor& t)
{
  return t.data<float> ();
}
/** \brief Checked const float host pointer. */
inline const float*
cfp (const Tensor& t)
{
  return t.data<float> ();
}

} // namespace cpu
} // namespace dss
} // namespace pcl
