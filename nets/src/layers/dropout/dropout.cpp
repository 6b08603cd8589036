/*
 * pcl_dss: Dropout: its parameters and shape checks.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/dropout/dropout.h"
#include "param_utils.h"
#include <limits>
#include <string>
#include <utility>

namespace pcl {
namespace dss {
namespace layers {

DropoutBase::DropoutBase (LayerSpec spec) : Layer (std::move (spec))
{
  const std::string w = where ("Dropout::Dropout");
  ratio_ = param::getFloat (spec_.params, "ratio", 0.5f, w);
  if (!(ratio_ >= 0.f && ratio_ < 1.f))
    throw InvalidInput (w + "\"ratio\" must be in [0, 1)");
  spec_seed_ = static_cast<std::uint64_t> (
      param::getInt (spec_.params, "seed", 1, 0, std::numeric_limits<std::int64_t>::max (), w));
}

void
DropoutBase::checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) const
{
  param::checkCounts (bottom, top, 1, 1, 1, where ("Dropout::reshape"));
}

} // namespace layers
} // namespace dss
} // namespace pcl
