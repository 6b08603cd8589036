/*
 * pcl_dss: the CUDA backend's layers and makeCUDABackend.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Same Layer protocol, geometry and parameters as the CPU backend (Conv / Pool / InnerProduct reuse the
 * shared geometry bases of cpu/cpu_layers.h); activations live on the GPU in the backend's storage dtype,
 * parameters in float32 on the GPU (master weights). Weights are cast to the storage dtype before each
 * forward when that is not float32; parameter gradients are computed in the storage dtype and accumulated
 * into the float32 diffs.
 */
#include "cpu/cpu_layers.h"
#include "cuda/cuda_ops.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/device.h>
#include <pcl/dss/gpu/memory.h>
#include <pcl/dss/nets/cuda_backend.h>

#include <cuda_runtime_api.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

ElemType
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
Tensor
onDevice (const Tensor& t, DType dtype)
{
  Tensor r = t.device () == Device::CUDA ? t : t.to (Device::CUDA);
  return r.dtype () == dtype ? r : r.cast (dtype);
}

/** Device pointer of a CUDA tensor of the expected dtype; InvalidInput otherwise (e.g. a blob the Net put on
 * the host). */
const void*
cptr (const Tensor& t, DType dtype, const std::string& where)
{
  if (t.empty ())
    return nullptr;
  if (t.device () != Device::CUDA || t.dtype () != dtype)
    throw InvalidInput (where + "expected a " + toString (dtype) + " CUDA tensor, got " + t.toString ());
  return t.raw ();
}
void*
mptr (Tensor& t, DType dtype, const std::string& where)
{
  if (t.empty ())
    return nullptr;
  if (t.device () != Device::CUDA || t.dtype () != dtype)
    throw InvalidInput (where + "expected a " + toString (dtype) + " CUDA tensor, got " + t.toString ());
  return t.raw ();
}

/** Resize a top to \a shape in storage dtype on the GPU. */
void
setTop (Blob* top, const Shape& shape, DType dtype)
{
  top->data.resize (shape, dtype, Device::CUDA);
}

/** Move a parameter blob (created on the host by the shared bases) to the GPU once. */
void
paramToDevice (Blob& b)
{
  if (!b.data.empty () && b.data.device () != Device::CUDA)
    b.data = b.data.to (Device::CUDA).cast (DType::Float32);
  if (!b.diff.empty () && b.diff.device () != Device::CUDA)
    b.diff = b.diff.to (Device::CUDA).cast (DType::Float32);
}

/** At least \a bytes in \a buf (content lost when it grows), its pointer. */
void*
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
const void*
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
void
accumulateParamGrad (cudaStream_t stream, DType storage, const void* grad, Tensor& diff)
{
  castAccumulate (stream, elem (storage), grad, ElemType::F32, diff.raw (), diff.numel (), 1.f);
}

/** The loss_weight a Net put into a loss top's diff (1 when there is none). */
float
lossWeight (const Blob& top)
{
  if (top.diff.empty ())
    return 1.f;
  return top.diff.toVector ()[0];
}

void
writeLoss (cudaStream_t stream, Blob* top, float value)
{
  top->data.resize ({1}, DType::Float32, Device::CUDA);
  copyToDevice (stream, top->data.raw (), &value, sizeof (float));
}

// ------------------------------------------------------------------------------------------------ Conv
std::int64_t
roundUp (std::int64_t v, std::int64_t m)
{
  return (v + m - 1) / m * m;
}

/** Channel alignment for 16-bit convolutions (ConvTuning::channel_alignment): cuDNN's tensor-core engines want C
 * and K multiples of 8, so the RPN's 3-channel TSDF input (and the 30 / 90-channel heads on the channels-last path)
 * are zero-padded to the next multiple (weights likewise; the padded channels contribute nothing and their
 * gradients are dropped). */
std::int64_t
channelAlignment (DType storage, const gpu::ConvTuning& tuning)
{
  if (storage == DType::Float32)
    return 1;
  return std::max (1, tuning.channel_alignment);
}

/** Whether convolutions run channels last (NDHWC, with transposes in and out: cuDNN's tensor-core engines and
 * its fused bias + ReLU want that layout) or on the NCDHW blobs directly (ConvTuning::layout; AUTO: channels
 * last for fp16 / bf16, NCDHW for fp32, whose exact, non-tensor-core engines take NCDHW). */
bool
channelsLast (DType storage, const gpu::ConvTuning& tuning)
{
  if (tuning.layout == gpu::ConvLayout::CHANNELS_LAST)
    return true;
  if (tuning.layout == gpu::ConvLayout::CHANNELS_FIRST)
    return false;
  return storage != DType::Float32;
}

/** Tap folding for convolutions with few input channels on the channels-last path (the RPN's conv1: 3
 * channels, kernel 5^3): the last two kernel axes move into the channels (see FoldShape), so cuDNN sees 3 *
 * 25 -> 80 channels and a 5 x 1 x 1 kernel instead of 3 -> 8 channels and 5^3. ConvTuning::fold_level: 0 off,
 * 1 the last axis only, 2 the last two. */
