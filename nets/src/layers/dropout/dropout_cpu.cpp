/*
 * pcl_dss: Dropout on the CPU (a sequential mt19937_64, so runs are reproducible).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/dropout/dropout.h"
#include <cstring>
#include <random>
#include <sstream>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class DropoutLayer : public layers::DropoutBase
{
public:
  explicit DropoutLayer (LayerSpec spec) : DropoutBase (std::move (spec)) { rng_.seed (spec_seed_); }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    top[0]->data.resize (bottom[0]->data.shape ());
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const float* x = cfp (bottom[0]->data);
    float* y = fp (top[0]->data);
    const std::int64_t n = top[0]->data.numel ();
    if (phase_ == Phase::Test || ratio_ == 0.f) {
      std::memcpy (y, x, static_cast<std::size_t> (n) * sizeof (float));
      return;
    }
    mask_.resize (static_cast<std::size_t> (n));
    const float scale = 1.f / (1.f - ratio_);
    // 32-bit uniform draws against a fixed threshold: one engine, sequential, so runs are reproducible
    const auto thr = static_cast<std::uint64_t> (static_cast<double> (ratio_) * 4294967296.0);
    for (std::int64_t i = 0; i < n; ++i) {
      const std::uint64_t r = rng_ () >> 32;
      mask_[static_cast<std::size_t> (i)] = r >= thr ? scale : 0.f;
    }
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i)
      y[i] = x[i] * mask_[static_cast<std::size_t> (i)];
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    const float* dy = cfp (top[0]->diff);
    float* dx = fp (bottom[0]->diff);
    const std::int64_t n = top[0]->data.numel ();
    if (phase_ == Phase::Test || ratio_ == 0.f || static_cast<std::int64_t> (mask_.size ()) != n) {
      std::memcpy (dx, dy, static_cast<std::size_t> (n) * sizeof (float));
      return;
    }
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i)
      dx[i] = dy[i] * mask_[static_cast<std::size_t> (i)];
  }
  void
  setSeed (std::uint64_t seed) override
  {
    rng_.seed (seed);
  }
  nlohmann::json
  state () const override
  {
    std::ostringstream o;
    o << rng_;
    return nlohmann::json{{"rng", o.str ()}};
  }
  void
  setState (const nlohmann::json& s) override
  {
    const std::string w = where ("Dropout::setState");
    if (!s.is_object () || !s.contains ("rng") || !s.at ("rng").is_string ())
      throw InvalidInput (w + "state has no \"rng\" string");
    std::istringstream in (s.at ("rng").get<std::string> ());
    std::mt19937_64 r;
    in >> r;
    if (in.fail ())
      throw InvalidInput (w + "malformed RNG state");
    rng_ = r;
  }

private:
  std::mt19937_64 rng_;
  std::vector<float> mask_;
};

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeDropoutCpu (const LayerSpec& spec, const cpu::LayerArgs&)
{
  return std::make_shared<cpu::DropoutLayer> (spec);
}

} // namespace layers
} // namespace dss
} // namespace pcl
