/*
 * pcl_dss: cpu::Workspace, the CPU backend's scratch buffers, and the fused-ReLU mask.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"

#include <algorithm>

namespace pcl {
namespace dss {
namespace cpu {

void*
Workspace::get (int slot, std::size_t bytes)
{
  if (slot < 0)
    DSS_THROW (InvalidInput, "pcl::dss::cpu::Workspace::get", "negative slot");
  if (static_cast<std::size_t> (slot) >= slots_.size ())
    slots_.resize (static_cast<std::size_t> (slot) + 1);
  auto& s = slots_[static_cast<std::size_t> (slot)];
  if (!s || s->bytes () < bytes) {
    s.reset ();
    s = std::make_unique<Storage> (std::max<std::size_t> (bytes, 64), Device::CPU);
  }
  return s->ptr ();
}

std::size_t
Workspace::bytes () const
{
  std::size_t b = 0;
  for (const auto& s : slots_)
    if (s)
      b += s->bytes ();
  return b;
}

void
Workspace::clear ()
{
  slots_.clear ();
}

void
reluMask (const float* y, const float* dy, float* out, std::int64_t n)
{
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i)
    out[i] = y[i] > 0.f ? dy[i] : 0.f;
}

#ifndef DSS_NETS_WITH_ONEDNN
std::shared_ptr<DnnlContext>
makeDnnlContext ()
{
  return nullptr;
}
#endif

} // namespace cpu
} // namespace dss
} // namespace pcl
