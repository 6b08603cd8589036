/*
 * pcl_dss: ROIPooling: parameters and shape checks (device-neutral).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "layers/layer_args.h"

#include <cstdint>
#include <pcl/dss/nets/layer.h>

#include <vector>

namespace pcl {
namespace dss {
namespace layers {

/** \brief ROIPooling parameters and shape checks common to its implementations: bottoms features [N, C, H, W]
 * and rois [R, 5] (batch, x1, y1, x2, y2), top [R, C, ph_, pw_]. */
class ROIPoolingBase : public Layer
{
public:
  explicit ROIPoolingBase (LayerSpec spec);

protected:
  /** \brief Check the bottoms and tops and return the top's shape (the top is not sized). */
  Shape
  pooledShape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top);
  std::int64_t ph_ = 7, pw_ = 7;
  float scale_ = 1.f / 16.f;
};

/** \brief The CPU implementation. */
Layer::Ptr
makeROIPoolingCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeROIPoolingCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
