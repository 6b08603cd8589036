/*
 * pcl_dss: InnerProduct on the GPU (cuBLASLt, bias and ReLU in its epilogue).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/inner_product/inner_product.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

// InnerProduct
class CudaInnerProduct : public layers::InnerProductBase, CudaLayerState
{
public:
  CudaInnerProduct (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : InnerProductBase (s), CudaLayerState (storage, std::move (ctx))
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    InnerProductBase::reshape (bottom, top);
    setTop (top[0], top[0]->data.shape (), storage_);
    paramToDevice (weight_);
    paramToDevice (bias_blob_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaInnerProduct::forward");
    const void* x = cptr (bottom[0]->data, storage_, w);
    const void* wt = paramAs (stream (), weight_.data, storage_, wcast_);
    const void* b = bias_ ? paramAs (stream (), bias_blob_.data, storage_, bcast_) : nullptr;
    // y[N, O] = x[N, K] W[O, K]^T (+ b, ReLU in the cuBLASLt epilogue)
    gemm (ctx (), elem (storage_), false, true, n_, num_output_, k_, 1.f, x, wt, 0.f, mptr (top[0]->data, storage_, w),
          b, relu_);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaInnerProduct::backward");
    const ElemType t = elem (storage_);
    void* dy = mptr (top[0]->diff, storage_, w);
    if (relu_)
      reluBackward (stream (), t, top[0]->data.numel (), cptr (top[0]->data, storage_, w), dy, dy, 0.f);
    const void* x = cptr (bottom[0]->data, storage_, w);
    // dW[O, K] += dy[N, O]^T x[N, K]
    if (storage_ == DType::Float32)
      gemm (ctx (), t, true, false, num_output_, k_, n_, 1.f, dy, x, 1.f, weight_.diff.raw ());
    else {
      void* g
          = ctx ().workspace (static_cast<std::size_t> (weight_.data.numel ()) * dtypeSize (storage_), kSlotParamGrad);
      gemm (ctx (), t, true, false, num_output_, k_, n_, 1.f, dy, x, 0.f, g);
      accumulateParamGrad (stream (), storage_, g, weight_.diff);
    }
    if (bias_)
      biasBackward (ctx (), t, n_, num_output_, 1, dy, static_cast<float*> (bias_blob_.diff.raw ()), 1.f);
    // dx[N, K] = dy[N, O] W[O, K]
    if (pd[0])
      gemm (ctx (), t, false, false, n_, k_, num_output_, 1.f, dy, paramAs (stream (), weight_.data, storage_, wcast_),
            0.f, mptr (bottom[0]->diff, storage_, w));
  }
  std::size_t
  workspaceBytes () const override
  {
    return wcast_.bytes () + bcast_.bytes ();
  }

private:
  gpu::DeviceBuffer wcast_, bcast_;
};

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeInnerProductCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaInnerProduct> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
