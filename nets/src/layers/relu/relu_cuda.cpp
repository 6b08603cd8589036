/*
 * pcl_dss: ReLU on the GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/relu/relu.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CudaReLU : public layers::ReLUBase, CudaLayerState
{
public:
  CudaReLU (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : ReLUBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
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
};

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeReLUCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaReLU> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
