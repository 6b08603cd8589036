/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/tensor.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Hyper-parameters of SGDSolver (defaults: the paper's RPN training). */
struct SolverParams
{
  float base_lr = 1e-3f;       ///< learning rate at iteration 0
  float momentum = 0.9f;       ///< momentum of the velocity buffers
  float weight_decay = 5e-4f;  ///< L2 weight decay (times each Param's decay_mult)
  float gamma = 0.1f;          ///< factor applied to the learning rate every step_size iterations
  std::int64_t step_size = 0;  ///< iterations between learning-rate steps; 0 = constant learning rate
  std::uint64_t seed = 1;      ///< seed of the solver's RNG (sampling by the caller, see SGDSolver::rng())

  /** \brief {"base_lr", "momentum", "weight_decay", "gamma", "step_size", "seed"}. */
  nlohmann::json
  toJson () const;
  /** \brief Parse what toJson() writes; absent keys keep their defaults.
   * \throw InvalidInput on a wrong type or an out-of-range value (negative lr / decay / step, momentum not in
   * [0, 1), gamma <= 0). */
  static SolverParams
  fromJson (const nlohmann::json& j);
  /** \brief \throw InvalidInput when a value is out of range (see fromJson()). */
  void
  validate () const;
};

/** \brief Stochastic gradient descent with momentum, weight decay, a stepped learning rate and per-parameter
 * multipliers (Caffe's update rule):
 *
 *   lr_t  = base_lr * gamma^floor(t / step_size)
 *   g     = diff + weight_decay * decay_mult * w
 *   v     = momentum * v + lr_t * lr_mult * g
 *   w     = w - v
 *
 * Param::lr_mult / decay_mult come from the net (biases: lr x2, no decay). The update runs in float32 on the host
 * over fp32 master copies of the weights, so nets stored in half / bfloat16 or on a CUDA device train with fp32
 * master weights (the net's copy is refreshed after every update); for fp32 CPU nets the master copy is the
 * parameter itself.
 *
 * Checkpoints (saveCheckpoint()) are safetensors files holding the master weights, the velocity buffers
 * ("momentum/<param>"), and in the metadata the iteration, the hyper-parameters, the solver's RNG state and every
 * layer's state() (Dropout's RNG). A solver that loads one continues exactly where the saved one stopped: the same
 * inputs give bit-identical weights.
 */
class SGDSolver
{
public:
  /** \brief Shared pointer type. */
  using Ptr = std::shared_ptr<SGDSolver>;
  /** \brief Shared pointer to const. */
  using ConstPtr = std::shared_ptr<const SGDSolver>;

  /** \brief A solver for \a net (switched to Phase::Train) with \a params.
   * \throw InvalidInput when net is null or params are out of range. */
  SGDSolver (Net::Ptr net, const SolverParams& params = SolverParams ());

  /** \brief The net being trained. */
  Net&
  net () const
  {
    return *net_;
  }
  /** \brief The hyper-parameters. */
  const SolverParams&
  params () const
  {
    return params_;
  }
  /** \brief Number of updates applied so far. */
  std::int64_t
  iteration () const
  {
    return iter_;
  }
  /** \brief The learning rate the next update uses. */
  float
  learningRate () const;
  /** \brief The solver's random stream, for the caller's sampling (minibatches, anchors); its state is part of the
   * checkpoint. */
  std::mt19937_64&
  rng ()
  {
    return rng_;
  }

  /** \brief One training iteration on the inputs already in the net: zero the gradients, forward, backward,
   * update. Returns the loss of the forward pass. \throw InvalidInput when the loss is not finite (nothing is
   * updated then). */
  float
  step ();
  /** \brief Apply one update from the gradients now in the params' diffs and advance the iteration. */
  void
  applyUpdate ();

  /** \brief The velocity buffer of parameter \a name (float32, host). \throw InvalidInput when unknown. */
  const Tensor&
  velocity (const std::string& name) const;

  /** \brief Write the complete solver state to \a path (safetensors, atomically: temporary file + rename).
   * \throw IOError. */
  void
  saveCheckpoint (const std::string& path) const;
  /** \brief Restore the state written by saveCheckpoint() (the hyper-parameters too).
   * \throw IOError naming the file and the problem (not a checkpoint, a parameter missing or of another shape,
   * bad metadata); the solver and the net are unchanged then. */
  void
  loadCheckpoint (const std::string& path);

private:
  struct Slot
  {
    Param param;
    Tensor master;   ///< fp32 host weights (shares the blob's storage for fp32 CPU params)
    Tensor velocity; ///< fp32 host
    bool shared = false;
  };

  void
  syncToNet (Slot& s);

  Net::Ptr net_;
  SolverParams params_;
  std::int64_t iter_ = 0;
  std::mt19937_64 rng_;
  std::map<std::string, Slot> slots_;
};

} // namespace dss
} // namespace pcl
