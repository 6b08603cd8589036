/*
 * pcl_dss: Pool (max pooling): spec parsing and shape inference (device-neutral).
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

/** \brief Max-pool geometry common to its implementations. */
class PoolBase : public Layer
{
public:
  explicit PoolBase (LayerSpec spec);
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override;

protected:
  WindowParams win_;
  int spatial_ = 3;
  std::int64_t n_ = 0, c_ = 0;
  std::int64_t in_[3] = {1, 1, 1}, out_[3] = {1, 1, 1}, k_[3] = {1, 1, 1}, s_[3] = {1, 1, 1}, p_[3] = {0, 0, 0};
  Shape in_shape_;
};

/** \brief The CPU implementation (oneDNN when built with it, else plain loops). */
Layer::Ptr
makePoolCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The oneDNN implementation (builds with DSS_NETS_WITH_ONEDNN only). */
Layer::Ptr
makePoolOneDnn (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makePoolCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
