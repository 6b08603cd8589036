/*
 * pcl_dss: Conv, max Pool and InnerProduct on oneDNN (fp32).
 *
 * Blobs are plain row-major (NC[D]HW) at the net's edges. Convolutions run on oneDNN's channel-blocked layout
 * (nC[d]hw16c: the jit:avx512_core / avx2 direct kernels, faster here than the channels-last brgemm kernels that
 * format "any" picks for inference), with the ReLU fused as a post-op. In Phase::Test the Net marks the blobs that
 * only Conv / Pool / Split layers read (Layer::setNativeLayout): those stay blocked from one layer to the next, so
 * a net like the RPN reorders its activations once on the way in and once per output, pools in the blocked layout,
 * and needs no second copy of its largest activation. The layout a producer left at an address is recorded in the
 * backend's DnnlContext, where its readers look it up. Weights are reordered on every forward (they may change
 * between passes; it costs well under 1% of a 3D conv). Primitives are cached per input shape, phase and input
 * layout.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#ifdef DSS_NETS_WITH_ONEDNN

#include "cpu/cpu_layers.h"

#include <oneapi/dnnl/dnnl.hpp>

#include <deque>
#include <map>
#include <unordered_map>
#include <optional>

namespace pcl {
namespace dss {
namespace cpu {

struct DnnlContext
{
  dnnl::engine eng{dnnl::engine::kind::cpu, 0};
  dnnl::stream strm{eng};
  /** Layout of the data that a layer with a native top left at an address (plain or blocked), read by the layers
   *  the Net marked as taking that blob natively. The Net guarantees that such a reader runs after the producer
   *  and before the storage is reused. */
  std::unordered_map<const void*, dnnl::memory::desc> layouts;
};

std::shared_ptr<DnnlContext>
makeDnnlContext ()
{
  return std::make_shared<DnnlContext> ();
}

namespace {

using dnnl::memory;
using tag = dnnl::memory::format_tag;
using dt = dnnl::memory::data_type;

enum Slot
{
  kSrc = 0,
  kDst,
  kWei,
  kScratch,
  kDiffDst,
  kDiffSrc,
  kDiffWei,
  kMasked,
  kDiffBias
};

tag
plainTag (std::size_t rank)
{
  switch (rank) {
  case 1:
    return tag::a;
  case 2:
    return tag::ab;
  case 3:
    return tag::abc;
  case 4:
    return tag::abcd;
  default:
    return tag::abcde;
  }
}

memory::desc
plainMd (const memory::dims& d)
{
  return memory::desc (d, dt::f32, plainTag (d.size ()));
}

memory::desc
anyMd (const memory::dims& d)
{
  return memory::desc (d, dt::f32, tag::any);
}

/** nC[d]hw16c: channels in blocks of 16 (zero-padded), the layout of oneDNN's direct conv and pool kernels. */
memory::desc
blockedMd (const memory::dims& d)
{
  return memory::desc (d, dt::f32, d.size () == 5 ? tag::aBcde16b : tag::aBcd16b);
}

/** Layout of a native bottom (recorded by its producer), or plain when none was recorded. */
memory::desc
incomingMd (const DnnlContext& c, const void* ptr, const memory::dims& d, bool native)
{
  if (native) {
    auto it = c.layouts.find (ptr);
    if (it != c.layouts.end () && it->second.dims () == d)
      return it->second;
  }
  return plainMd (d);
}

/** A reorder between two layouts (skipped when they are equal), optionally accumulating into the destination. */
struct Reo
{
  memory::desc from, to;
  std::optional<dnnl::reorder> prim;
  bool
  needed () const
  {
    return static_cast<bool> (prim);
  }
};

Reo
makeReo (const DnnlContext& c, const memory::desc& from, const memory::desc& to, bool accumulate = false)
{
  Reo r;
  r.from = from;
  r.to = to;
  if (from != to || accumulate) {
    dnnl::primitive_attr attr;
    if (accumulate) {
      dnnl::post_ops po;
      po.append_sum (1.f);
      attr.set_post_ops (po);
    }
    r.prim = dnnl::reorder (dnnl::reorder::primitive_desc (c.eng, from, c.eng, to, attr));
  }
  return r;
}

/** Run \a r from \a src into \a dst (both raw pointers with the reorder's layouts). */
void
runReo (DnnlContext& c, const Reo& r, void* src, void* dst)
{
  memory a (r.from, c.eng, src), b (r.to, c.eng, dst);
  r.prim->execute (c.strm, {{DNNL_ARG_FROM, a}, {DNNL_ARG_TO, b}});
}

/** Pointer to data of layout \a want: \a plain itself, or \a slot of the workspace after reordering into it. */
void*
toLayout (DnnlContext& c, Workspace& ws, const Reo& r, int slot, void* plain)
{
  if (!r.needed ())
    return plain;
  void* p = ws.get (slot, r.to.get_size ());
  runReo (c, r, plain, p);
  return p;
}

std::string
dnnlWhy (const dnnl::error& e)
{
  return std::string ("oneDNN: ") + e.what ();
}

// ------------------------------------------------------------------------------------------------------------
class DnnlConv : public ConvBase
{
public:
  DnnlConv (const LayerSpec& s, std::shared_ptr<DnnlContext> c, Workspace* ws)
  : ConvBase (s), ctx_ (std::move (c)), ws_ (ws)
  {}

