/*
 * pcl_dss: the oneDNN context of a CPU backend and the memory-descriptor and reorder helpers of the
 * oneDNN layers (builds with DSS_NETS_WITH_ONEDNN only; not installed).
 *
 * Blobs are plain row-major (NC[D]HW) at the net's edges. Convolutions run on oneDNN's channel-blocked layout
 * (nC[d]hw16c, the direct kernels; asked for explicitly rather than format "any": docs/nets.md says why), with the
 * ReLU fused as a post-op. In Phase::Test the Net marks the blobs that only Conv / Pool / Split layers read
 * (Layer::setNativeLayout): those stay blocked from one layer to the next, so a net like the RPN reorders its
 * activations once on the way in and once per output, pools in the blocked layout, and needs no second copy of its
 * largest activation. The producer records the layout it left on the blob's storage (recordLayout, Storage::layout),
 * where its readers find it (incomingMd). Weights are reordered on every forward (they may change between passes).
 * Primitives are cached per input shape, phase and input layout.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "cpu/cpu_common.h"

#include <oneapi/dnnl/dnnl.hpp>

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace cpu {

struct DnnlContext
{
  dnnl::engine eng{dnnl::engine::kind::cpu, 0};
  dnnl::stream strm{eng};
};

namespace onednn {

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

inline tag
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

inline memory::desc
plainMd (const memory::dims& d)
{
  return memory::desc (d, dt::f32, plainTag (d.size ()));
}

inline memory::desc
anyMd (const memory::dims& d)
{
  return memory::desc (d, dt::f32, tag::any);
}

/** nC[d]hw16c: channels in blocks of 16 (zero-padded), the layout of oneDNN's direct conv and pool kernels. */
inline memory::desc
blockedMd (const memory::dims& d)
{
  return memory::desc (d, dt::f32, d.size () == 5 ? tag::aBcde16b : tag::aBcd16b);
}

/** Layout of a native bottom (recorded on its storage by its producer), or plain when none was recorded. */
inline memory::desc
incomingMd (const Tensor& t, const memory::dims& d, bool native)
{
  if (native)
    if (const auto l = t.layout ()) {
      const auto& md = *static_cast<const memory::desc*> (l.get ());
      if (md.dims () == d)
        return md;
    }
  return plainMd (d);
}

/** Record on \a t's storage that its bytes are laid out as \a md (read back by incomingMd). */
inline void
recordLayout (const Tensor& t, const memory::desc& md)
{
  t.setLayout (std::make_shared<const memory::desc> (md));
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

inline Reo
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
inline void
runReo (DnnlContext& c, const Reo& r, void* src, void* dst)
{
  memory a (r.from, c.eng, src), b (r.to, c.eng, dst);
  r.prim->execute (c.strm, {{DNNL_ARG_FROM, a}, {DNNL_ARG_TO, b}});
}

/** Pointer to data of layout \a want: \a plain itself, or \a slot of the workspace after reordering into it. */
inline void*
toLayout (DnnlContext& c, Workspace& ws, const Reo& r, int slot, void* plain)
{
  if (!r.needed ())
    return plain;
  void* p = ws.get (slot, r.to.get_size ());
  runReo (c, r, plain, p);
  return p;
}

inline std::string
dnnlWhy (const dnnl::error& e)
{
  return std::string ("oneDNN: ") + e.what ();
}

/** What every oneDNN layer holds beside its description \a Base: the backend's oneDNN context and scratch. With
 *  \a native, the layer also takes and leaves blobs in oneDNN's layouts where the Net allows it (setNativeLayout). */
template <typename Base, bool native> class DnnlLayer : public Base
{
public:
  DnnlLayer (const LayerSpec& s, std::shared_ptr<DnnlContext> c, Workspace* ws)
      : Base (s), ctx_ (std::move (c)), ws_ (ws)
  {}
  bool
  supportsNativeLayout () const override
  {
    return native;
  }
  void
  setNativeLayout (const std::vector<bool>& bottoms, const std::vector<bool>& tops) override
  {
    native_bottom_ = native && !bottoms.empty () && bottoms[0];
    native_top_ = native && !tops.empty () && tops[0];
  }

protected:
  std::shared_ptr<DnnlContext> ctx_;
  Workspace* ws_;
  bool native_bottom_ = false, native_top_ = false;
};

} // namespace onednn
} // namespace cpu
} // namespace dss
} // namespace pcl
