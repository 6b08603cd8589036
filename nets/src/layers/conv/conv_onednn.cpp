/*
 * pcl_dss: Conv on oneDNN (fp32): channel-blocked direct kernels, the ReLU fused as a post-op; see cpu/onednn_common.h
 * for the layouts. SPDX-License-Identifier: BSD-3-Clause
 */
#ifdef DSS_NETS_WITH_ONEDNN

#include "cpu/onednn_common.h"
#include "layers/conv/conv.h"

#include <map>
#include <unordered_map>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

using namespace onednn;

class DnnlConv : public DnnlLayer<layers::ConvBase, true>
{
public:
  using DnnlLayer::DnnlLayer;

  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    DnnlContext& c = *ctx_;
    void* in = bottom[0]->data.raw ();
    Prims& p = prims (bottom[0]->data);
    try {
      void* src = toLayout (c, *ws_, p.src_r, kSrc, in);
      void* wei = toLayout (c, *ws_, p.wei_r, kWei, weight_.data.raw ());
      void* out = top[0]->data.raw ();
      // a native top gets the primitive's own layout when it fits the blob's storage (channel padding may not)
      const bool direct
          = native_top_ && phase_ == Phase::Test && p.fwd.dst_desc ().get_size () <= top[0]->data.bytes ();
      void* dst = (p.dst_r.needed () && !direct) ? ws_->get (kDst, p.fwd.dst_desc ().get_size ()) : out;
      std::unordered_map<int, memory> args{{DNNL_ARG_SRC, memory (p.fwd.src_desc (), c.eng, src)},
                                           {DNNL_ARG_WEIGHTS, memory (p.fwd.weights_desc (), c.eng, wei)},
                                           {DNNL_ARG_DST, memory (p.fwd.dst_desc (), c.eng, dst)}};
      if (bias_)
        args.emplace (DNNL_ARG_BIAS, memory (p.fwd.bias_desc (), c.eng, bias_blob_.data.raw ()));
      const auto sp = p.fwd.scratchpad_desc ();
      if (sp.get_size () > 0)
        args.emplace (DNNL_ARG_SCRATCHPAD, memory (sp, c.eng, ws_->get (kScratch, sp.get_size ())));
      p.fwd_prim.execute (c.strm, args);
      if (p.dst_r.needed () && !direct)
        runReo (c, p.dst_r, dst, out);
      c.strm.wait ();
      if (native_top_)
        recordLayout (top[0]->data, direct ? p.fwd.dst_desc () : p.dst_plain);
    } catch (const dnnl::error& e) {
      throw InvalidInput (where ("Conv::forward") + dnnlWhy (e));
    }
  }

  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    Prims& p = prims (bottom[0]->data);
    DnnlContext& c = *ctx_;
    try {
      buildBackward (p);
      void* dy = top[0]->diff.raw ();
      if (relu_) {
        float* m = static_cast<float*> (ws_->get (kMasked, top[0]->data.bytes ()));
        reluMask (cfp (top[0]->data), cfp (top[0]->diff), m, top[0]->data.numel ());
        dy = m;
      }
      // weights and bias gradients, accumulated into the params' diffs
      {
        auto& b = *p.bwd_w;
        void* src = toLayout (c, *ws_, p.bw_src_r, kSrc, bottom[0]->data.raw ());
        void* ddst = toLayout (c, *ws_, p.bw_ddst_r, kDiffDst, dy);
        void* dwei = ws_->get (kDiffWei, b.diff_weights_desc ().get_size ());
        std::unordered_map<int, memory> args{{DNNL_ARG_SRC, memory (b.src_desc (), c.eng, src)},
                                             {DNNL_ARG_DIFF_DST, memory (b.diff_dst_desc (), c.eng, ddst)},
                                             {DNNL_ARG_DIFF_WEIGHTS, memory (b.diff_weights_desc (), c.eng, dwei)}};
        float* dbias = nullptr;
        if (bias_) {
          dbias = static_cast<float*> (ws_->get (kDiffBias, static_cast<std::size_t> (num_output_) * sizeof (float)));
          args.emplace (DNNL_ARG_DIFF_BIAS, memory (b.diff_bias_desc (), c.eng, dbias));
        }
        const auto sp = b.scratchpad_desc ();
        if (sp.get_size () > 0)
          args.emplace (DNNL_ARG_SCRATCHPAD, memory (sp, c.eng, ws_->get (kScratch, sp.get_size ())));
        p.bwd_w_prim->execute (c.strm, args);
        runReo (c, p.bw_dwei_r, dwei, weight_.diff.raw ());
        c.strm.wait ();
        if (dbias) {
          float* db = fp (bias_blob_.diff);
          for (std::int64_t o = 0; o < num_output_; ++o)
            db[o] += dbias[o];
        }
      }
      if (pd[0]) {
        auto& b = *p.bwd_d;
        void* ddst = toLayout (c, *ws_, p.bd_ddst_r, kDiffDst, dy);
        void* wei = toLayout (c, *ws_, p.bd_wei_r, kWei, weight_.data.raw ());
        void* dsrc
            = p.bd_dsrc_r.needed () ? ws_->get (kDiffSrc, b.diff_src_desc ().get_size ()) : bottom[0]->diff.raw ();
        std::unordered_map<int, memory> args{{DNNL_ARG_DIFF_DST, memory (b.diff_dst_desc (), c.eng, ddst)},
                                             {DNNL_ARG_WEIGHTS, memory (b.weights_desc (), c.eng, wei)},
                                             {DNNL_ARG_DIFF_SRC, memory (b.diff_src_desc (), c.eng, dsrc)}};
        const auto sp = b.scratchpad_desc ();
        if (sp.get_size () > 0)
          args.emplace (DNNL_ARG_SCRATCHPAD, memory (sp, c.eng, ws_->get (kScratch, sp.get_size ())));
        p.bwd_d_prim->execute (c.strm, args);
        if (p.bd_dsrc_r.needed ())
          runReo (c, p.bd_dsrc_r, dsrc, bottom[0]->diff.raw ());
        c.strm.wait ();
      }
    } catch (const dnnl::error& e) {
      throw InvalidInput (where ("Conv::backward") + dnnlWhy (e));
    }
  }

  std::size_t
  workspaceBytes () const override
  {
    return 0; // scratch lives in the backend's workspace
  }