  bool
  supportsNativeLayout () const override
  {
    return true;
  }
  void
  setNativeLayout (const std::vector<bool>& bottoms, const std::vector<bool>& tops) override
  {
    native_bottom_ = !bottoms.empty () && bottoms[0];
    native_top_ = !tops.empty () && tops[0];
  }

  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    DnnlContext& c = *ctx_;
    void* in = bottom[0]->data.raw ();
    Prims& p = prims (in);
    try {
      void* src = toLayout (c, *ws_, p.src_r, kSrc, in);
      void* wei = toLayout (c, *ws_, p.wei_r, kWei, weight_.data.raw ());
      void* out = top[0]->data.raw ();
      // a native top gets the primitive's own layout when it fits the blob's storage (channel padding may not)
      const bool direct =
          native_top_ && phase_ == Phase::Test && p.fwd.dst_desc ().get_size () <= top[0]->data.bytes ();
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
        c.layouts[out] = direct ? p.fwd.dst_desc () : p.dst_plain;
    }
    catch (const dnnl::error& e) {
      throw InvalidInput (where ("Conv::forward") + dnnlWhy (e));
    }
  }

  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    Prims& p = prims (bottom[0]->data.raw ());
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
        void* dsrc = p.bd_dsrc_r.needed () ? ws_->get (kDiffSrc, b.diff_src_desc ().get_size ()) : bottom[0]->diff.raw ();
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
    }
    catch (const dnnl::error& e) {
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
  prims (const void* in)
  {
    DnnlContext& c = *ctx_;
    const memory::dims sdims (in_shape_.begin (), in_shape_.end ());
    const memory::desc src_in = incomingMd (c, in, sdims, native_bottom_ && phase_ == Phase::Test);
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
                       : dnnl::convolution_forward::desc (prop, dnnl::algorithm::convolution_direct, s, anyMd (wd),
                                                           dst, p.strides, p.pl, p.pr);
        return dnnl::convolution_forward::primitive_desc (d, attr, c.eng);
      };
      // channel-blocked src (plain when the channels are few, as for a 3-channel TSDF: the first-layer kernels
      // read that) and dst; oneDNN's choice ("any") where that has no optimised kernel (only the reference one)
      bool fixed = true;
      try {
        p.fwd = make (c_ % 16 == 0 || c_ > 8 ? blockedMd (sd) : p.src_plain, blockedMd (dd));
      }
      catch (const dnnl::error&) {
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
    }
    catch (const dnnl::error& e) {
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
    auto bw = bias_ ? dnnl::convolution_backward_weights::desc (dnnl::algorithm::convolution_direct, anyMd (sd),
                                                                anyMd (wd), p.bias_md, anyMd (dd), p.strides, p.pl,
                                                                p.pr)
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
  std::shared_ptr<DnnlContext> ctx_;
  Workspace* ws_;
  std::deque<Entry> cache_; // deque: references stay valid while it grows
  std::string impl_;
  bool native_bottom_ = false, native_top_ = false;
};

// ------------------------------------------------------------------------------------------------------------
class DnnlPool : public PoolBase
{
public:
  DnnlPool (const LayerSpec& s, std::shared_ptr<DnnlContext> c, Workspace* ws)
  : PoolBase (s), ctx_ (std::move (c)), ws_ (ws)
  {}

  bool
  supportsNativeLayout () const override
  {
    return true;
  }
  void
  setNativeLayout (const std::vector<bool>& bottoms, const std::vector<bool>& tops) override
  {
    native_bottom_ = !bottoms.empty () && bottoms[0];
    native_top_ = !tops.empty () && tops[0];
  }

  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    DnnlContext& c = *ctx_;
    void* in = bottom[0]->data.raw ();
    Prims& p = prims (in);
    try {
      void* out = top[0]->data.raw ();
      // a pool keeps its input's layout; a plain top gets a reorder, unless the blocked result fits a native top
      const bool direct = p.dst == p.dst_plain || (native_top_ && p.dst.get_size () <= top[0]->data.bytes ());
      void* dst = direct ? out : ws_->get (kDst, p.dst.get_size ());
      std::unordered_map<int, memory> args{{DNNL_ARG_SRC, memory (p.src, c.eng, in)},
                                           {DNNL_ARG_DST, memory (p.dst, c.eng, dst)}};
      const auto sp = p.fwd.scratchpad_desc ();
      if (sp.get_size () > 0)
        args.emplace (DNNL_ARG_SCRATCHPAD, memory (sp, c.eng, ws_->get (kScratch, sp.get_size ())));
      if (phase_ == Phase::Train) {
        const auto wd = p.fwd.workspace_desc ();
        if (workspace_.size () < wd.get_size ())
          workspace_.resize (wd.get_size ());
        args.emplace (DNNL_ARG_WORKSPACE, memory (wd, c.eng, workspace_.data ()));
      }
      p.fwd_prim.execute (c.strm, args);
      if (!direct)
        runReo (c, p.dst_r, dst, out);
      c.strm.wait ();
      if (native_top_)
        c.layouts[out] = direct ? p.dst : p.dst_plain;
    }
    catch (const dnnl::error& e) {
      throw InvalidInput (where ("Pool::forward") + dnnlWhy (e));
    }
  }

  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    if (phase_ != Phase::Train)
      throw InvalidInput (where ("Pool::backward") + "backward needs a forward in the train phase");
    Prims& p = prims (bottom[0]->data.raw ());
    DnnlContext& c = *ctx_;
    try {
      if (!p.bwd) {
        dnnl::primitive_attr attr;
        attr.set_scratchpad_mode (dnnl::scratchpad_mode::user);
        dnnl::pooling_backward::desc bd (dnnl::algorithm::pooling_max, p.src, p.dst, p.strides, p.kernel, p.pl, p.pr);
        p.bwd.emplace (bd, attr, c.eng, p.fwd);
        p.bwd_prim.emplace (*p.bwd);
      }
      std::unordered_map<int, memory> args{
          {DNNL_ARG_DIFF_DST, memory (p.dst, c.eng, top[0]->diff.raw ())},
          {DNNL_ARG_DIFF_SRC, memory (p.src, c.eng, bottom[0]->diff.raw ())},
          {DNNL_ARG_WORKSPACE, memory (p.fwd.workspace_desc (), c.eng, workspace_.data ())}};
      const auto sp = p.bwd->scratchpad_desc ();
      if (sp.get_size () > 0)
        args.emplace (DNNL_ARG_SCRATCHPAD, memory (sp, c.eng, ws_->get (kScratch, sp.get_size ())));
      p.bwd_prim->execute (c.strm, args);
      c.strm.wait ();
    }
    catch (const dnnl::error& e) {
      throw InvalidInput (where ("Pool::backward") + dnnlWhy (e));
    }
  }

  std::size_t
  workspaceBytes () const override
  {
    return workspace_.capacity ();
  }

