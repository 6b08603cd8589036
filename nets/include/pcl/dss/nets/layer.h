/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/tensor.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {

/** \brief A named value of a net with its gradient (Caffe/Marvin style). diff has data's shape while the net
 *  trains; in the test phase it stays empty. */
struct Blob
{
  /** \brief Shared pointer type. */
  using Ptr = std::shared_ptr<Blob>;
  /** \brief Blob name (a layer top, or "<layer>.weight" / "<layer>.bias" for parameters). */
  std::string name;
  /** \brief The values. */
  Tensor data;
  /** \brief d(loss)/d(data), same shape as data when allocated. */
  Tensor diff;

  /** \brief Resize data to \a shape; diff too when \a with_diff, else diff is released. */
  void
  reshape (const Shape& shape, bool with_diff);
};

/** \brief A learnable parameter: its blob and the solver's multipliers (Caffe convention: weights 1 / 1, biases
 *  lr 2 / decay 0; a spec may override them with "lr_mult": [w, b] and "decay_mult": [w, b]). */
struct Param
{
  /** \brief The parameter (data = value, diff = gradient accumulated by backward()). */
  Blob* blob = nullptr;
  /** \brief Learning-rate multiplier. */
  float lr_mult = 1.f;
  /** \brief Weight-decay multiplier. */
  float decay_mult = 1.f;
};

/** \brief One layer of a net spec: {"name", "type", "bottoms": [...], "tops": [...], "params": {...}}. */
struct LayerSpec
{
  /** \brief Unique layer name. */
  std::string name;
  /** \brief Layer type string: Input, Conv, Pool, ReLU, InnerProduct, Dropout, Concat, ROIPooling,
   *  SoftmaxWithLoss, SmoothL1Loss, Reshape. */
  std::string type;
  /** \brief Names of the input blobs. */
  std::vector<std::string> bottoms;
  /** \brief Names of the output blobs. */
  std::vector<std::string> tops;
  /** \brief Type-specific parameters (see docs/nets.md). */
  nlohmann::json params = nlohmann::json::object ();

  /** \brief Parse one entry of a spec's "layers" array; throws InvalidInput naming the layer on a malformed
   *  entry. */
  static LayerSpec
  fromJson (const nlohmann::json& j);
  /** \brief The JSON form (round-trips through fromJson). */
  nlohmann::json
  toJson () const;
};

/** \brief Train (dropout active, diffs kept) or test (dropout identity, diffs freed, activations reused). */
enum class Phase
{
  Train,
  Test
};

/** \brief Base of every layer. Device-agnostic: a Backend creates the implementation for its device.
 *
 * Protocol (driven by Net):
 *  - reshape(bottom, top): check the bottoms (InvalidInput "[pcl::dss::Layer::reshape] layer 'x' (Conv): ..."),
 *    resize the tops (Tensor::resize: shapes only, storage is allocated lazily), create the parameter blobs on the
 *    first call (weights are filled by Net::initWeights or a weights file). Tops get the backend's storage dtype
 *    and device; the Net allocates diffs of the same shape in the train phase.
 *  - forward(bottom, top): compute top data from bottom data.
 *  - backward(top, propagate_down, bottom): from top diffs, ACCUMULATE parameter gradients into the params' diff
 *    (the solver zeroes them per iteration) and WRITE (overwrite) bottom diffs where propagate_down[i] is true.
 *  - Loss layers (isLoss()) have a top [1] holding the loss; their backward scales by top[0]->diff (the Net sets it
 *    to the spec's "loss_weight", default 1).
 */
class Layer
{
public:
  /** \brief Shared pointer type. */
  using Ptr = std::shared_ptr<Layer>;
  /** \brief Shared pointer to const. */
  using ConstPtr = std::shared_ptr<const Layer>;

  /** \brief Keep the spec. */
  explicit Layer (LayerSpec spec) : spec_ (std::move (spec)) {}
  virtual ~Layer () = default;
  Layer (const Layer&) = delete;
  Layer&
  operator= (const Layer&) = delete;

  /** \brief The spec the layer was made from. */
  const LayerSpec&
  spec () const
  {
    return spec_;
  }
  /** \brief Layer name. */
  const std::string&
  name () const
  {
    return spec_.name;
  }
  /** \brief Layer type string. */
  const std::string&
  type () const
  {
    return spec_.type;
  }

  /** \brief Check bottoms and set the top shapes (see the class comment). */
  virtual void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) = 0;
  /** \brief Compute the tops. */
  virtual void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) = 0;
  /** \brief Gradients (see the class comment). */
  virtual void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& propagate_down,
            const std::vector<Blob*>& bottom) = 0;
  /** \brief The learnable parameters (empty for most layers); valid after the first reshape. */
  virtual std::vector<Param>
  params ()
  {
    return {};
  }
  /** \brief True for loss layers (top[0] is a [1] loss). */
  virtual bool
  isLoss () const
  {
    return false;
  }
  /** \brief Index of the bottom whose storage top[0] shares (Reshape), or -1. */
  virtual int
  aliasedBottom () const
  {
    return -1;
  }
  /** \brief True when the layer can take bottoms and write tops in its backend's private (native, e.g. oneDNN's
   *  blocked) layout in Phase::Test. Blobs stay plain NC[D]HW unless the Net hands out native ones with
   *  setNativeLayout(). */
  virtual bool
  supportsNativeLayout () const
  {
    return false;
  }
  /** \brief Set by the Net after every reshape / phase change: \a bottoms[i] tells that bottom i arrives in the
   *  backend's native layout (as its producer left it), \a tops[j] that top j may be left in it, because only
   *  layers that support it read that blob and nobody else (the caller, an output, a kept blob) does. All false in
   *  Phase::Train. Only called on layers for which supportsNativeLayout() is true. */
  virtual void
  setNativeLayout (const std::vector<bool>& bottoms, const std::vector<bool>& tops)
  {
    (void)bottoms;
    (void)tops;
  }
  /** \brief Forward floating-point operations (2 per multiply-add) for the current shapes; 0 when negligible. */
  virtual double
  flops () const
  {
    return 0.0;
  }
  /** \brief Bytes of scratch / cached buffers the layer holds (reordered weights, primitive workspaces). */
  virtual std::size_t
  workspaceBytes () const
  {
    return 0;
  }
  /** \brief Switch phase (Dropout is the identity in Phase::Test). */
  virtual void
  setPhase (Phase p)
  {
    phase_ = p;
  }
  /** \brief Current phase. */
  Phase
  phase () const
  {
    return phase_;
  }
  /** \brief Seed the layer's random stream (Dropout); no-op for deterministic layers. */
  virtual void
  setSeed (std::uint64_t seed)
  {
    (void)seed;
  }
  /** \brief Serialisable state beyond the parameters (e.g. Dropout's RNG state) for checkpoints; null if none. */
  virtual nlohmann::json
  state () const
  {
    return nullptr;
  }
  /** \brief Restore what state() returned; throws InvalidInput on a malformed state. */
  virtual void
  setState (const nlohmann::json& s)
  {
    (void)s;
  }

