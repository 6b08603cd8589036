/*
 * pcl_dss: Dropout: its parameters and shape checks (device-neutral).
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

/** \brief Inverted dropout with "ratio" in [0, 1) and a "seed" (1 by default): one bottom, one top of its shape.
 * The implementations draw their masks differently (a sequential engine on the CPU, a counter-based hash on the
 * GPU), so their states differ. */
class DropoutBase : public Layer
{
public:
  explicit DropoutBase (LayerSpec spec);

protected:
  /** \brief Check the bottom and top counts (the top is not sized). */
  void
  checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) const;
  float ratio_ = 0.5f;
  std::uint64_t spec_seed_ = 1; ///< the spec's "seed"
};

/** \brief The CPU implementation. */
Layer::Ptr
makeDropoutCpu (const LayerSpec& spec, const cpu::LayerArgs& args);
/** \brief The CUDA implementation (builds with DSS_NETS_WITH_CUDA only). */
Layer::Ptr
makeDropoutCuda (const LayerSpec& spec, const cuda::LayerArgs& args);

} // namespace layers
} // namespace dss
} // namespace pcl
