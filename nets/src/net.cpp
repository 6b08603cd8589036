/*
 * pcl_dss: Net -- a JSON spec (net_spec.cpp) on a backend: layers, blobs, shape inference, passes; the memory plan is
 * memory_plan.cpp.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/net_layers.h"
#include "memory_plan.h"
#include "net_spec.h"
#include "param_utils.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/net.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <unordered_map>

namespace pcl {
namespace dss {

std::string
Net::MemoryReport::toString () const
{
  auto mib = [] (std::size_t b) { return std::to_string (static_cast<double> (b) / (1024.0 * 1024.0)).substr (0, 8); };
  return "activations " + mib (activations) + " MiB, activation diffs " + mib (activation_diffs) + " MiB, params "
         + mib (params) + " MiB, workspace " + mib (workspace) + " MiB, total " + mib (total ()) + " MiB";
}

Net::Net (const nlohmann::json& spec, Backend::Ptr backend, Phase phase, std::uint64_t seed)
    : backend_ (std::move (backend)), phase_ (phase)
{
  if (!backend_)
    DSS_THROW (InvalidInput, "pcl::dss::Net::Net", "no backend");
  build (spec);
  reshape ();
  initWeights (seed);
}

Net::Ptr
Net::fromFile (const std::string& path, Backend::Ptr backend, Phase phase, std::uint64_t seed)
{
  std::ifstream in (path);
  if (!in)
    throw IOError (path, "cannot open the net spec");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse (in);
  } catch (const nlohmann::json::exception& e) {
    std::string m = e.what ();
    std::replace (m.begin (), m.end (), '\n', ' ');
    throw IOError (path, "not valid JSON: " + m);
  }
  try {
    return std::make_shared<Net> (j, std::move (backend), phase, seed);
  } catch (const IOError&) {
    throw;
  } catch (const Exception& e) {
    throw IOError (path, e.what ());
  }
}

void
Net::build (const nlohmann::json& spec)
{
  NetSpec parsed = parseNetSpec (spec);
  if (parsed.has_name)
    name_ = parsed.name;
  const std::vector<LayerSpec>& final_specs = parsed.layers;

  // create layers and blobs
  auto blobFor = [&] (const std::string& n) -> Blob* {
    auto it = blobs_.find (n);
    if (it != blobs_.end ())
      return it->second.get ();
    auto b = std::make_shared<Blob> ();
    b->name = n;
    b->data.resize ({}, backend_->storage (), backend_->device ());
    b->diff.resize ({}, backend_->storage (), backend_->device ());
    blobs_[n] = b;
    order_.push_back (n);
    return b.get ();
  };
  std::set<std::string> consumed;
  for (const auto& fs : final_specs)
    for (const auto& b : fs.bottoms)
      consumed.insert (b);
  std::set<std::string> needs_grad;
  for (const auto& fs : final_specs) {
    Node node;
    if (layers::isInputType (fs.type)) {
      node.layer = std::make_shared<layers::InputLayer> (fs);
      node.input = true;
      inputs_.push_back (fs.tops[0]);
    } else if (fs.type == "Reshape")
      node.layer = layers::makeReshapeLayer (fs);
    else
      node.layer = backend_->createLayer (fs);
    for (const auto& b : fs.bottoms) {
      node.bottoms.push_back (blobFor (b));
      node.propagate.push_back (needs_grad.count (b) > 0);
    }
    for (const auto& t : fs.tops)
      node.tops.push_back (blobFor (t));
    if (node.layer->isLoss ())
      node.loss_weight
          = param::getFloat (fs.params, "loss_weight", 1.f, "[pcl::dss::Net::build] layer '" + fs.name + "': ");
    node.layer->setPhase (phase_);
    nodes_.push_back (std::move (node));
    layers_.push_back (nodes_.back ().layer);
  }
  for (const auto& fs : final_specs)
    for (const auto& t : fs.tops)
      if (!consumed.count (t))
        outputs_.push_back (t);
  (void)needs_grad;
}

void
Net::reshape ()
{
  for (auto& n : nodes_) {
    n.layer->reshape (n.bottoms, n.tops);
    if (n.layer->isLoss () && n.tops[0]->data.shape () != Shape{1})
      DSS_THROW (InvalidInput, "pcl::dss::Net::reshape", "loss layer '" + n.layer->name () + "' must have a [1] top");
  }
  // which blobs carry gradients: tops of layers with parameters or with a bottom that carries them
  std::set<const Blob*> grad;
  for (auto& n : nodes_) {
    bool g = !n.layer->params ().empty ();
    for (std::size_t i = 0; i < n.bottoms.size (); ++i) {
      n.propagate[i] = grad.count (n.bottoms[i]) > 0;
      g = g || n.propagate[i];
    }
    n.run_backward = g && !n.input;
    if (g)
      for (Blob* t : n.tops)
        grad.insert (t);
  }
  planMemory ();
}

void
Net::reshapeInput (const std::string& input, const Shape& shape)
{
  reshapeInputs ({{input, shape}});
}

void
Net::reshapeInputs (const std::map<std::string, Shape>& shapes)
{
  std::vector<std::pair<layers::InputLayer*, Shape>> old;
  for (const auto& kv : shapes) {
    layers::InputLayer* in = nullptr;
    for (auto& n : nodes_)
      if (n.input && n.tops[0]->name == kv.first)
        in = static_cast<layers::InputLayer*> (n.layer.get ());
    if (!in) {
      for (auto it = old.rbegin (); it != old.rend (); ++it)
        it->first->setShape (it->second);
      DSS_THROW (InvalidInput, "pcl::dss::Net::reshapeInput", "net '" + name_ + "' has no input '" + kv.first + "'");
    }
    old.emplace_back (in, blob (kv.first).data.shape ());
    in->setShape (kv.second);
  }
  try {
    reshape ();
  } catch (const Exception&) {
    for (auto it = old.rbegin (); it != old.rend (); ++it) // leave the net as it was
      it->first->setShape (it->second);
    reshape ();
    throw;
  }
}

void
Net::keepBlobs (const std::vector<std::string>& names)
{
  for (const auto& n : names)
    if (!hasBlob (n))
      DSS_THROW (InvalidInput, "pcl::dss::Net::keepBlobs", "net '" + name_ + "' has no blob '" + n + "'");
  keep_ = names;
  planMemory ();
}

void
Net::planMemory ()
{
  std::vector<PlanStep> steps;
  for (const Node& node : nodes_)
    steps.push_back (PlanStep{node.layer.get (), &node.bottoms, &node.tops, node.input});
  std::vector<Blob*> blobs;
  for (auto& kv : blobs_)
    blobs.push_back (kv.second.get ());
  std::vector<const Blob*> pinned;
  for (const auto& o : outputs_)
    pinned.push_back (blobs_.at (o).get ());
  for (const auto& k : keep_)
    pinned.push_back (blobs_.at (k).get ());
  pcl::dss::planMemory (steps, blobs, pinned, phase_);
}

void
Net::setPhase (Phase p)
{
  phase_ = p;
  for (auto& l : layers_)
    l->setPhase (p);
  planMemory ();
}

float
Net::forward ()
{
  double loss = 0.0;
  for (auto& n : nodes_) {
    n.layer->forward (n.bottoms, n.tops);
    if (n.layer->isLoss () && n.loss_weight != 0.f)
      loss += static_cast<double> (n.loss_weight) * n.tops[0]->data.toVector ()[0];
  }
  backend_->synchronize ();
  return static_cast<float> (loss);
}

void
Net::backward ()
{
  if (phase_ != Phase::Train)
    DSS_THROW (InvalidInput, "pcl::dss::Net::backward", "net '" + name_ + "' is in the test phase");
  std::set<const Blob*> loss_tops;
  for (auto& n : nodes_)
    if (n.layer->isLoss ()) {
      n.tops[0]->diff.resize ({1});
      n.tops[0]->diff.fill (n.loss_weight);
      loss_tops.insert (n.tops[0]);
    }
  for (const auto& o : outputs_) {
    Blob& b = *blobs_.at (o);
    if (!loss_tops.count (&b))
      b.diff.zero ();
  }
  for (auto it = nodes_.rbegin (); it != nodes_.rend (); ++it)
    if (it->run_backward)
      it->layer->backward (it->tops, it->propagate, it->bottoms);
  backend_->synchronize ();
}

void
Net::zeroParamDiffs ()
{
  for (auto& kv : params ())
    kv.second.blob->diff.zero ();
}

namespace {
/** FNV-1a: a stable per-name stream, so weights do not depend on the order of the layers in the file. */
std::uint64_t
nameHash (const std::string& s, std::uint64_t seed)
{
  std::uint64_t h = 1469598103934665603ull ^ (seed * 0x9e3779b97f4a7c15ull);
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}
} // namespace