protected:
  /** \brief "[pcl::dss::<fn>] layer 'name' (Type): " prefix for messages (throw InvalidInput (where ("Conv::reshape") + "...")). */
  std::string
  where (const char* fn) const;

  /** \brief The spec. */
  LayerSpec spec_;
  /** \brief Current phase. */
  Phase phase_ = Phase::Test;
};

/** \brief Parsed geometry of a Conv or Pool layer (per spatial axis, 2 or 3 of them). */
struct WindowParams
{
  /** \brief Kernel extent per spatial axis. */
  std::vector<std::int64_t> kernel;
  /** \brief Stride per spatial axis. */
  std::vector<std::int64_t> stride;
  /** \brief Padding (both sides) per spatial axis. */
  std::vector<std::int64_t> pad;

  /** \brief Parse "kernel", "stride" (default \a default_stride_is_kernel ? kernel : 1), "pad" (default 0) from
   *  \a p; an int means the same value on every axis; \a spatial_rank is used when "kernel" is an int. Throws
   *  InvalidInput (prefixed by \a where) on bad values. */
  static WindowParams
  parse (const nlohmann::json& p, int spatial_rank, bool default_stride_is_kernel, const std::string& where);
  /** \brief Output extent of axis \a i for input extent \a in: floor((in + 2 pad - kernel) / stride) + 1. */
  std::int64_t
  outSize (std::size_t i, std::int64_t in) const
  {
    return (in + 2 * pad[i] - kernel[i]) / stride[i] + 1;
  }
};

/** \brief Softmax-loss and smooth-L1 normalisation: divide the summed loss by the number of non-ignored elements
 *  ("valid"), by the batch size ("batch"), by the sum of the weights ("weights"), or not at all ("none"). */
enum class LossNormalization
{
  Valid,
  Batch,
  Weights,
  None
};

} // namespace dss
} // namespace pcl
