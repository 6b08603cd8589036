/*
 * pcl_dss: what the CUDA implementations of the layers share: their factory arguments, the context
 * and storage dtype every layer holds, checked device pointers and the parameter casts (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "cuda/cuda_ops.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/memory.h>
#include <pcl/dss/nets/layer.h>

#include <string>

namespace pcl {
namespace dss {
namespace cuda {

/** \brief What the CUDA backend hands every layer factory: the storage dtype of activations and its context. */
struct LayerArgs
{
  DType storage = DType::Float16;
  gpu::Context::Ptr ctx;
};

inline ElemType
elem (DType t)
{
  switch (t) {
  case DType::Float16:
    return ElemType::F16;
  case DType::BFloat16:
    return ElemType::BF16;
  default:
    return ElemType::F32;
  }
}

/** \a t on the GPU as \a dtype: *t itself when it already is, else a converted copy. */
inline Tensor
onDevice (const Tensor& t, DType dtype)
{
  Tensor r = t.device () == Device::CUDA ? t : t.to (Device::CUDA);
  return r.dtype () == dtype ? r : r.cast (dtype);
}

/** Device pointer of a CUDA tensor of the expected dtype; InvalidInput otherwise (e.g. a blob the Net put on
 * the host). */
inline const void*
cptr (const Tensor& t, DType dtype, const std::string& where)
{
  if (t.empty ())
    return nullptr;
  if (t.device () != Device::CUDA || t.dtype () != dtype)
    throw InvalidInput (where + "expected a " + toString (dtype) + " CUDA tensor, got " + t.toString ());
  return t.raw ();
}
inline void*
mptr (Tensor& t, DType dtype, const std::string& where)
{
  if (t.empty ())
    return nullptr;
  if (t.device () != Device::CUDA || t.dtype () != dtype)
    throw InvalidInput (where + "expected a " + toString (dtype) + " CUDA tensor, got " + t.toString ());
  return t.raw ();
}

/** Resize a top to \a shape in storage dtype on the GPU. */
inline void
setTop (Blob* top, const Shape& shape, DType dtype)
{
  top->data.resize (shape, dtype, Device::CUDA);
}

/** Move a parameter blob (created on the host by the shared bases) to the GPU once. */
inline void
paramToDevice (Blob& b)
{
  if (!b.data.empty () && b.data.device () != Device::CUDA)
    b.data = b.data.to (Device::CUDA).cast (DType::Float32);
  if (!b.diff.empty () && b.diff.device () != Device::CUDA)
    b.diff = b.diff.to (Device::CUDA).cast (DType::Float32);
}

/** At least \a bytes in \a buf (content lost when it grows), its pointer. */
inline void*
grow (gpu::DeviceBuffer& buf, std::size_t bytes)
{
  buf.reserve (bytes, "a layer buffer");
  return buf.data ();
}

/** What every CUDA layer holds besides its description: the storage dtype and its backend's context (kept alive by
 * the layer), whose stream every launch, copy and library call of the layer takes. */
class CudaLayerState
{
protected:
  CudaLayerState (DType storage, gpu::Context::Ptr ctx) : storage_ (storage), ctx_ (std::move (ctx)) {}
  cudaStream_t
  stream () const
  {
    return ctx_->stream ();
  }
  gpu::Context&
  ctx () const
  {
    return *ctx_;
  }
  const gpu::ConvTuning&
  tuning () const
  {
    return ctx_->options ().conv;
  }

  DType storage_;
  gpu::Context::Ptr ctx_;
};

/** The float32 master parameter as the storage dtype (itself for float32). */
inline const void*
paramAs (cudaStream_t stream, const Tensor& p, DType storage, gpu::DeviceBuffer& buf)
{
  if (p.empty ())
    return nullptr;
  if (storage == DType::Float32)
    return p.raw ();
  void* d = grow (buf, static_cast<std::size_t> (p.numel ()) * dtypeSize (storage));
  cast (stream, ElemType::F32, p.raw (), elem (storage), d, p.numel ());
  return d;
}

/** Accumulate a parameter gradient computed in the storage dtype (scratch slot 3) into the float32 diff. */
inline void
accumulateParamGrad (cudaStream_t stream, DType storage, const void* grad, Tensor& diff)
{
  castAccumulate (stream, elem (storage), grad, ElemType::F32, diff.raw (), diff.numel (), 1.f);
}

/** The loss_weight a Net put into a loss top's diff (1 when there is none). */
inline float
lossWeight (const Blob& top)
{
  if (top.diff.empty ())
    return 1.f;
  return top.diff.toVector ()[0];
}

inline void
writeLoss (cudaStream_t stream, Blob* top, float value)
{
  top->data.resize ({1}, DType::Float32, Device::CUDA);
  copyToDevice (stream, top->data.raw (), &value, sizeof (float));
}

} // namespace cuda
} // namespace dss
} // namespace pcl