int
foldLevel (const gpu::ConvTuning& tuning)
{
  return tuning.fold_level >= 0 && tuning.fold_level <= 2 ? tuning.fold_level : 2;
}

class CudaConv : public cpu::ConvBase, CudaLayerState
{
public:
  CudaConv (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : ConvBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    ConvBase::reshape (bottom, top);
    setTop (top[0], top[0]->data.shape (), storage_);
    paramToDevice (weight_);
    paramToDevice (bias_blob_);
    const int off = 3 - spatial_;
    const std::int64_t align = channelAlignment (storage_, tuning ());
    cl_ = channelsLast (storage_, tuning ());
    cpad_ = roundUp (c_, align);
    kpad_ = cl_ ? roundUp (num_output_, align) : num_output_;
    shape_.nd = spatial_;
    shape_.n = n_;
    shape_.c = cpad_;
    shape_.k = kpad_;
    shape_.channels_last = cl_;
    for (int i = 0; i < spatial_; ++i) {
      shape_.in[i] = in_[off + i];
      shape_.kernel[i] = k_[off + i];
      shape_.stride[i] = s_[off + i];
      shape_.pad[i] = p_[off + i];
      shape_.out[i] = out_[off + i];
    }
    sp_in_ = in_[0] * in_[1] * in_[2];
    sp_out_ = out_[0] * out_[1] * out_[2];
    ksz_ = k_[0] * k_[1] * k_[2];
    spx_ = sp_in_;
    wk_ = ksz_;
    const int level = foldLevel (tuning ());
    fold_ = cl_ && spatial_ == 3 && level > 0 && c_ < 8 && s_[1] == 1 && s_[2] == 1
            && c_ * k_[2] * (level == 2 ? k_[1] : 1) <= 256;
    if (fold_) {
      const bool both = level == 2;
      const std::int64_t fkh = both ? k_[1] : 1, fph = both ? p_[1] : 0;
      cpad_ = roundUp (c_ * fkh * k_[2], align);
      fx_ = FoldShape{n_,      c_,  in_[0], in_[1], in_[2], in_[1] + 2 * fph - fkh + 1,
                      out_[2], fkh, k_[2],  fph,    p_[2],  cpad_};
      fw_ = FoldShape{num_output_, c_, k_[0], k_[1], k_[2], k_[1] - fkh + 1, 1, fkh, k_[2], 0, 0, cpad_};
      shape_.c = cpad_;
      shape_.in[1] = fx_.oh;
      shape_.in[2] = fx_.ow;
      shape_.kernel[1] = fw_.oh;
      shape_.kernel[2] = 1;
      shape_.pad[1] = both ? 0 : p_[1];
      shape_.pad[2] = 0;
      spx_ = in_[0] * fx_.oh * fx_.ow;
      wk_ = k_[0] * fw_.oh;
    }
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaConv::forward");
    const ElemType t = elem (storage_);
    const std::size_t es = dtypeSize (storage_);
    const void* x = cptr (bottom[0]->data, storage_, w);
    void* y = mptr (top[0]->data, storage_, w);
    const void* b = bias_ ? bias () : nullptr;
    if (cl_) {
      // in the train phase the channels-last input stays for the backward pass (own buffer), else a shared
      // slot
      const std::size_t xb = static_cast<std::size_t> (n_ * spx_ * cpad_) * es;
      void* xcl = phase_ == Phase::Train ? grow (xcl_, xb) : ctx ().workspace (xb, kSlotConvIn);
      if (fold_)
        unfoldTaps (stream (), t, fx_, x, xcl);
      else
        toChannelsLast (stream (), t, n_, c_, sp_in_, cpad_, x, xcl);
      void* ycl = ctx ().workspace (static_cast<std::size_t> (n_ * sp_out_ * kpad_) * es, kSlotConvOut);
      convForward (ctx (), t, shape_, xcl, weights (), b, relu_, ycl);
      fromChannelsLast (stream (), t, n_, num_output_, sp_out_, kpad_, ycl, y);
      return;
    }
    if (padded ())
      x = pad (x, c_, sp_in_, n_, xpad_);
    convForward (ctx (), t, shape_, x, weights (), b, relu_, y);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaConv::backward");
    const ElemType t = elem (storage_);
    void* dy = mptr (top[0]->diff, storage_, w);
    const std::int64_t ny = top[0]->data.numel ();
    if (relu_) // mask the top diff in place by the fused ReLU (the top diff has no other reader)
      reluBackward (stream (), t, ny, cptr (top[0]->data, storage_, w), dy, dy, 0.f);
    if (bias_)
      biasBackward (ctx (), t, n_, num_output_, sp_out_, dy, static_cast<float*> (bias_blob_.diff.raw ()), 1.f);
    const std::size_t es = dtypeSize (storage_);
    if (cl_) {
      if (phase_ != Phase::Train || xcl_.bytes () == 0)
        throw InvalidInput (w + "backward without a forward in the train phase");
      void* dycl = ctx ().workspace (static_cast<std::size_t> (n_ * sp_out_ * kpad_) * es, kSlotConvOut);
      toChannelsLast (stream (), t, n_, num_output_, sp_out_, kpad_, dy, dycl);
      void* g = ctx ().workspace (static_cast<std::size_t> (kpad_ * wk_ * cpad_) * es, kSlotParamGrad);
      convBackwardFilter (ctx (), t, shape_, xcl_.data (), dycl, g, 0.f);
      // [kpad, k..., cpad] -> [K, C, k...]
      void* compact = grow (wgrad_, static_cast<std::size_t> (weight_.data.numel ()) * es);
      if (fold_)
        foldTapsBack (stream (), t, fw_, g, compact, 0.f);
      else
        fromChannelsLast (stream (), t, num_output_, c_, ksz_, cpad_, g, compact);
      accumulateParamGrad (stream (), storage_, compact, weight_.diff);
      if (pd[0]) {
        void* dxcl = ctx ().workspace (static_cast<std::size_t> (n_ * spx_ * cpad_) * es, kSlotConvIn);
        convBackwardData (ctx (), t, shape_, dycl, weights (), dxcl, 0.f);
        void* dx = mptr (bottom[0]->diff, storage_, w);
        if (fold_)
          foldTapsBack (stream (), t, fx_, dxcl, dx, 0.f);
        else
          fromChannelsLast (stream (), t, n_, c_, sp_in_, cpad_, dxcl, dx);
      }
      return;
    }
    // padded: the forward's padded copy of x is still in xpad_
    const void* x = padded () ? xpad_.data () : cptr (bottom[0]->data, storage_, w);
    if (storage_ == DType::Float32 && !padded ())
      convBackwardFilter (ctx (), t, shape_, x, dy, weight_.diff.raw (), 1.f);
    else {
      void* g = ctx ().workspace (static_cast<std::size_t> (num_output_ * cpad_ * ksz_) * es, kSlotParamGrad);
      convBackwardFilter (ctx (), t, shape_, x, dy, g, 0.f);
      if (padded ()) { // keep the real input channels: [K, cpad, k] -> [K, C, k]
        void* compact = grow (wgrad_, static_cast<std::size_t> (weight_.data.numel ()) * es);
        copy2D (stream (), compact, static_cast<std::size_t> (c_ * ksz_) * es, g,
                static_cast<std::size_t> (cpad_ * ksz_) * es, static_cast<std::size_t> (c_ * ksz_) * es,
                static_cast<std::size_t> (num_output_));
        g = compact;
      }
      accumulateParamGrad (stream (), storage_, g, weight_.diff);
    }
    if (pd[0]) {
      void* dx = mptr (bottom[0]->diff, storage_, w);
      if (!padded ())
        convBackwardData (ctx (), t, shape_, dy, weights (), dx, 0.f);
      else {
        void* dxp = grow (dxpad_, static_cast<std::size_t> (n_ * cpad_ * sp_in_) * es);
        convBackwardData (ctx (), t, shape_, dy, weights (), dxp, 0.f);
        copy2D (stream (), dx, static_cast<std::size_t> (c_ * sp_in_) * es, dxp,
                static_cast<std::size_t> (cpad_ * sp_in_) * es, static_cast<std::size_t> (c_ * sp_in_) * es,
                static_cast<std::size_t> (n_));
      }
    }
  }
  std::size_t
  workspaceBytes () const override
  {
    return wcast_.bytes () + bcast_.bytes () + wpad_.bytes () + bpad_.bytes () + xpad_.bytes () + dxpad_.bytes ()
           + wgrad_.bytes () + xcl_.bytes ();
  }

private:
  bool
  padded () const
  {
    return cpad_ != c_;
  }
  /** NCDHW path: [outer, c, inner] -> zero-padded [outer, cpad, inner] in \a buf. */
  const void*
  pad (const void* src, std::int64_t c, std::int64_t inner, std::int64_t outer, gpu::DeviceBuffer& buf)
  {
    const std::size_t es = dtypeSize (storage_);
    void* d = grow (buf, static_cast<std::size_t> (outer * cpad_ * inner) * es);
    fill (stream (), elem (storage_), d, outer * cpad_ * inner, 0.f);
    copy2D (stream (), d, static_cast<std::size_t> (cpad_ * inner) * es, src, static_cast<std::size_t> (c * inner) * es,
            static_cast<std::size_t> (c * inner) * es, static_cast<std::size_t> (outer));
    return d;
  }
  /** The weights in the storage dtype, as the convolution takes them: [K, cpad, k...] (NCDHW path) or
   * [kpad, k..., cpad] (channels last), padded entries zero. */
  const void*
  weights ()
  {
    const void* wt = paramAs (stream (), weight_.data, storage_, wcast_);
    const ElemType t = elem (storage_);
    if (cl_) {
      const std::size_t es = dtypeSize (storage_);
      void* d = grow (wpad_, static_cast<std::size_t> (kpad_ * wk_ * cpad_) * es);
      if (fold_)
        unfoldTaps (stream (), t, fw_, wt, d);
      else
        toChannelsLast (stream (), t, num_output_, c_, ksz_, cpad_, wt, d);
      if (kpad_ > num_output_)
        fill (stream (), t, static_cast<char*> (d) + static_cast<std::size_t> (num_output_ * wk_ * cpad_) * es,
              (kpad_ - num_output_) * wk_ * cpad_, 0.f);
      return d;
    }
    if (!padded ())
      return wt;
    return pad (wt, c_, ksz_, num_output_, wpad_);
  }
  /** The bias in the storage dtype, zero-padded to kpad. */
  const void*
  bias ()
  {
    const void* b = paramAs (stream (), bias_blob_.data, storage_, bcast_);
    if (kpad_ == num_output_)
      return b;
    const std::size_t es = dtypeSize (storage_);
    void* d = grow (bpad_, static_cast<std::size_t> (kpad_) * es);
    fill (stream (), elem (storage_), d, kpad_, 0.f);
    copyDeviceToDevice (stream (), d, b, static_cast<std::size_t> (num_output_) * es);
    return d;
  }

