/*
 * pcl_dss: Split on the GPU (backward sums the top diffs).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/split/split.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CudaSplit : public layers::SplitBase, CudaLayerState
{
public:
  CudaSplit (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : SplitBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    for (Blob* t : top)
      setTop (t, bottom[0]->data.shape (), storage_);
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

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeSplitCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaSplit> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