void
Net::initWeights (std::uint64_t seed)
{
  for (auto& n : nodes_) {
    n.layer->setSeed (nameHash (n.layer->name (), seed));
    const auto& p = n.layer->spec ().params;
    const std::string w = "[pcl::dss::Net::initWeights] layer '" + n.layer->name () + "': ";
    for (auto& prm : n.layer->params ()) {
      Tensor& t = prm.blob->data;
      const bool is_bias
          = prm.blob->name.size () >= 5 && prm.blob->name.compare (prm.blob->name.size () - 5, 5, ".bias") == 0;
      if (is_bias) {
        t.fill (param::getFloat (p, "bias_value", 0.f, w));
        continue;
      }
      const std::int64_t fan_in = t.rank () > 0 && t.dim (0) > 0 ? t.numel () / t.dim (0) : 1;
      const float stdv = param::getFloat (
          p, "weight_std",
          static_cast<float> (std::sqrt (2.0 / static_cast<double> (std::max<std::int64_t> (fan_in, 1)))), w);
      std::mt19937_64 rng (nameHash (prm.blob->name, seed));
      std::normal_distribution<float> nd (0.f, stdv);
      std::vector<float> v (static_cast<std::size_t> (t.numel ()));
      for (auto& x : v)
        x = nd (rng);
      t.copyFrom (Tensor::fromVector ({t.numel ()}, v));
      prm.blob->diff.resize (t.shape (), t.dtype (), t.device ());
      prm.blob->diff.zero ();
    }
  }
}