private:
  struct Prims
  {
    memory::desc src, dst, dst_plain;
    memory::dims strides, kernel, pl, pr;
    Reo dst_r;
    dnnl::pooling_forward::primitive_desc fwd;
    dnnl::pooling_forward fwd_prim;
    std::optional<dnnl::pooling_backward::primitive_desc> bwd;
    std::optional<dnnl::pooling_backward> bwd_prim;
  };

  /** The primitives for the current shape and phase and the layout of the input at \a in. */
  Prims&
  prims (const void* in)
  {
    DnnlContext& c = *ctx_;
    const memory::dims sdims (in_shape_.begin (), in_shape_.end ());
    const memory::desc src_in = incomingMd (c, in, sdims, native_bottom_ && phase_ == Phase::Test);
    const bool train = phase_ == Phase::Train;
    for (auto& e : cache_)
      if (e.shape == in_shape_ && e.train == train && e.src_in == src_in)
        return e.prims;
    try {
      Prims p;
      memory::dims sd (in_shape_.begin (), in_shape_.end ());
      memory::dims dd{n_, c_};
      for (int i = 3 - spatial_; i < 3; ++i) {
        dd.push_back (out_[i]);
        p.strides.push_back (s_[i]);
        p.kernel.push_back (k_[i]);
        p.pl.push_back (p_[i]);
        p.pr.push_back ((out_[i] - 1) * s_[i] + k_[i] - in_[i] - p_[i]);
      }
      p.src = src_in;
      p.dst_plain = plainMd (dd);
      const auto prop = phase_ == Phase::Train ? dnnl::prop_kind::forward_training : dnnl::prop_kind::forward_inference;
      dnnl::primitive_attr attr;
      attr.set_scratchpad_mode (dnnl::scratchpad_mode::user);
      // dst in the src's layout (plain for a plain input: the train phase and backward rely on that)
      const memory::desc dst = p.src == plainMd (sd) ? p.dst_plain : anyMd (dd);
      dnnl::pooling_forward::desc d (prop, dnnl::algorithm::pooling_max, p.src, dst, p.strides, p.kernel, p.pl, p.pr);
      p.fwd = dnnl::pooling_forward::primitive_desc (d, attr, c.eng);
      p.fwd_prim = dnnl::pooling_forward (p.fwd);
      p.dst = p.fwd.dst_desc ();
      p.dst_r = makeReo (c, p.dst, p.dst_plain);
      cache_.push_back ({in_shape_, train, src_in, std::move (p)});
      return cache_.back ().prims;
    }
    catch (const dnnl::error& e) {
      throw InvalidInput (where ("Pool::forward") + dnnlWhy (e));
    }
  }

  struct Entry
  {
    Shape shape;
    bool train;
    memory::desc src_in;
    Prims prims;
  };
  std::shared_ptr<DnnlContext> ctx_;
  Workspace* ws_;
  std::deque<Entry> cache_; // deque: references stay valid while it grows
  std::vector<unsigned char> workspace_;
  bool native_bottom_ = false, native_top_ = false;
};

