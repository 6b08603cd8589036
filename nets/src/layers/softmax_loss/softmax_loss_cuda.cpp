/*
 * pcl_dss: SoftmaxWithLoss on the GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/softmax_loss/softmax_loss.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CudaSoftmaxWithLoss : public layers::SoftmaxLossBase, CudaLayerState
{
public:
  CudaSoftmaxWithLoss (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : SoftmaxLossBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    top[0]->data.resize ({1}, DType::Float32, Device::CUDA);
    if (top.size () == 2)
      setTop (top[1], bottom[0]->data.shape (), storage_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaSoftmaxWithLoss::forward");
    const DType aux = bottom[1]->data.dtype ();
    labels_ = onDevice (bottom[1]->data, aux);
    weights_ = bottom.size () == 3 ? onDevice (bottom[2]->data, aux) : Tensor ();
    prob_.resize (bottom[0]->data.shape (), DType::Float32, Device::CUDA);
    const SoftmaxLossSums r = softmaxLossForward (
        ctx (), elem (storage_), outer_, classes_, inner_, cptr (bottom[0]->data, storage_, w), elem (aux),
        labels_.raw (), weights_.empty () ? nullptr : weights_.raw (), ignore_, static_cast<float*> (prob_.raw ()));
    norm_value_ = layers::lossNormalizer (norm_, r.valid, static_cast<double> (outer_), r.weight);
    writeLoss (stream (), top[0], static_cast<float> (norm_value_ > 0 ? r.loss / norm_value_ : 0.0));
    if (top.size () == 2)
      cast (stream (), ElemType::F32, prob_.raw (), elem (storage_), mptr (top[1]->data, storage_, w), prob_.numel ());
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaSoftmaxWithLoss::backward");
    for (std::size_t b = 1; b < bottom.size (); ++b)
      if (pd[b])
        bottom[b]->diff.zero ();
    if (!pd[0])
      return;
    const float scale = norm_value_ > 0 ? static_cast<float> (lossWeight (*top[0]) / norm_value_) : 0.f;
    softmaxLossBackward (stream (), elem (storage_), outer_, classes_, inner_, static_cast<const float*> (prob_.raw ()),
                         elem (labels_.dtype ()), labels_.raw (), weights_.empty () ? nullptr : weights_.raw (),
                         ignore_, scale, mptr (bottom[0]->diff, storage_, w), 0.f);
  }
  std::size_t
  workspaceBytes () const override
  {
    return prob_.bytes ();
  }

private:
  Tensor prob_, labels_, weights_;
};

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeSoftmaxWithLossCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaSoftmaxWithLoss> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
