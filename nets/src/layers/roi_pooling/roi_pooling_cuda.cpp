/*
 * pcl_dss: ROIPooling on the GPU (boxes validated on the host).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/roi_pooling/roi_pooling.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

#include <cmath>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CudaROIPooling : public layers::ROIPoolingBase, CudaLayerState
{
public:
  CudaROIPooling (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : ROIPoolingBase (s), CudaLayerState (storage, std::move (ctx))
  {
    shape_.pooled_h = ph_;
    shape_.pooled_w = pw_;
    shape_.spatial_scale = scale_;
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    setTop (top[0], pooledShape (bottom, top), storage_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaROIPooling::forward");
    const Shape& f = bottom[0]->data.shape ();
    shape_.batch = f[0];
    shape_.channels = f[1];
    shape_.height = f[2];
    shape_.width = f[3];
    shape_.rois = bottom[1]->data.dim (0);
    // the boxes are few: validate on the host (same rules as the CPU layer), keep an fp32 device copy
    const std::vector<float> h = bottom[1]->data.toVector ();
    for (std::int64_t r = 0; r < shape_.rois; ++r) {
      const float* roi = h.data () + r * 5;
      for (int i = 0; i < 5; ++i)
        if (!std::isfinite (roi[i]))
          throw InvalidInput (w + "roi " + std::to_string (r) + " is not finite");
      if (roi[0] < 0.f || roi[0] >= static_cast<float> (shape_.batch) || roi[0] != std::floor (roi[0]))
        throw InvalidInput (w + "roi " + std::to_string (r) + " has batch index " + std::to_string (roi[0])
                            + " outside [0, " + std::to_string (shape_.batch) + ")");
    }
    rois_ = Tensor ({shape_.rois, 5}, DType::Float32, Device::CUDA);
    if (shape_.rois > 0)
      copyToDevice (stream (), rois_.raw (), h.data (), h.size () * sizeof (float));
    std::int32_t* arg = static_cast<std::int32_t*> (
        grow (argmax_, static_cast<std::size_t> (std::max<std::int64_t> (top[0]->data.numel (), 1)) * 4));
    roiPoolForward (stream (), elem (storage_), shape_, cptr (bottom[0]->data, storage_, w),
                    static_cast<const float*> (rois_.raw ()), mptr (top[0]->data, storage_, w), arg);
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    const std::string w = where ("CudaROIPooling::backward");
    if (pd.size () > 1 && pd[1])
      bottom[1]->diff.zero (); // no gradient w.r.t. the box coordinates (as in Fast R-CNN)
    if (!pd[0])
      return;
    roiPoolBackward (ctx (), elem (storage_), shape_, cptr (top[0]->diff, storage_, w),
                     static_cast<const float*> (rois_.raw ()), static_cast<const std::int32_t*> (argmax_.data ()),
                     mptr (bottom[0]->diff, storage_, w), 0.f);
  }
  std::size_t
  workspaceBytes () const override
  {
    return argmax_.bytes () + rois_.bytes ();
  }

private:
  RoiPoolShape shape_;
  Tensor rois_;
  gpu::DeviceBuffer argmax_;
};

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeROIPoolingCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaROIPooling> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