bool
Net::hasBlob (const std::string& name) const
{
  return blobs_.count (name) > 0;
}

Blob&
Net::blob (const std::string& name)
{
  auto it = blobs_.find (name);
  if (it == blobs_.end ())
    DSS_THROW (InvalidInput, "pcl::dss::Net::blob", "net '" + name_ + "' has no blob '" + name + "'");
  return *it->second;
}

const Blob&
Net::blob (const std::string& name) const
{
  auto it = blobs_.find (name);
  if (it == blobs_.end ())
    DSS_THROW (InvalidInput, "pcl::dss::Net::blob", "net '" + name_ + "' has no blob '" + name + "'");
  return *it->second;
}

std::vector<std::string>
Net::blobNames () const
{
  return order_;
}

Layer&
Net::layer (const std::string& name) const
{
  for (const auto& l : layers_)
    if (l->name () == name)
      return *l;
  DSS_THROW (InvalidInput, "pcl::dss::Net::layer", "net '" + name_ + "' has no layer '" + name + "'");
}

std::map<std::string, Param>
Net::params () const
{
  std::map<std::string, Param> out;
  for (const auto& l : layers_)
    for (const auto& p : l->params ())
      if (!out.emplace (p.blob->name, p).second)
        DSS_THROW (InvalidInput, "pcl::dss::Net::params", "duplicate parameter name '" + p.blob->name + "'");
  return out;
}

double
Net::flops () const
{
  double f = 0.0;
  for (const auto& l : layers_)
    f += l->flops ();
  return f;
}

Net::MemoryReport
Net::memory () const
{
  MemoryReport r;
  std::set<const Storage*> seen;
  for (const auto& kv : blobs_) {
    const Storage* s = kv.second->data.storage ().get ();
    if (s && seen.insert (s).second)
      r.activations += s->bytes ();
    const Storage* d = kv.second->diff.storage ().get ();
    if (d && seen.insert (d).second)
      r.activation_diffs += d->bytes ();
  }
  for (const auto& l : layers_) {
    for (const auto& p : l->params ()) {
      for (const Tensor* t : {&p.blob->data, &p.blob->diff}) {
        const Storage* s = t->storage ().get ();
        if (s && seen.insert (s).second)
          r.params += s->bytes ();
      }
    }
    r.workspace += l->workspaceBytes ();
  }
  r.workspace += backend_->workspaceBytes ();
  return r;
}

} // namespace dss
} // namespace pcl
