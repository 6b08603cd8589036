/*
 * pcl_dss: Net -- a JSON spec on a backend: topological sort, automatic splits, shape inference, memory plan.
 * SPDX-License-Identifier: BSD-3-Clause
 */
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
namespace {

/** Input / Data: a named blob the caller fills; shape from params "shape" or Net::reshapeInput. */
class InputLayer : public Layer
{
public:
  explicit InputLayer (LayerSpec spec) : Layer (std::move (spec))
  {
    const std::string w = where ("Input::Input");
    if (spec_.tops.size () != 1 || !spec_.bottoms.empty ())
      throw InvalidInput (w + "needs exactly one top and no bottoms");
    if (!spec_.params.contains ("shape") || !spec_.params.at ("shape").is_array () ||
        spec_.params.at ("shape").empty ())
      throw InvalidInput (w + "needs \"shape\": [N, C, ...]");
    for (const auto& d : spec_.params.at ("shape")) {
      if (!d.is_number_integer () || d.get<std::int64_t> () < 1 || d.get<std::int64_t> () > (1ll << 31))
        throw InvalidInput (w + "\"shape\" must hold positive integers");
      shape_.push_back (d.get<std::int64_t> ());
    }
    shapeNumel (shape_);
  }
  void
  setShape (const Shape& s)
  {
    for (auto d : s)
      if (d < 1)
        throw InvalidInput (where ("Net::reshapeInput") + "shape " + shapeToString (s) + " has a dimension < 1");
    shapeNumel (s);
    shape_ = s;
  }
  void
  reshape (const std::vector<Blob*>&, const std::vector<Blob*>& top) override
  {
    top[0]->data.resize (shape_);
  }
  void
  forward (const std::vector<Blob*>&, const std::vector<Blob*>&) override
  {}
  void
  backward (const std::vector<Blob*>&, const std::vector<bool>&, const std::vector<Blob*>&) override
  {}

private:
  Shape shape_;
};

/** Reshape: a view of the bottom (data, and diff while training) with Caffe's 0 / -1 rules. */
class ReshapeLayer : public Layer
{
public:
  explicit ReshapeLayer (LayerSpec spec) : Layer (std::move (spec))
  {
    const std::string w = where ("Reshape::Reshape");
    if (!spec_.params.contains ("shape") || !spec_.params.at ("shape").is_array () ||
        spec_.params.at ("shape").empty ())
      throw InvalidInput (w + "needs \"shape\" (0 = copy the input's dimension, -1 = inferred)");
    int infer = 0;
    for (const auto& d : spec_.params.at ("shape")) {
      if (!d.is_number_integer () || d.get<std::int64_t> () < -1 || d.get<std::int64_t> () > (1ll << 40))
        throw InvalidInput (w + "\"shape\" must hold integers >= -1");
      spec_shape_.push_back (d.get<std::int64_t> ());
      infer += spec_shape_.back () == -1;
    }
    if (infer > 1)
      throw InvalidInput (w + "\"shape\" may hold at most one -1");
  }
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const std::string w = where ("Reshape::reshape");
    param::checkCounts (bottom, top, 1, 1, 1, w);
    const Shape& in = bottom[0]->data.shape ();
    Shape out;
    std::int64_t known = 1;
    int infer_at = -1;
    for (std::size_t i = 0; i < spec_shape_.size (); ++i) {
      std::int64_t d = spec_shape_[i];
      if (d == 0) {
        if (i >= in.size ())
          throw InvalidInput (w + "0 at axis " + std::to_string (i) + " but the input " + shapeToString (in) +
                              " has no such axis");
        d = in[i];
      }
      if (d == -1)
        infer_at = static_cast<int> (i);
      else
        known *= d;
      out.push_back (d);
    }
    const std::int64_t n = bottom[0]->data.numel ();
    if (infer_at >= 0) {
      if (known == 0 || n % known != 0)
        throw InvalidInput (w + "cannot reshape " + shapeToString (in) + " to " + shapeToString (spec_shape_));
      out[static_cast<std::size_t> (infer_at)] = n / known;
    }
    if (shapeNumel (out) != n)
      throw InvalidInput (w + "cannot reshape " + shapeToString (in) + " to " + shapeToString (out) +
                          " (element counts differ)");
    top[0]->data.resize (out);
  }
  int
  aliasedBottom () const override
  {
    return 0;
  }
  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    const Shape s = top[0]->data.shape ();
    top[0]->data = bottom[0]->data.view (s);
    if (!bottom[0]->diff.empty ())
      top[0]->diff = bottom[0]->diff.view (s);
  }
  void
  backward (const std::vector<Blob*>&, const std::vector<bool>&, const std::vector<Blob*>&) override
  {} // the top's diff is a view of the bottom's

