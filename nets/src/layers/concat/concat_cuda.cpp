/*
 * pcl_dss: Concat on the GPU (one strided copy per bottom).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/concat/concat.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CudaConcat : public layers::ConcatBase, CudaLayerState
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

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeConcatCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaConcat> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