private:
  struct Prims
  {
    memory::desc src_plain, dst_plain, wei_plain, bias_md;
    memory::dims strides, pl, pr;
    dnnl::convolution_forward::primitive_desc fwd;
    dnnl::convolution_forward fwd_prim;
    Reo src_r, wei_r, dst_r;
    std::optional<dnnl::convolution_backward_weights::primitive_desc> bwd_w;
    std::optional<dnnl::convolution_backward_weights> bwd_w_prim;
    std::optional<dnnl::convolution_backward_data::primitive_desc> bwd_d;
    std::optional<dnnl::convolution_backward_data> bwd_d_prim;
    Reo bw_src_r, bw_ddst_r, bw_dwei_r, bd_ddst_r, bd_wei_r, bd_dsrc_r;
  };

  /** The primitives for the current shape and phase and the layout of the input at \a in. */
  Prims&
  prims (const Tensor& in)
  {
    DnnlContext& c = *ctx_;
    const memory::dims sdims (in_shape_.begin (), in_shape_.end ());
    const memory::desc src_in = incomingMd (in, sdims, native_bottom_ && phase_ == Phase::Test);
    const bool train = phase_ == Phase::Train;
    for (auto& e : cache_)
      if (e.shape == in_shape_ && e.train == train && e.src_in == src_in)
        return e.prims;
    try {
      Prims p;
      memory::dims sd (in_shape_.begin (), in_shape_.end ());
      memory::dims dd{n_, num_output_}, wd{num_output_, c_};
      const int off = 3 - spatial_;
      for (int i = off; i < 3; ++i) {
        dd.push_back (out_[i]);
        wd.push_back (k_[i]);
        p.strides.push_back (s_[i]);
        p.pl.push_back (p_[i]);
        p.pr.push_back ((out_[i] - 1) * s_[i] + k_[i] - in_[i] - p_[i]);
      }
      p.src_plain = plainMd (sd);
      p.dst_plain = plainMd (dd);
      p.wei_plain = plainMd (wd);
      p.bias_md = plainMd ({num_output_});
      const auto prop = phase_ == Phase::Train ? dnnl::prop_kind::forward_training : dnnl::prop_kind::forward_inference;
      dnnl::primitive_attr attr;
      attr.set_scratchpad_mode (dnnl::scratchpad_mode::user);
      if (relu_) {
        dnnl::post_ops po;
        po.append_eltwise (1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);
        attr.set_post_ops (po);
      }
      auto make = [&] (const memory::desc& s, const memory::desc& dst) {
        auto d = bias_ ? dnnl::convolution_forward::desc (prop, dnnl::algorithm::convolution_direct, s, anyMd (wd),
                                                          p.bias_md, dst, p.strides, p.pl, p.pr)
                       : dnnl::convolution_forward::desc (prop, dnnl::algorithm::convolution_direct, s, anyMd (wd), dst,
                                                          p.strides, p.pl, p.pr);
        return dnnl::convolution_forward::primitive_desc (d, attr, c.eng);
      };
      // channel-blocked src (plain when the channels are few, as for a 3-channel TSDF: the first-layer kernels
      // read that) and dst; oneDNN's choice ("any") where that has no optimised kernel (only the reference one)
      bool fixed = true;
      try {
        p.fwd = make (c_ % 16 == 0 || c_ > 8 ? blockedMd (sd) : p.src_plain, blockedMd (dd));
      } catch (const dnnl::error&) {
        fixed = false;
      }
      if (!fixed || std::string (p.fwd.impl_info_str ()).rfind ("ref", 0) == 0)
        p.fwd = make (anyMd (sd), anyMd (dd));
      p.fwd_prim = dnnl::convolution_forward (p.fwd);
      p.src_r = makeReo (c, src_in, p.fwd.src_desc ());
      p.wei_r = makeReo (c, p.wei_plain, p.fwd.weights_desc ());
      p.dst_r = makeReo (c, p.fwd.dst_desc (), p.dst_plain);
      impl_ = p.fwd.impl_info_str ();
      cache_.push_back ({in_shape_, train, src_in, std::move (p)});
      return cache_.back ().prims;
    } catch (const dnnl::error& e) {
      throw InvalidInput (where ("Conv::forward") + dnnlWhy (e));
    }
  }

  void
  buildBackward (Prims& p)
  {
    if (p.bwd_w)
      return;
    DnnlContext& c = *ctx_;
    dnnl::primitive_attr attr;
    attr.set_scratchpad_mode (dnnl::scratchpad_mode::user);
    const auto& sd = p.src_plain.dims ();
    const auto& dd = p.dst_plain.dims ();
    const auto& wd = p.wei_plain.dims ();
    auto bw = bias_
                  ? dnnl::convolution_backward_weights::desc (dnnl::algorithm::convolution_direct, anyMd (sd),
                                                              anyMd (wd), p.bias_md, anyMd (dd), p.strides, p.pl, p.pr)
                  : dnnl::convolution_backward_weights::desc (dnnl::algorithm::convolution_direct, anyMd (sd),
                                                              anyMd (wd), anyMd (dd), p.strides, p.pl, p.pr);
    p.bwd_w.emplace (bw, attr, c.eng, p.fwd);
    p.bwd_w_prim.emplace (*p.bwd_w);
    p.bw_src_r = makeReo (c, p.src_plain, p.bwd_w->src_desc ());
    p.bw_ddst_r = makeReo (c, p.dst_plain, p.bwd_w->diff_dst_desc ());
    p.bw_dwei_r = makeReo (c, p.bwd_w->diff_weights_desc (), p.wei_plain, true);
    dnnl::convolution_backward_data::desc bd (dnnl::algorithm::convolution_direct, anyMd (sd), anyMd (wd), anyMd (dd),
                                              p.strides, p.pl, p.pr);
    p.bwd_d.emplace (bd, attr, c.eng, p.fwd);
    p.bwd_d_prim.emplace (*p.bwd_d);
    p.bd_ddst_r = makeReo (c, p.dst_plain, p.bwd_d->diff_dst_desc ());
    p.bd_wei_r = makeReo (c, p.wei_plain, p.bwd_d->weights_desc ());
    p.bd_dsrc_r = makeReo (c, p.bwd_d->diff_src_desc (), p.src_plain);
  }

  struct Entry
  {
    Shape shape;
    bool train;
    memory::desc src_in;
    Prims prims;
  };
  std::deque<Entry> cache_; // deque: references stay valid while it grows
  std::string impl_;
};

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeConvOneDnn (const LayerSpec& spec, const cpu::LayerArgs& args)
{
  return std::make_shared<cpu::DnnlConv> (spec, args.dnnl, args.workspace);
}

} // namespace layers
} // namespace dss
} // namespace pcl

#endif // DSS_NETS_WITH_ONEDNN