  ConvShape shape_;
  bool cl_ = false;
  std::int64_t cpad_ = 0, kpad_ = 0, sp_in_ = 1, sp_out_ = 1, ksz_ = 1;
  bool fold_ = false;
  FoldShape fx_, fw_; ///< tap folding of the input and of the weights (fold_)
  std::int64_t spx_ = 1,
               wk_ = 1; ///< spatial size of the convolution's input and its kernel size, as cuDNN sees them
  gpu::DeviceBuffer wcast_, bcast_, wpad_, bpad_, xpad_, dxpad_, wgrad_, xcl_;
};

// ------------------------------------------------------------------------------------------------
// InnerProduct
class CudaInnerProduct : public cpu::InnerProductBase, CudaLayerState
{
public:
  CudaInnerProduct (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : InnerProductBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    InnerProductBase::reshape (bottom, top);
    setTop (top[0], top[0]->data.shape (), storage_);
    paramToDevice (weight_);
    paramToDevice (bias_blob_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaInnerProduct::forward");
    const void* x = cptr (bottom[0]->data, storage_, w);
    const void* wt = paramAs (stream (), weight_.data, storage_, wcast_);
    const void* b = bias_ ? paramAs (stream (), bias_blob_.data, storage_, bcast_) : nullptr;
    // y[N, O] = x[N, K] W[O, K]^T (+ b, ReLU in the cuBLASLt epilogue)
    gemm (ctx (), elem (storage_), false, true, n_, num_output_, k_, 1.f, x, wt, 0.f, mptr (top[0]->data, storage_, w),
          b, relu_);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaInnerProduct::backward");
    const ElemType t = elem (storage_);
    void* dy = mptr (top[0]->diff, storage_, w);
    if (relu_)
      reluBackward (stream (), t, top[0]->data.numel (), cptr (top[0]->data, storage_, w), dy, dy, 0.f);
    const void* x = cptr (bottom[0]->data, storage_, w);
    // dW[O, K] += dy[N, O]^T x[N, K]
    if (storage_ == DType::Float32)
      gemm (ctx (), t, true, false, num_output_, k_, n_, 1.f, dy, x, 1.f, weight_.diff.raw ());
    else {
      void* g
          = ctx ().workspace (static_cast<std::size_t> (weight_.data.numel ()) * dtypeSize (storage_), kSlotParamGrad);
      gemm (ctx (), t, true, false, num_output_, k_, n_, 1.f, dy, x, 0.f, g);
      accumulateParamGrad (stream (), storage_, g, weight_.diff);
    }
    if (bias_)
      biasBackward (ctx (), t, n_, num_output_, 1, dy, static_cast<float*> (bias_blob_.diff.raw ()), 1.f);
    // dx[N, K] = dy[N, O] W[O, K]
    if (pd[0])
      gemm (ctx (), t, false, false, n_, k_, num_output_, 1.f, dy, paramAs (stream (), weight_.data, storage_, wcast_),
            0.f, mptr (bottom[0]->diff, storage_, w));
  }
  std::size_t
  workspaceBytes () const override
  {
    return wcast_.bytes () + bcast_.bytes ();
  }

private:
  gpu::DeviceBuffer wcast_, bcast_;
};

// ------------------------------------------------------------------------------------------------ Pool
class CudaPool : public cpu::PoolBase, CudaLayerState
{
public:
  CudaPool (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : PoolBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    PoolBase::reshape (bottom, top);
    setTop (top[0], top[0]->data.shape (), storage_);
    const int off = 3 - spatial_;
    shape_.nd = spatial_;
    shape_.planes = n_ * c_;
    for (int i = 0; i < spatial_; ++i) {
      shape_.in[i] = in_[off + i];
      shape_.out[i] = out_[off + i];
      shape_.kernel[i] = k_[off + i];
      shape_.stride[i] = s_[off + i];
      shape_.pad[i] = p_[off + i];
    }
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaPool::forward");
    std::int32_t* arg = nullptr;
    if (phase_ == Phase::Train)
      arg = static_cast<std::int32_t*> (grow (argmax_, static_cast<std::size_t> (top[0]->data.numel ()) * 4));
    maxPoolForward (stream (), elem (storage_), shape_, cptr (bottom[0]->data, storage_, w),
                    mptr (top[0]->data, storage_, w), arg);
    have_argmax_ = arg != nullptr;
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaPool::backward");
    if (!pd[0])
      return;
    if (!have_argmax_)
      throw InvalidInput (w + "backward without a forward in the train phase");
    maxPoolBackward (stream (), elem (storage_), shape_, cptr (top[0]->diff, storage_, w),
                     static_cast<const std::int32_t*> (argmax_.data ()), mptr (bottom[0]->diff, storage_, w), 0.f);
  }
  std::size_t
  workspaceBytes () const override
  {
    return argmax_.bytes ();
  }

private:
  PoolShape shape_;
  gpu::DeviceBuffer argmax_;
  bool have_argmax_ = false;
};

// ------------------------------------------------------------------------------------------------ ReLU
class CudaReLU : public Layer, CudaLayerState
{
public:
  CudaReLU (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : Layer (s), CudaLayerState (storage, std::move (ctx))
  {
    slope_ = param::getFloat (spec_.params, "negative_slope", 0.f, where ("ReLU::ReLU"));
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    param::checkCounts (bottom, top, 1, 1, 1, where ("ReLU::reshape"));
    setTop (top[0], bottom[0]->data.shape (), storage_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaReLU::forward");
    reluForward (stream (), elem (storage_), top[0]->data.numel (), cptr (bottom[0]->data, storage_, w),
                 mptr (top[0]->data, storage_, w), slope_);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    const std::string w = where ("CudaReLU::backward");
    reluBackward (stream (), elem (storage_), top[0]->data.numel (), cptr (bottom[0]->data, storage_, w),
                  cptr (top[0]->diff, storage_, w), mptr (bottom[0]->diff, storage_, w), 0.f, slope_);
  }

private:
  float slope_ = 0.f;
};

// ------------------------------------------------------------------------------------------------ Dropout
class CudaDropout : public Layer, CudaLayerState
{
public:
  CudaDropout (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : Layer (s), CudaLayerState (storage, std::move (ctx))
  {
    const std::string w = where ("Dropout::Dropout");
    ratio_ = param::getFloat (spec_.params, "ratio", 0.5f, w);
    if (!(ratio_ >= 0.f && ratio_ < 1.f))
      throw InvalidInput (w + "\"ratio\" must be in [0, 1)");
    seed_ = static_cast<std::uint64_t> (
        param::getInt (spec_.params, "seed", 1, 0, std::numeric_limits<std::int64_t>::max (), w));
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    param::checkCounts (bottom, top, 1, 1, 1, where ("Dropout::reshape"));
    setTop (top[0], bottom[0]->data.shape (), storage_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaDropout::forward");
    const std::int64_t n = top[0]->data.numel ();
    const void* x = cptr (bottom[0]->data, storage_, w);
    void* y = mptr (top[0]->data, storage_, w);
    if (phase_ == Phase::Test || ratio_ == 0.f) {
      copyDeviceToDevice (stream (), y, x, static_cast<std::size_t> (n) * dtypeSize (storage_));
      masked_ = false;
      return;
    }
    // one counter-based stream per call: the mask is a hash of (call seed, index), regenerated in backward
    call_seed_ = seed_ * 0x9E3779B97F4A7C15ull + (++calls_);
    dropoutForward (stream (), elem (storage_), n, ratio_, call_seed_, x, y);
    masked_ = true;
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    const std::string w = where ("CudaDropout::backward");
    const std::int64_t n = top[0]->data.numel ();
    const void* dy = cptr (top[0]->diff, storage_, w);
    void* dx = mptr (bottom[0]->diff, storage_, w);
    if (!masked_)
      copyDeviceToDevice (stream (), dx, dy, static_cast<std::size_t> (n) * dtypeSize (storage_));
    else
      dropoutBackward (stream (), elem (storage_), n, ratio_, call_seed_, dy, dx, 0.f);
  }
  void
  setSeed (std::uint64_t seed) override
  {
    seed_ = seed;
    calls_ = 0;
  }
  nlohmann::json
  state () const override
  {
    return nlohmann::json{{"seed", seed_}, {"calls", calls_}};
  }
  void
  setState (const nlohmann::json& s) override
  {
    const std::string w = where ("Dropout::setState");
    if (!s.is_object () || !s.contains ("seed") || !s.contains ("calls") || !s.at ("seed").is_number_unsigned ()
        || !s.at ("calls").is_number_unsigned ())
      throw InvalidInput (w + "state needs unsigned \"seed\" and \"calls\" (a CUDA Dropout state)");
    seed_ = s.at ("seed").get<std::uint64_t> ();
    calls_ = s.at ("calls").get<std::uint64_t> ();
  }

private:
  float ratio_ = 0.5f;
  std::uint64_t seed_ = 1, calls_ = 0, call_seed_ = 0;
  bool masked_ = false;
};

// ------------------------------------------------------------------------------------------------ Concat
class CudaConcat : public cpu::ConcatBase, CudaLayerState
{
public:
  CudaConcat (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : ConcatBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    setTop (top[0], concatShape (bottom, top), storage_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    run (bottom, top, {}, true);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    run (bottom, top, pd, false);
  }

private:
  // each bottom is a [outer, chunk] block of the top's [outer, tdim * inner] rows: one strided 2D copy
  void
  run (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top, const std::vector<bool>& pd, bool fwd)
  {
    const std::string w = where (fwd ? "CudaConcat::forward" : "CudaConcat::backward");
    const Shape& ts = top[0]->data.shape ();
    std::int64_t outer = 1, inner = 1;
    for (int i = 0; i < ax_; ++i)
      outer *= ts[static_cast<std::size_t> (i)];
    for (std::size_t i = static_cast<std::size_t> (ax_) + 1; i < ts.size (); ++i)
      inner *= ts[i];
    const std::size_t es = dtypeSize (storage_);
    const std::size_t trow = static_cast<std::size_t> (ts[static_cast<std::size_t> (ax_)] * inner) * es;
    std::int64_t off = 0;
    for (std::size_t b = 0; b < bottom.size (); ++b) {
      const std::int64_t bd = bottom[b]->data.dim (ax_);
      const std::size_t brow = static_cast<std::size_t> (bd * inner) * es;
      if (fwd) {
        char* t = static_cast<char*> (mptr (top[0]->data, storage_, w));
        copy2D (stream (), t + static_cast<std::size_t> (off * inner) * es, trow, cptr (bottom[b]->data, storage_, w),
                brow, brow, static_cast<std::size_t> (outer));
      } else if (pd[b]) {
        const char* t = static_cast<const char*> (cptr (top[0]->diff, storage_, w));
        copy2D (stream (), mptr (bottom[b]->diff, storage_, w), brow, t + static_cast<std::size_t> (off * inner) * es,
                trow, brow, static_cast<std::size_t> (outer));
      }
      off += bd;
    }
  }
};

// ------------------------------------------------------------------------------------------------ Split
class CudaSplit : public Layer, CudaLayerState
{
public:
  CudaSplit (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : Layer (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    param::checkCounts (bottom, top, 1, 1, static_cast<int> (top.size ()), where ("Split::reshape"));
    for (Blob* t : top)
      setTop (t, bottom[0]->data.shape (), storage_);
  }
  int
  aliasedBottom () const override
  {
    return 0;
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    for (Blob* t : top)
      t->data = bottom[0]->data.view (bottom[0]->data.shape ());
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    const std::string w = where ("CudaSplit::backward");
    const std::int64_t n = bottom[0]->data.numel ();
    void* dx = mptr (bottom[0]->diff, storage_, w);
    copyDeviceToDevice (stream (), dx, cptr (top[0]->diff, storage_, w),
                        static_cast<std::size_t> (n) * dtypeSize (storage_));
    for (std::size_t t = 1; t < top.size (); ++t)
      axpby (stream (), elem (storage_), n, 1.f, cptr (top[t]->diff, storage_, w), 1.f, dx);
  }

private:
};

// ------------------------------------------------------------------------------------------------ ROIPooling
class CudaROIPooling : public cpu::ROIPoolingBase, CudaLayerState
{
public:
  CudaROIPooling (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : ROIPoolingBase (s), CudaLayerState (storage, std::move (ctx))
  {
    shape_.pooled_h = ph_;
    shape_.pooled_w = pw_;
    shape_.spatial_scale = scale_;
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    setTop (top[0], pooledShape (bottom, top), storage_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaROIPooling::forward");
    const Shape& f = bottom[0]->data.shape ();
    shape_.batch = f[0];
    shape_.channels = f[1];
    shape_.height = f[2];
    shape_.width = f[3];
    shape_.rois = bottom[1]->data.dim (0);
    // the boxes are few: validate on the host (same rules as the CPU layer), keep an fp32 device copy
    const std::vector<float> h = bottom[1]->data.toVector ();
    for (std::int64_t r = 0; r < shape_.rois; ++r) {
      const float* roi = h.data () + r * 5;
      for (int i = 0; i < 5; ++i)
        if (!std::isfinite (roi[i]))
          throw InvalidInput (w + "roi " + std::to_string (r) + " is not finite");
      if (roi[0] < 0.f || roi[0] >= static_cast<float> (shape_.batch) || roi[0] != std::floor (roi[0]))
        throw InvalidInput (w + "roi " + std::to_string (r) + " has batch index " + std::to_string (roi[0])
                            + " outside [0, " + std::to_string (shape_.batch) + ")");
    }
    rois_ = Tensor ({shape_.rois, 5}, DType::Float32, Device::CUDA);
    if (shape_.rois > 0)
      copyToDevice (stream (), rois_.raw (), h.data (), h.size () * sizeof (float));
    std::int32_t* arg = static_cast<std::int32_t*> (
        grow (argmax_, static_cast<std::size_t> (std::max<std::int64_t> (top[0]->data.numel (), 1)) * 4));
    roiPoolForward (stream (), elem (storage_), shape_, cptr (bottom[0]->data, storage_, w),
                    static_cast<const float*> (rois_.raw ()), mptr (top[0]->data, storage_, w), arg);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaROIPooling::backward");
    if (pd.size () > 1 && pd[1])
      bottom[1]->diff.zero (); // no gradient w.r.t. the box coordinates (as in Fast R-CNN)
    if (!pd[0])
      return;
    roiPoolBackward (ctx (), elem (storage_), shape_, cptr (top[0]->diff, storage_, w),
                     static_cast<const float*> (rois_.raw ()), static_cast<const std::int32_t*> (argmax_.data ()),
                     mptr (bottom[0]->diff, storage_, w), 0.f);
  }
  std::size_t
  workspaceBytes () const override
  {
    return argmax_.bytes () + rois_.bytes ();
  }

private:
  RoiPoolShape shape_;
  Tensor rois_;
  gpu::DeviceBuffer argmax_;
};

// ------------------------------------------------------------------------------------------------ losses
class CudaSoftmaxWithLoss : public cpu::SoftmaxLossBase, CudaLayerState
{
public:
  CudaSoftmaxWithLoss (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : SoftmaxLossBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    top[0]->data.resize ({1}, DType::Float32, Device::CUDA);
    if (top.size () == 2)
      setTop (top[1], bottom[0]->data.shape (), storage_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaSoftmaxWithLoss::forward");
    const DType aux = bottom[1]->data.dtype ();
    labels_ = onDevice (bottom[1]->data, aux);
    weights_ = bottom.size () == 3 ? onDevice (bottom[2]->data, aux) : Tensor ();
    prob_.resize (bottom[0]->data.shape (), DType::Float32, Device::CUDA);
    const SoftmaxLossSums r = softmaxLossForward (
        ctx (), elem (storage_), outer_, classes_, inner_, cptr (bottom[0]->data, storage_, w), elem (aux),
        labels_.raw (), weights_.empty () ? nullptr : weights_.raw (), ignore_, static_cast<float*> (prob_.raw ()));
    norm_value_ = cpu::lossNormalizer (norm_, r.valid, static_cast<double> (outer_), r.weight);
    writeLoss (stream (), top[0], static_cast<float> (norm_value_ > 0 ? r.loss / norm_value_ : 0.0));
    if (top.size () == 2)
      cast (stream (), ElemType::F32, prob_.raw (), elem (storage_), mptr (top[1]->data, storage_, w), prob_.numel ());
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaSoftmaxWithLoss::backward");
    for (std::size_t b = 1; b < bottom.size (); ++b)
      if (pd[b])
        bottom[b]->diff.zero ();
    if (!pd[0])
      return;
    const float scale = norm_value_ > 0 ? static_cast<float> (lossWeight (*top[0]) / norm_value_) : 0.f;
    softmaxLossBackward (stream (), elem (storage_), outer_, classes_, inner_, static_cast<const float*> (prob_.raw ()),
                         elem (labels_.dtype ()), labels_.raw (), weights_.empty () ? nullptr : weights_.raw (),
                         ignore_, scale, mptr (bottom[0]->diff, storage_, w), 0.f);
  }
  std::size_t
  workspaceBytes () const override
  {
    return prob_.bytes ();
  }

private:
  Tensor prob_, labels_, weights_;
};

class CudaSmoothL1Loss : public cpu::SmoothL1LossBase, CudaLayerState
{
public:
  CudaSmoothL1Loss (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : SmoothL1LossBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    top[0]->data.resize ({1}, DType::Float32, Device::CUDA);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaSmoothL1Loss::forward");
    const DType aux = bottom[1]->data.dtype ();
    target_ = onDevice (bottom[1]->data, aux);
    weights_ = bottom.size () == 3 ? onDevice (bottom[2]->data, aux) : Tensor ();
    const std::int64_t n = bottom[0]->data.numel ();
    const SmoothL1Sums r = smoothL1Forward (ctx (), elem (storage_), n, cptr (bottom[0]->data, storage_, w), elem (aux),
                                            target_.raw (), weights_.empty () ? nullptr : weights_.raw (), sigma_);
    norm_value_ = cpu::lossNormalizer (norm_, r.nonzero, static_cast<double> (bottom[0]->data.dim (0)), r.weight);
    writeLoss (stream (), top[0], static_cast<float> (norm_value_ > 0 ? r.loss / norm_value_ : 0.0));
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaSmoothL1Loss::backward");
    if (bottom.size () == 3 && pd[2])
      bottom[2]->diff.zero ();
    const float scale = norm_value_ > 0 ? static_cast<float> (lossWeight (*top[0]) / norm_value_) : 0.f;
    void* dx = pd[0] ? mptr (bottom[0]->diff, storage_, w) : nullptr;
    void* dt = nullptr;
    if (pd[1]) {
      if (bottom[1]->diff.dtype () != target_.dtype () || bottom[1]->diff.device () != Device::CUDA)
        throw InvalidInput (w + "target diff must be a CUDA tensor of the target's dtype");
      dt = bottom[1]->diff.raw ();
    }
    if (!dx && !dt)
      return;
    smoothL1Backward (stream (), elem (storage_), bottom[0]->data.numel (), cptr (bottom[0]->data, storage_, w),
                      elem (target_.dtype ()), target_.raw (), weights_.empty () ? nullptr : weights_.raw (), sigma_,
                      scale, dx, dt);
  }

private:
  Tensor target_, weights_;
};

// ------------------------------------------------------------------------------------------------ backend
class CUDABackend : public Backend
{
public:
  CUDABackend (DType storage, gpu::Context::Ptr ctx) : storage_ (storage), ctx_ (std::move (ctx)) {}
  Device
  device () const override
  {
    return Device::CUDA;
  }
  DType
  storage () const override
  {
    return storage_;
  }
  std::string
  name () const override
  {
    return std::string ("cuda-cudnn (") + toString (storage_) + ", device " + std::to_string (ctx_->device ()) + ")";
  }
  std::vector<std::string>
  layerTypes () const override
  {
    return {"Conv",   "Pool",  "ReLU",       "InnerProduct",    "Dropout",
            "Concat", "Split", "ROIPooling", "SoftmaxWithLoss", "SmoothL1Loss"};
  }
  Layer::Ptr
  createLayer (const LayerSpec& s) override
  {
    const std::string& t = s.type;
    if (t == "Conv")
      return std::make_shared<CudaConv> (s, storage_, ctx_);
    if (t == "Pool")
      return std::make_shared<CudaPool> (s, storage_, ctx_);
    if (t == "InnerProduct")
      return std::make_shared<CudaInnerProduct> (s, storage_, ctx_);
    if (t == "ReLU")
      return std::make_shared<CudaReLU> (s, storage_, ctx_);
    if (t == "Dropout")
      return std::make_shared<CudaDropout> (s, storage_, ctx_);
    if (t == "Concat")
      return std::make_shared<CudaConcat> (s, storage_, ctx_);
    if (t == "Split")
      return std::make_shared<CudaSplit> (s, storage_, ctx_);
    if (t == "ROIPooling")
      return std::make_shared<CudaROIPooling> (s, storage_, ctx_);
    if (t == "SoftmaxWithLoss")
      return std::make_shared<CudaSoftmaxWithLoss> (s, storage_, ctx_);
    if (t == "SmoothL1Loss")
      return std::make_shared<CudaSmoothL1Loss> (s, storage_, ctx_);
    DSS_THROW (InvalidInput, "pcl::dss::CUDABackend::createLayer", "layer '" + s.name + "': unknown type '" + t + "'");
  }
  void
  synchronize () override
  {
    ctx_->synchronize ("pcl::dss::CUDABackend::synchronize");
  }
  std::size_t
  workspaceBytes () const override
  {
    return ctx_->workspaceBytes ();
  }
  gpu::Context::Ptr
  context () const
  {
    return ctx_;
  }

private:
  DType storage_;
  gpu::Context::Ptr ctx_;
};

} // namespace
} // namespace cuda

Backend::Ptr
makeCUDABackend (DType storage, gpu::Context::Ptr ctx)
{
  const char* fn = "pcl::dss::makeCUDABackend";
  if (!ctx) {
    if (!gpu::deviceAvailable ())
      DSS_THROW (InvalidInput, fn, "no CUDA device is usable");
    ctx = gpu::Context::create ();
  }
  // Tensors allocate on the current device: make it the context's
  gpu::checkCuda (cudaSetDevice (ctx->device ()), fn, "cudaSetDevice");
  return std::make_shared<cuda::CUDABackend> (storage, std::move (ctx));
}

gpu::Context::Ptr
cudaBackendContext (const Backend& backend)
{
  const auto* b = dynamic_cast<const cuda::CUDABackend*> (&backend);
  return b ? b->context () : nullptr;
}

bool
cudaBackendBuilt ()
{
  return true;
}

} // namespace dss
} // namespace pcl
