/*
 * pcl_dss: SmoothL1Loss on the GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/smooth_l1_loss/smooth_l1_loss.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CudaSmoothL1Loss : public layers::SmoothL1LossBase, CudaLayerState
{
public:
  CudaSmoothL1Loss (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : SmoothL1LossBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    top[0]->data.resize ({1}, DType::Float32, Device::CUDA);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaSmoothL1Loss::forward");
    const DType aux = bottom[1]->data.dtype ();
    target_ = onDevice (bottom[1]->data, aux);
    weights_ = bottom.size () == 3 ? onDevice (bottom[2]->data, aux) : Tensor ();
    const std::int64_t n = bottom[0]->data.numel ();
    const SmoothL1Sums r = smoothL1Forward (ctx (), elem (storage_), n, cptr (bottom[0]->data, storage_, w), elem (aux),
                                            target_.raw (), weights_.empty () ? nullptr : weights_.raw (), sigma_);
    norm_value_ = layers::lossNormalizer (norm_, r.nonzero, static_cast<double> (bottom[0]->data.dim (0)), r.weight);
    writeLoss (stream (), top[0], static_cast<float> (norm_value_ > 0 ? r.loss / norm_value_ : 0.0));
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaSmoothL1Loss::backward");
    if (bottom.size () == 3 && pd[2])
      bottom[2]->diff.zero ();
    const float scale = norm_value_ > 0 ? static_cast<float> (lossWeight (*top[0]) / norm_value_) : 0.f;
    void* dx = pd[0] ? mptr (bottom[0]->diff, storage_, w) : nullptr;
    void* dt = nullptr;
    if (pd[1]) {
      if (bottom[1]->diff.dtype () != target_.dtype () || bottom[1]->diff.device () != Device::CUDA)
        throw InvalidInput (w + "target diff must be a CUDA tensor of the target's dtype");
      dt = bottom[1]->diff.raw ();
    }
    if (!dx && !dt)
      return;
    smoothL1Backward (stream (), elem (storage_), bottom[0]->data.numel (), cptr (bottom[0]->data, storage_, w),
                      elem (target_.dtype ()), target_.raw (), weights_.empty () ? nullptr : weights_.raw (), sigma_,
                      scale, dx, dt);
  }

private:
  Tensor target_, weights_;
};

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeSmoothL1LossCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaSmoothL1Loss> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
