/*
 * pcl_dss: the JSON spec parser of Net: checks, topological order, automatic splits.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "net_spec.h"

#include "layers/net_layers.h"

#include <pcl/dss/common/error.h>

#include <set>
#include <unordered_map>
#include <utility>

namespace pcl {
namespace dss {

NetSpec
parseNetSpec (const nlohmann::json& spec)
{
  const std::string fn = "pcl::dss::Net::build";
  NetSpec out;
  if (!spec.is_object ())
    DSS_THROW (InvalidInput, fn, "the net spec is not a JSON object");
  if (spec.contains ("name")) {
    if (!spec.at ("name").is_string ())
      DSS_THROW (InvalidInput, fn, "\"name\" must be a string");
    out.name = spec.at ("name").get<std::string> ();
    out.has_name = true;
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
                   w + "top '" + t + "' is already produced by layer '" + specs[producer[t]].name
                       + "' (in-place layers are not supported)");
    }
    if (layers::isInputType (s.type) && !s.bottoms.empty ())
      DSS_THROW (InvalidInput, fn, w + "an input layer takes no bottoms");
    specs.push_back (std::move (s));
  }
  for (const auto& s : specs)
    for (const auto& b : s.bottoms)
      if (!producer.count (b))
        DSS_THROW (InvalidInput, fn,
                   "layer '" + s.name + "' (" + s.type + "): bottom '" + b + "' is not produced by any layer");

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
        DSS_THROW (InvalidInput, fn,
                   "layer name '" + sp.name + "' is reserved for the automatic split of blob '" + t + "'");
      for (std::size_t u = 0; u < it->second.size (); ++u) {
        const std::string nt = t + "_split_" + std::to_string (u);
        if (producer.count (nt))
          DSS_THROW (InvalidInput, fn,
                     "blob name '" + nt + "' is reserved for the automatic split of blob '" + t + "'");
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
  out.layers = std::move (final_specs);
  return out;
}

} // namespace dss
} // namespace pcl
