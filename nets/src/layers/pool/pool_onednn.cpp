/*
 * pcl_dss: max Pool on oneDNN (fp32), in its input's layout.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#ifdef DSS_NETS_WITH_ONEDNN

#include "cpu/onednn_common.h"
#include "layers/pool/pool.h"

#include <map>
#include <unordered_map>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

using namespace onednn;

class DnnlPool : public DnnlLayer<layers::PoolBase, true>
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
        recordLayout (top[0]->data, direct ? p.dst : p.dst_plain);
    } catch (const dnnl::error& e) {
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
    Prims& p = prims (bottom[0]->data);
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
    } catch (const dnnl::error& e) {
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
    } catch (const dnnl::error& e) {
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
  std::deque<Entry> cache_; // deque: references stay valid while it grows
  std::vector<unsigned char> workspace_;
};

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makePoolOneDnn (const LayerSpec& spec, const cpu::LayerArgs& args)
{
  return std::make_shared<cpu::DnnlPool> (spec, args.dnnl, args.workspace);
}

} // namespace layers
} // namespace dss
} // namespace pcl

#endif // DSS_NETS_WITH_ONEDNN