private:
  Shape spec_shape_;
};

bool
isInputType (const std::string& t)
{
  return t == "Input" || t == "Data";
}

} // namespace

std::string
Net::MemoryReport::toString () const
{
  auto mib = [] (std::size_t b) { return std::to_string (static_cast<double> (b) / (1024.0 * 1024.0)).substr (0, 8); };
  return "activations " + mib (activations) + " MiB, activation diffs " + mib (activation_diffs) + " MiB, params " +
         mib (params) + " MiB, workspace " + mib (workspace) + " MiB, total " + mib (total ()) + " MiB";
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
  }
  catch (const nlohmann::json::exception& e) {
    std::string m = e.what ();
    std::replace (m.begin (), m.end (), '\n', ' ');
    throw IOError (path, "not valid JSON: " + m);
  }
  try {
    return std::make_shared<Net> (j, std::move (backend), phase, seed);
  }
  catch (const IOError&) {
    throw;
  }
  catch (const Exception& e) {
    throw IOError (path, e.what ());
  }
}

void
Net::build (const nlohmann::json& spec)
{
  const std::string fn = "pcl::dss::Net::build";
  if (!spec.is_object ())
    DSS_THROW (InvalidInput, fn, "the net spec is not a JSON object");
  if (spec.contains ("name")) {
    if (!spec.at ("name").is_string ())
      DSS_THROW (InvalidInput, fn, "\"name\" must be a string");
    name_ = spec.at ("name").get<std::string> ();
  }
  if (!spec.contains ("layers") || !spec.at ("layers").is_array () || spec.at ("layers").empty ())
    DSS_THROW (InvalidInput, fn, "the net spec has no \"layers\" array");

  std::vector<LayerSpec> specs;
  std::set<std::string> names;
  std::unordered_map<std::string, std::size_t> producer;
  for (const auto& lj : spec.at ("layers")) {
    LayerSpec s = LayerSpec::fromJson (lj);
    const std::string w = "layer '" + s.name + "' (" + s.type + "): ";
    if (!names.insert (s.name).second)
      DSS_THROW (InvalidInput, fn, w + "duplicate layer name");
    if (s.tops.empty ())
      DSS_THROW (InvalidInput, fn, w + "has no tops");
    for (const auto& t : s.tops) {
      if (!producer.emplace (t, specs.size ()).second)
        DSS_THROW (InvalidInput, fn,
                   w + "top '" + t + "' is already produced by layer '" + specs[producer[t]].name +
                       "' (in-place layers are not supported)");
    }
    if (isInputType (s.type) && !s.bottoms.empty ())
      DSS_THROW (InvalidInput, fn, w + "an input layer takes no bottoms");
    specs.push_back (std::move (s));
  }
  for (const auto& s : specs)
    for (const auto& b : s.bottoms)
      if (!producer.count (b))
        DSS_THROW (InvalidInput, fn, "layer '" + s.name + "' (" + s.type + "): bottom '" + b + "' is not produced by any layer");

  // Kahn's algorithm, ties broken by spec order
  const std::size_t L = specs.size ();
  std::vector<std::vector<std::size_t>> succ (L);
  std::vector<int> indeg (L, 0);
  for (std::size_t i = 0; i < L; ++i)
    for (const auto& b : specs[i].bottoms) {
      succ[producer[b]].push_back (i);
      ++indeg[i];
    }
  std::set<std::size_t> ready;
  for (std::size_t i = 0; i < L; ++i)
    if (indeg[i] == 0)
      ready.insert (i);
  std::vector<std::size_t> order;
  while (!ready.empty ()) {
    const std::size_t i = *ready.begin ();
    ready.erase (ready.begin ());
    order.push_back (i);
    for (std::size_t j : succ[i])
      if (--indeg[j] == 0)
        ready.insert (j);
  }
  if (order.size () != L) {
    for (std::size_t i = 0; i < L; ++i)
      if (indeg[i] > 0)
        DSS_THROW (InvalidInput, fn, "layer '" + specs[i].name + "' (" + specs[i].type + ") is part of a cycle");
  }

  // consumers per blob, in execution order; fan-out gets a Split layer
  std::unordered_map<std::string, std::vector<std::pair<std::size_t, std::size_t>>> uses; // blob -> (layer, slot)
  for (std::size_t i : order)
    for (std::size_t k = 0; k < specs[i].bottoms.size (); ++k)
      uses[specs[i].bottoms[k]].push_back ({i, k});
  std::vector<LayerSpec> final_specs;
  for (std::size_t i : order) {
    final_specs.push_back (specs[i]);
    for (const auto& t : specs[i].tops) {
      auto it = uses.find (t);
      if (it == uses.end () || it->second.size () < 2)
        continue;
      LayerSpec sp;
      sp.name = t + "_split";
      sp.type = "Split";
      sp.bottoms = {t};
      if (names.count (sp.name))
        DSS_THROW (InvalidInput, fn, "layer name '" + sp.name + "' is reserved for the automatic split of blob '" + t + "'");
      for (std::size_t u = 0; u < it->second.size (); ++u) {
        const std::string nt = t + "_split_" + std::to_string (u);
        if (producer.count (nt))
          DSS_THROW (InvalidInput, fn, "blob name '" + nt + "' is reserved for the automatic split of blob '" + t + "'");
        sp.tops.push_back (nt);
        specs[it->second[u].first].bottoms[it->second[u].second] = nt;
      }
      final_specs.push_back (sp);
    }
  }
  // the rewired bottoms live in specs[]; copy them into final_specs (same names)
  for (auto& fs : final_specs)
    for (const auto& s : specs)
      if (s.name == fs.name && fs.type != "Split")
        fs.bottoms = s.bottoms;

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
    if (isInputType (fs.type)) {
      node.layer = std::make_shared<InputLayer> (fs);
      node.input = true;
      inputs_.push_back (fs.tops[0]);
    }
    else if (fs.type == "Reshape")
      node.layer = std::make_shared<ReshapeLayer> (fs);
    else
      node.layer = backend_->createLayer (fs);
    for (const auto& b : fs.bottoms) {
      node.bottoms.push_back (blobFor (b));
      node.propagate.push_back (needs_grad.count (b) > 0);
    }
    for (const auto& t : fs.tops)
      node.tops.push_back (blobFor (t));
    if (node.layer->isLoss ())
      node.loss_weight = param::getFloat (fs.params, "loss_weight", 1.f, "[pcl::dss::Net::build] layer '" + fs.name + "': ");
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
  for (auto& n : nodes_)
    if (n.input && n.tops[0]->name == input) {
      auto* in = static_cast<InputLayer*> (n.layer.get ());
      const Shape old = n.tops[0]->data.shape ();
      in->setShape (shape);
      try {
        reshape ();
      }
      catch (const Exception&) {
        in->setShape (old); // leave the net as it was
        reshape ();
        throw;
      }
      return;
    }
  DSS_THROW (InvalidInput, "pcl::dss::Net::reshapeInput", "net '" + name_ + "' has no input '" + input + "'");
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
  std::set<const Blob*> inputs;
  for (auto& n : nodes_)
    if (n.input)
      inputs.insert (n.tops[0]);

  // Native layouts (Phase::Test only): a blob, with the views that alias it (Split), may stay in the backend's
  // private layout when its producer, every aliasing layer and every reader support that, and nobody outside the
  // layers reads it (inputs, outputs, kept blobs).
  {
    std::unordered_map<const Blob*, const Blob*> nroot;
    std::unordered_map<const Blob*, bool> native;
    for (auto& n : nodes_) {
      const int a = n.layer->aliasedBottom ();
      const bool can = phase_ == Phase::Test && !n.input && n.layer->supportsNativeLayout ();
      for (Blob* b : n.bottoms)
        if (!can)
          native[nroot.at (b)] = false;
      for (Blob* t : n.tops) {
        if (a >= 0) {
          const Blob* r = nroot.at (n.bottoms[static_cast<std::size_t> (a)]);
          nroot[t] = r;
          native[r] = native[r] && can;
        }
        else {
          nroot[t] = t;
          native[t] = can;
        }
      }
    }
    for (const Blob* b : inputs)
      native[nroot.at (b)] = false;
    for (const auto& o : outputs_)
      native[nroot.at (blobs_.at (o).get ())] = false;
    for (const auto& k : keep_)
      native[nroot.at (blobs_.at (k).get ())] = false;
    for (auto& n : nodes_) {
      if (n.input || !n.layer->supportsNativeLayout ())
        continue;
      std::vector<bool> nb, nt;
      for (Blob* b : n.bottoms)
        nb.push_back (native.at (nroot.at (b)));
      for (Blob* t : n.tops)
        nt.push_back (native.at (nroot.at (t)));
      n.layer->setNativeLayout (nb, nt);
    }
  }
  // drop all activation storage but the inputs' (their values belong to the caller)
  for (auto& kv : blobs_) {
    Blob& b = *kv.second;
    if (!inputs.count (&b))
      b.data.release ();
    if (phase_ == Phase::Train)
      b.diff.resize (b.data.shape ());
    else {
      b.diff.release ();
      b.diff.resize ({});
    }
  }
  if (phase_ == Phase::Train)
    return; // every blob gets its own storage, allocated on first use

  // Test: blobs that alias a bottom (Split, Reshape) belong to the bottom's group; a group is released after the
  // last layer that reads any of its members, unless it holds an input, an output or a kept blob.
  const std::size_t never = nodes_.size () + 1;
  std::unordered_map<const Blob*, const Blob*> root;
  for (auto& n : nodes_) {
    const int a = n.layer->aliasedBottom ();
    for (Blob* t : n.tops)
      root[t] = a >= 0 ? root.at (n.bottoms[static_cast<std::size_t> (a)]) : t;
  }
  std::unordered_map<const Blob*, std::size_t> last;
  for (std::size_t i = 0; i < nodes_.size (); ++i)
    for (Blob* b : nodes_[i].bottoms)
      last[root.at (b)] = std::max (last[root.at (b)], i);
  for (const auto& o : outputs_)
    last[root.at (blobs_.at (o).get ())] = never;
  for (const auto& k : keep_)
    last[root.at (blobs_.at (k).get ())] = never;
  for (const Blob* b : inputs)
    last[root.at (b)] = never;

  std::vector<Storage::Ptr> free_list;
  for (std::size_t i = 0; i < nodes_.size (); ++i) {
    Node& n = nodes_[i];
    if (n.input)
      continue;
    for (Blob* t : n.tops) {
      if (root.at (t) != t || t->data.empty ())
        continue;
      const std::size_t need = t->data.bytes ();
      auto best = free_list.end ();
      for (auto it = free_list.begin (); it != free_list.end (); ++it)
        if ((*it)->bytes () >= need && (best == free_list.end () || (*it)->bytes () < (*best)->bytes ()))
          best = it;
      if (best != free_list.end ()) {
        t->data.setStorage (*best);
        free_list.erase (best);
      }
      else
        t->data.allocate ();
    }
    std::set<const Blob*> done;
    for (Blob* b : n.bottoms) {
      const Blob* r = root.at (b);
      if (last.at (r) == i && done.insert (r).second && r->data.storage ())
        free_list.push_back (r->data.storage ());
    }
  }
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
      const bool is_bias = prm.blob->name.size () >= 5 && prm.blob->name.compare (prm.blob->name.size () - 5, 5, ".bias") == 0;
      if (is_bias) {
        t.fill (param::getFloat (p, "bias_value", 0.f, w));
        continue;
      }
      const std::int64_t fan_in = t.rank () > 0 && t.dim (0) > 0 ? t.numel () / t.dim (0) : 1;
      const float stdv = param::getFloat (p, "weight_std", static_cast<float> (std::sqrt (2.0 / static_cast<double> (std::max<std::int64_t> (fan_in, 1)))), w);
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
