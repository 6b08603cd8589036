/*
 * pcl_dss: Dropout on the GPU (a counter-based hash: backward regenerates the mask).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/cuda_layer.h"
#include "layers/dropout/dropout.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>

namespace pcl {
namespace dss {
namespace cuda {
namespace {

class CudaDropout : public layers::DropoutBase, CudaLayerState
{
public:
  CudaDropout (const LayerSpec& s, DType storage, gpu::Context::Ptr ctx)
      : DropoutBase (s), CudaLayerState (storage, std::move (ctx)), seed_ (spec_seed_)
  {}
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    checkShapes (bottom, top);
    setTop (top[0], bottom[0]->data.shape (), storage_);
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("CudaDropout::forward");
    const std::int64_t n = top[0]->data.numel ();
    const void* x = cptr (bottom[0]->data, storage_, w);
    void* y = mptr (top[0]->data, storage_, w);
    if (phase_ == Phase::Test || ratio_ == 0.f) {
      copyDeviceToDevice (stream (), y, x, static_cast<std::size_t> (n) * dtypeSize (storage_));
      masked_ = false;
      return;
    }
    // one counter-based stream per call: the mask is a hash of (call seed, index), regenerated in backward
    call_seed_ = seed_ * 0x9E3779B97F4A7C15ull + (++calls_);
    dropoutForward (stream (), elem (storage_), n, ratio_, call_seed_, x, y);
    masked_ = true;
  }
  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    if (!pd[0])
      return;
    const std::string w = where ("CudaDropout::backward");
    const std::int64_t n = top[0]->data.numel ();
    const void* dy = cptr (top[0]->diff, storage_, w);
    void* dx = mptr (bottom[0]->diff, storage_, w);
    if (!masked_)
      copyDeviceToDevice (stream (), dx, dy, static_cast<std::size_t> (n) * dtypeSize (storage_));
    else
      dropoutBackward (stream (), elem (storage_), n, ratio_, call_seed_, dy, dx, 0.f);
  }
  void
  setSeed (std::uint64_t seed) override
  {
    seed_ = seed;
    calls_ = 0;
  }
  nlohmann::json
  state () const override
  {
    return nlohmann::json{{"seed", seed_}, {"calls", calls_}};
  }
  void
  setState (const nlohmann::json& s) override
  {
    const std::string w = where ("Dropout::setState");
    if (!s.is_object () || !s.contains ("seed") || !s.contains ("calls") || !s.at ("seed").is_number_unsigned ()
        || !s.at ("calls").is_number_unsigned ())
      throw InvalidInput (w + "state needs unsigned \"seed\" and \"calls\" (a CUDA Dropout state)");
    seed_ = s.at ("seed").get<std::uint64_t> ();
    calls_ = s.at ("calls").get<std::uint64_t> ();
  }

private:
  std::uint64_t seed_ = 1, calls_ = 0, call_seed_ = 0;
  bool masked_ = false;
};

} // namespace
} // namespace cuda

namespace layers {

Layer::Ptr
makeDropoutCuda (const LayerSpec& spec, const cuda::LayerArgs& args)
{
  return std::make_shared<cuda::CudaDropout> (spec, args.storage, args.ctx);
}

} // namespace layers
} // namespace dss
} // namespace pcl
