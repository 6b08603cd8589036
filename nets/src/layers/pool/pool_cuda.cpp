/*
 * pcl_dss: max Pool on the GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/pool/pool.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CudaPool : public layers::PoolBase, CudaLayerState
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

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makePoolCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaPool> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
