/*
 * pcl_dss: InnerProduct on oneDNN (fp32).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#ifdef DSS_NETS_WITH_ONEDNN

#include "cpu/onednn_common.h"
#include "layers/inner_product/inner_product.h"

#include <map>
#include <unordered_map>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

using namespace onednn;

class DnnlInnerProduct : public DnnlLayer<layers::InnerProductBase, false>
{
public:
  using DnnlLayer::DnnlLayer;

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
    } catch (const dnnl::error& e) {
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
    } catch (const dnnl::error& e) {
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
    } catch (const dnnl::error& e) {
      throw InvalidInput (where ("InnerProduct::forward") + dnnlWhy (e));
    }
  }

  std::map<std::pair<Shape, bool>, Prims> cache_;
};

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeInnerProductOneDnn (const LayerSpec& spec, const cpu::LayerArgs& args)
{
  return std::make_shared<cpu::DnnlInnerProduct> (spec, args.dnnl, args.workspace);
}

} // namespace layers
} // namespace dss
} // namespace pcl

#endif // DSS_NETS_WITH_ONEDNN
