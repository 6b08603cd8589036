/*
 * pcl_dss: Conv on the GPU: cuDNN's graph API, channels-last copies with channel padding and tap folding for
 * 16-bit storage (cuda/cudnn_conv.cpp plans and runs the convolutions).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/conv/conv.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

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

class CudaConv : public layers::ConvBase, CudaLayerState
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

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeConvCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaConv> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
