/*
 * pcl_dss: SGD solver with momentum, weight decay, stepped learning rate, exact checkpoints.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/solver.h>
#include <pcl/dss/nets/weights.h>

#include <cmath>
#include <cstring>
#include <sstream>

namespace pcl {
namespace dss {

namespace {

const char* const kCheckpointFormat = "pcl_dss.sgd_checkpoint.v1";
const char* const kMomentumPrefix = "momentum/";

float
getFloat (const nlohmann::json& j, const char* key, float def, const char* where)
{
  if (!j.contains (key))
    return def;
  if (!j[key].is_number ())
    DSS_THROW (InvalidInput, where, std::string ("'") + key + "' must be a number");
  return j[key].get<float> ();
}

std::string
momentumName (const std::string& param)
{
  return kMomentumPrefix + param;
}

} // namespace

// ---- SolverParams ---------------------------------------------------------------------------------------------

nlohmann::json
SolverParams::toJson () const
{
  return {{"base_lr", base_lr}, {"momentum", momentum}, {"weight_decay", weight_decay},
          {"gamma", gamma},     {"step_size", step_size}, {"seed", seed}};
}

SolverParams
SolverParams::fromJson (const nlohmann::json& j)
{
  const char* where = "pcl::dss::SolverParams::fromJson";
  if (!j.is_object ())
    DSS_THROW (InvalidInput, where, "solver parameters must be a JSON object");
  SolverParams p;
  for (auto it = j.begin (); it != j.end (); ++it)
    if (it.key () != "base_lr" && it.key () != "momentum" && it.key () != "weight_decay" && it.key () != "gamma" &&
        it.key () != "step_size" && it.key () != "seed")
      DSS_THROW (InvalidInput, where, "unknown key '" + it.key () + "'");
  p.base_lr = getFloat (j, "base_lr", p.base_lr, where);
  p.momentum = getFloat (j, "momentum", p.momentum, where);
  p.weight_decay = getFloat (j, "weight_decay", p.weight_decay, where);
  p.gamma = getFloat (j, "gamma", p.gamma, where);
  if (j.contains ("step_size")) {
    if (!j["step_size"].is_number_integer ())
      DSS_THROW (InvalidInput, where, "'step_size' must be an integer");
    p.step_size = j["step_size"].get<std::int64_t> ();
  }
  if (j.contains ("seed")) {
    if (!j["seed"].is_number_unsigned ())
      DSS_THROW (InvalidInput, where, "'seed' must be a non-negative integer");
    p.seed = j["seed"].get<std::uint64_t> ();
  }
  p.validate ();
  return p;
}

void
SolverParams::validate () const
{
  const char* where = "pcl::dss::SolverParams::validate";
  if (!std::isfinite (base_lr) || base_lr < 0.f)
    DSS_THROW (InvalidInput, where, "base_lr must be finite and >= 0, got " + std::to_string (base_lr));
  if (!std::isfinite (momentum) || momentum < 0.f || momentum >= 1.f)
    DSS_THROW (InvalidInput, where, "momentum must be in [0, 1), got " + std::to_string (momentum));
  if (!std::isfinite (weight_decay) || weight_decay < 0.f)
    DSS_THROW (InvalidInput, where, "weight_decay must be finite and >= 0, got " + std::to_string (weight_decay));
  if (!std::isfinite (gamma) || gamma <= 0.f)
    DSS_THROW (InvalidInput, where, "gamma must be finite and > 0, got " + std::to_string (gamma));
  if (step_size < 0)
    DSS_THROW (InvalidInput, where, "step_size must be >= 0, got " + std::to_string (step_size));
}

// ---- SGDSolver ------------------------------------------------------------------------------------------------

SGDSolver::SGDSolver (Net::Ptr net, const SolverParams& params) : net_ (std::move (net)), params_ (params)
{
  if (!net_)
    DSS_THROW (InvalidInput, "pcl::dss::SGDSolver::SGDSolver", "null net");
  params_.validate ();
  rng_.seed (params_.seed);
  if (net_->phase () != Phase::Train)
    net_->setPhase (Phase::Train);
  for (const auto& kv : net_->params ()) {
    Slot s;
    s.param = kv.second;
    if (!s.param.blob)
      DSS_THROW (InvalidInput, "pcl::dss::SGDSolver::SGDSolver", "parameter '" + kv.first + "' has no blob");
    const Tensor& w = s.param.blob->data;
    s.shared = (w.dtype () == DType::Float32 && w.device () == Device::CPU);
    if (s.shared)
      s.master = w;
    else
      s.master = w.to (Device::CPU).cast (DType::Float32).clone ();
    s.velocity = Tensor::zeros (w.shape (), DType::Float32, Device::CPU);
    slots_.emplace (kv.first, std::move (s));
  }
}

float
SGDSolver::learningRate () const
{
  if (params_.step_size <= 0)
    return params_.base_lr;
  const double k = static_cast<double> (iter_ / params_.step_size);
  return static_cast<float> (static_cast<double> (params_.base_lr) * std::pow (static_cast<double> (params_.gamma), k));
}

float
SGDSolver::step ()
{
  net_->zeroParamDiffs ();
  const float loss = net_->forward ();
  if (!std::isfinite (loss))
    DSS_THROW (InvalidInput, "pcl::dss::SGDSolver::step",
               "loss is not finite (" + std::to_string (loss) + ") at iteration " + std::to_string (iter_));
  net_->backward ();
  applyUpdate ();
  return loss;
}

void
SGDSolver::applyUpdate ()
{
  const float lr = learningRate ();
  const float mom = params_.momentum;
  for (auto& kv : slots_) {
    Slot& s = kv.second;
    Blob& b = *s.param.blob;
    if (b.diff.numel () != s.master.numel ())
      DSS_THROW (InvalidInput, "pcl::dss::SGDSolver::applyUpdate",
                 "parameter '" + kv.first + "' has no gradient of its shape (" + b.diff.toString () + ")");
    const float rate = lr * s.param.lr_mult;
    const float decay = params_.weight_decay * s.param.decay_mult;
    std::vector<float> gbuf;
    const float* g;
    if (b.diff.dtype () == DType::Float32 && b.diff.device () == Device::CPU)
      g = b.diff.data<float> ();
    else {
      gbuf = b.diff.toVector ();
      g = gbuf.data ();
    }
    float* w = s.master.data<float> ();
    float* v = s.velocity.data<float> ();
    const std::int64_t n = s.master.numel ();
    for (std::int64_t i = 0; i < n; ++i) {
      const float gi = decay != 0.f ? g[i] + decay * w[i] : g[i];
      v[i] = mom * v[i] + rate * gi;
      w[i] -= v[i];
    }
    if (!s.shared)
      syncToNet (s);
  }
  ++iter_;
}

void
SGDSolver::syncToNet (Slot& s)
{
  s.param.blob->data.copyFrom (s.master);
}

const Tensor&
SGDSolver::velocity (const std::string& name) const
{
  auto it = slots_.find (name);
  if (it == slots_.end ())
    DSS_THROW (InvalidInput, "pcl::dss::SGDSolver::velocity", "no parameter '" + name + "'");
  return it->second.velocity;
}

void
SGDSolver::saveCheckpoint (const std::string& path) const
{
  WeightFile f;
  for (const auto& kv : slots_) {
    const Slot& s = kv.second;
    auto rec = [&] (const std::string& name, const Tensor& t) {
      WeightRecord r;
      r.name = name;
      r.dtype = DType::Float32;
      r.shape = t.shape ();
      r.bytes.resize (t.bytes ());
      if (t.bytes ())
        std::memcpy (r.bytes.data (), t.data<float> (), t.bytes ());
      return r;
    };
    f.add (rec (kv.first, s.master));
    f.add (rec (momentumName (kv.first), s.velocity));
  }
  nlohmann::json layer_state = nlohmann::json::object ();
  for (const auto& l : net_->layers ()) {
    nlohmann::json st = l->state ();
    if (!st.is_null ())
      layer_state[l->name ()] = st;
  }
  std::ostringstream rs;
  rs << rng_;
  f.metadata["format"] = kCheckpointFormat;
  f.metadata["net"] = net_->name ();
  f.metadata["iteration"] = std::to_string (iter_);
  f.metadata["solver"] = params_.toJson ().dump ();
  f.metadata["rng"] = rs.str ();
  f.metadata["layer_state"] = layer_state.dump ();
  writeSafetensors (path, f);
}

void
SGDSolver::loadCheckpoint (const std::string& path)
{
  const WeightFile f = readSafetensors (path);
  auto meta = [&] (const char* key) -> const std::string& {
    auto it = f.metadata.find (key);
    if (it == f.metadata.end ())
      throw IOError (path, std::string ("not a solver checkpoint: metadata '") + key + "' missing");
    return it->second;
  };
  if (meta ("format") != kCheckpointFormat)
    throw IOError (path, "not a solver checkpoint: format '" + meta ("format") + "'");

  // Parse and check everything before changing anything.
  std::int64_t iter = 0;
  {
    const std::string& s = meta ("iteration");
    std::size_t used = 0;
    try {
      iter = std::stoll (s, &used);
    }
    catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size () || iter < 0)
      throw IOError (path, "bad iteration '" + s + "'");
  }
  SolverParams params;
  nlohmann::json layer_state;
  try {
    params = SolverParams::fromJson (nlohmann::json::parse (meta ("solver")));
    layer_state = nlohmann::json::parse (meta ("layer_state"));
  }
  catch (const nlohmann::json::exception& e) {
    throw IOError (path, std::string ("bad solver metadata: ") + e.what ());
  }
  catch (const InvalidInput& e) {
    throw IOError (path, std::string ("bad solver parameters: ") + e.what ());
  }
  if (!layer_state.is_object ())
    throw IOError (path, "bad layer_state metadata (not an object)");
  std::mt19937_64 rng;
  {
    std::istringstream rs (meta ("rng"));
    rs >> rng;
    if (rs.fail ())
      throw IOError (path, "bad rng state");
  }
  for (const auto& kv : slots_) {
    for (const std::string& name : {kv.first, momentumName (kv.first)}) {
      const WeightRecord* r = f.find (name);
      if (!r)
        throw IOError (path, "tensor '" + name + "' missing from the checkpoint");
      if (r->dtype != DType::Float32 || r->shape != kv.second.master.shape ())
        throw IOError (path, "tensor '" + name + "': checkpoint has " + shapeToString (r->shape) + " " +
                                 toString (r->dtype) + ", the net has " + shapeToString (kv.second.master.shape ()) +
                                 " float32");
    }
  }
  if (f.tensors.size () != 2 * slots_.size ())
    for (const auto& t : f.tensors) {
      const std::string base =
          t.name.rfind (kMomentumPrefix, 0) == 0 ? t.name.substr (std::strlen (kMomentumPrefix)) : t.name;
      if (!slots_.count (base))
        throw IOError (path, "tensor '" + t.name + "' of the checkpoint is no parameter of the net");
    }
  for (const auto& l : net_->layers ()) {
    const bool has = !l->state ().is_null ();
    if (has != layer_state.contains (l->name ()))
      throw IOError (path, "state of layer '" + l->name () + (has ? "' missing from" : "' unexpected in") +
                               " the checkpoint");
  }
  for (auto it = layer_state.begin (); it != layer_state.end (); ++it) {
    bool found = false;
    for (const auto& l : net_->layers ())
      found = found || l->name () == it.key ();
    if (!found)
      throw IOError (path, "checkpoint has state for layer '" + it.key () + "' which the net does not have");
  }

  // Commit. Layer states first: setState validates and is the only step that may still throw.
  for (const auto& l : net_->layers ())
    if (layer_state.contains (l->name ())) {
      try {
        l->setState (layer_state[l->name ()]);
      }
      catch (const Exception& e) {
        throw IOError (path, "layer '" + l->name () + "': " + e.what ());
      }
    }
  for (auto& kv : slots_) {
    Slot& s = kv.second;
    const WeightRecord* w = f.find (kv.first);
    const WeightRecord* v = f.find (momentumName (kv.first));
    if (s.master.bytes ())
      std::memcpy (s.master.data<float> (), w->bytes.data (), s.master.bytes ());
    if (s.velocity.bytes ())
      std::memcpy (s.velocity.data<float> (), v->bytes.data (), s.velocity.bytes ());
    if (!s.shared)
      syncToNet (s);
  }
  params_ = params;
  iter_ = iter;
  rng_ = rng;
}

} // namespace dss
} // namespace pcl