// ------------------------------------------------------------------------------------------------------------
class DnnlInnerProduct : public InnerProductBase
{
public:
  DnnlInnerProduct (const LayerSpec& s, std::shared_ptr<DnnlContext> c, Workspace* ws)
  : InnerProductBase (s), ctx_ (std::move (c)), ws_ (ws)
  {}

  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    Prims& p = prims ();
    DnnlContext& c = *ctx_;
    try {
      std::unordered_map<int, memory> args{{DNNL_ARG_SRC, memory (p.src, c.eng, bottom[0]->data.raw ())},
                                           {DNNL_ARG_WEIGHTS, memory (p.wei, c.eng, weight_.data.raw ())},
                                           {DNNL_ARG_DST, memory (p.dst, c.eng, top[0]->data.raw ())}};
      if (bias_)
        args.emplace (DNNL_ARG_BIAS, memory (p.bias, c.eng, bias_blob_.data.raw ()));
      const auto sp = p.fwd.scratchpad_desc ();
      if (sp.get_size () > 0)
        args.emplace (DNNL_ARG_SCRATCHPAD, memory (sp, c.eng, ws_->get (kScratch, sp.get_size ())));
      p.fwd_prim.execute (c.strm, args);
      c.strm.wait ();
    }
    catch (const dnnl::error& e) {
      throw InvalidInput (where ("InnerProduct::forward") + dnnlWhy (e));
    }
  }

  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    Prims& p = prims ();
    DnnlContext& c = *ctx_;
    try {
      if (!p.bwd_w) {
        dnnl::primitive_attr attr;
        attr.set_scratchpad_mode (dnnl::scratchpad_mode::user);
        auto bw = bias_ ? dnnl::inner_product_backward_weights::desc (p.src, p.wei, p.bias, p.dst)
                        : dnnl::inner_product_backward_weights::desc (p.src, p.wei, p.dst);
        p.bwd_w.emplace (bw, attr, c.eng, p.fwd);
        p.bwd_w_prim.emplace (*p.bwd_w);
        dnnl::inner_product_backward_data::desc bd (p.src, p.wei, p.dst);
        p.bwd_d.emplace (bd, attr, c.eng, p.fwd);
        p.bwd_d_prim.emplace (*p.bwd_d);
      }
      void* dy = top[0]->diff.raw ();
      if (relu_) {
        float* m = static_cast<float*> (ws_->get (kMasked, top[0]->data.bytes ()));
        reluMask (cfp (top[0]->data), cfp (top[0]->diff), m, top[0]->data.numel ());
        dy = m;
      }
      float* dw = static_cast<float*> (ws_->get (kDiffWei, weight_.data.bytes ()));
      float* dbias = bias_ ? static_cast<float*> (ws_->get (kDiffBias, bias_blob_.data.bytes ())) : nullptr;
      std::unordered_map<int, memory> args{{DNNL_ARG_SRC, memory (p.src, c.eng, bottom[0]->data.raw ())},
                                           {DNNL_ARG_DIFF_DST, memory (p.dst, c.eng, dy)},
                                           {DNNL_ARG_DIFF_WEIGHTS, memory (p.wei, c.eng, dw)}};
      if (dbias)
        args.emplace (DNNL_ARG_DIFF_BIAS, memory (p.bias, c.eng, dbias));
      auto sp = p.bwd_w->scratchpad_desc ();
      if (sp.get_size () > 0)
        args.emplace (DNNL_ARG_SCRATCHPAD, memory (sp, c.eng, ws_->get (kScratch, sp.get_size ())));
      p.bwd_w_prim->execute (c.strm, args);
      c.strm.wait ();
      float* wd = fp (weight_.diff);
      const std::int64_t nw = weight_.data.numel ();
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < nw; ++i)
        wd[i] += dw[i];
      if (dbias) {
        float* bd = fp (bias_blob_.diff);
        for (std::int64_t o = 0; o < num_output_; ++o)
          bd[o] += dbias[o];
      }
      if (pd[0]) {
        std::unordered_map<int, memory> a2{{DNNL_ARG_DIFF_DST, memory (p.dst, c.eng, dy)},
                                           {DNNL_ARG_WEIGHTS, memory (p.wei, c.eng, weight_.data.raw ())},
                                           {DNNL_ARG_DIFF_SRC, memory (p.src, c.eng, bottom[0]->diff.raw ())}};
        sp = p.bwd_d->scratchpad_desc ();
        if (sp.get_size () > 0)
          a2.emplace (DNNL_ARG_SCRATCHPAD, memory (sp, c.eng, ws_->get (kScratch, sp.get_size ())));
        p.bwd_d_prim->execute (c.strm, a2);
        c.strm.wait ();
      }
    }
    catch (const dnnl::error& e) {
      throw InvalidInput (where ("InnerProduct::backward") + dnnlWhy (e));
    }
  }

