/*
 * pcl_dss: the memory planner of Net: native layouts and storage sharing in the test phase.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "memory_plan.h"

#include <algorithm>
#include <set>
#include <unordered_map>

namespace pcl {
namespace dss {

void
planMemory (const std::vector<PlanStep>& steps, const std::vector<Blob*>& blobs, const std::vector<const Blob*>& pinned,
            Phase phase)
{
  std::set<const Blob*> inputs;
  for (const PlanStep& n : steps)
    if (n.input)
      inputs.insert ((*n.tops)[0]);

  // Native layouts (Phase::Test only): a blob, with the views that alias it (Split), may stay in the backend's
  // private layout when its producer, every aliasing layer and every reader support that, and nobody outside the
  // layers reads it (inputs, outputs, kept blobs).
  {
    std::unordered_map<const Blob*, const Blob*> nroot;
    std::unordered_map<const Blob*, bool> native;
    for (const PlanStep& n : steps) {
      const int a = n.layer->aliasedBottom ();
      const bool can = phase == Phase::Test && !n.input && n.layer->supportsNativeLayout ();
      for (Blob* b : *n.bottoms)
        if (!can)
          native[nroot.at (b)] = false;
      for (Blob* t : *n.tops) {
        if (a >= 0) {
          const Blob* r = nroot.at ((*n.bottoms)[static_cast<std::size_t> (a)]);
          nroot[t] = r;
          native[r] = native[r] && can;
        } else {
          nroot[t] = t;
          native[t] = can;
        }
      }
    }
    for (const Blob* b : inputs)
      native[nroot.at (b)] = false;
    for (const Blob* o : pinned)
      native[nroot.at (o)] = false;
    for (const PlanStep& n : steps) {
      if (n.input || !n.layer->supportsNativeLayout ())
        continue;
      std::vector<bool> nb, nt;
      for (Blob* b : *n.bottoms)
        nb.push_back (native.at (nroot.at (b)));
      for (Blob* t : *n.tops)
        nt.push_back (native.at (nroot.at (t)));
      n.layer->setNativeLayout (nb, nt);
    }
  }
  // drop all activation storage but the inputs' (their values belong to the caller)
  for (Blob* bp : blobs) {
    Blob& b = *bp;
    if (!inputs.count (&b))
      b.data.release ();
    if (phase == Phase::Train)
      b.diff.resize (b.data.shape ());
    else {
      b.diff.release ();
      b.diff.resize ({});
    }
  }
  if (phase == Phase::Train)
    return; // every blob gets its own storage, allocated on first use

  // Test: blobs that alias a bottom (Split, Reshape) belong to the bottom's group; a group is released after the
  // last layer that reads any of its members, unless it holds an input, an output or a kept blob.
  const std::size_t never = steps.size () + 1;
  std::unordered_map<const Blob*, const Blob*> root;
  for (const PlanStep& n : steps) {
    const int a = n.layer->aliasedBottom ();
    for (Blob* t : *n.tops)
      root[t] = a >= 0 ? root.at ((*n.bottoms)[static_cast<std::size_t> (a)]) : t;
  }
  std::unordered_map<const Blob*, std::size_t> last;
  for (std::size_t i = 0; i < steps.size (); ++i)
    for (Blob* b : *steps[i].bottoms)
      last[root.at (b)] = std::max (last[root.at (b)], i);
  for (const Blob* o : pinned)
    last[root.at (o)] = never;
  for (const Blob* b : inputs)
    last[root.at (b)] = never;

  std::vector<Storage::Ptr> free_list;
  for (std::size_t i = 0; i < steps.size (); ++i) {
    const PlanStep& n = steps[i];
    if (n.input)
      continue;
    for (Blob* t : *n.tops) {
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
      } else
        t->data.allocate ();
    }
    std::set<const Blob*> done;
    for (Blob* b : *n.bottoms) {
      const Blob* r = root.at (b);
      if (last.at (r) == i && done.insert (r).second && r->data.storage ())
        free_list.push_back (r->data.storage ());
    }
  }
}

} // namespace dss
} // namespace pcl