private:
  struct Prims
  {
    memory::desc src, wei, bias, dst;
    dnnl::inner_product_forward::primitive_desc fwd;
    dnnl::inner_product_forward fwd_prim;
    std::optional<dnnl::inner_product_backward_weights::primitive_desc> bwd_w;
    std::optional<dnnl::inner_product_backward_weights> bwd_w_prim;
    std::optional<dnnl::inner_product_backward_data::primitive_desc> bwd_d;
    std::optional<dnnl::inner_product_backward_data> bwd_d_prim;
  };

  Prims&
  prims ()
  {
    const auto key = std::make_pair (in_shape_, phase_ == Phase::Train);
    auto it = cache_.find (key);
    if (it != cache_.end ())
      return it->second;
    DnnlContext& c = *ctx_;
    try {
      Prims p;
      p.src = plainMd ({n_, k_});
      p.wei = plainMd ({num_output_, k_});
      p.bias = plainMd ({num_output_});
      p.dst = plainMd ({n_, num_output_});
      const auto prop = phase_ == Phase::Train ? dnnl::prop_kind::forward_training : dnnl::prop_kind::forward_inference;
      dnnl::primitive_attr attr;
      attr.set_scratchpad_mode (dnnl::scratchpad_mode::user);
      if (relu_) {
        dnnl::post_ops po;
        po.append_eltwise (1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);
        attr.set_post_ops (po);
      }
      auto d = bias_ ? dnnl::inner_product_forward::desc (prop, p.src, p.wei, p.bias, p.dst)
                     : dnnl::inner_product_forward::desc (prop, p.src, p.wei, p.dst);
      p.fwd = dnnl::inner_product_forward::primitive_desc (d, attr, c.eng);
      p.fwd_prim = dnnl::inner_product_forward (p.fwd);
      return cache_.emplace (key, std::move (p)).first->second;
    }
    catch (const dnnl::error& e) {
      throw InvalidInput (where ("InnerProduct::forward") + dnnlWhy (e));
    }
  }

  std::shared_ptr<DnnlContext> ctx_;
  Workspace* ws_;
  std::map<std::pair<Shape, bool>, Prims> cache_;
};

} // namespace

Layer::Ptr
makeDnnlConv (const LayerSpec& s, std::shared_ptr<DnnlContext> c, Workspace* ws)
{
  return std::make_shared<DnnlConv> (s, std::move (c), ws);
}
Layer::Ptr
makeDnnlPool (const LayerSpec& s, std::shared_ptr<DnnlContext> c, Workspace* ws)
{
  return std::make_shared<DnnlPool> (s, std::move (c), ws);
}
Layer::Ptr
makeDnnlInnerProduct (const LayerSpec& s, std::shared_ptr<DnnlContext> c, Workspace* ws)
{
  return std::make_shared<DnnlInnerProduct> (s, std::move (c), ws);
}

} // namespace cpu
} // namespace dss
} // namespace pcl

#endif // DSS_NETS_WITH_ONEDNN
