/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The convolutions of the CUDA backend: the operation graph and plan of each problem (shape, type, fusion, layout,
 * pointer alignment) are built once (cudnn_graph.cpp: mode A's first engine config that finalizes, or the fastest of
 * several when autotuning) and cached in the gpu::Context's state; they run on the context's cuDNN handle (bound
 * to its stream) with workspaces from the context's scratch slot 1. A fused bias + ReLU graph that no engine takes
 * falls back to the plain convolution and a separate bias kernel. No legacy cuDNN call is used.
 */
#include "cudnn_graph.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>

#include <cuda_runtime_api.h>
#include <cudnn.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace cuda {

namespace {

const char* const kWhere = "pcl::dss::cuda::conv";

using namespace cudnn;

/** The plan cache of one context (its gpu::Context::state), destroyed before the context's cuDNN handle. */
struct PlanCache
{
  std::map<std::string, std::unique_ptr<Plan>> plans;
  std::map<std::string, bool> no_fusion; // problems whose fused graph no engine supports
  bool last_fused = false;
};

/** What one convolution call works with: the context (handle, stream, workspaces, tuning) and its plan cache. */
struct State
{
  explicit State (gpu::Context& c) : ctx (c), handle (c.cudnn ()), cache (c.state<PlanCache> ()) {}
  gpu::Context& ctx;
  cudnnHandle_t handle;
  PlanCache& cache;
};

std::int64_t
alignmentOf (const void* p)
{
  const auto v = reinterpret_cast<std::uintptr_t> (p);
  std::int64_t a = 16;
  while (a > 1 && (v % static_cast<std::uintptr_t> (a)) != 0)
    a /= 2;
  return a;
}

void
checkShape (const ConvShape& s)
{
  if (s.nd != 2 && s.nd != 3)
    DSS_THROW (InvalidInput, kWhere, "convolution needs 2 or 3 spatial dims, got " + std::to_string (s.nd));
  if (s.n < 1 || s.c < 1 || s.k < 1)
    DSS_THROW (InvalidInput, kWhere, "empty convolution");
  for (int i = 0; i < s.nd; ++i) {
    if (s.kernel[i] < 1 || s.stride[i] < 1 || s.pad[i] < 0 || s.in[i] < 1)
      DSS_THROW (InvalidInput, kWhere, "bad convolution geometry");
    if (s.out[i] != (s.in[i] + 2 * s.pad[i] - s.kernel[i]) / s.stride[i] + 1 || s.out[i] < 1)
      DSS_THROW (InvalidInput, kWhere, "output size does not match the geometry");
  }
}

std::string
keyOf (Kind kind, ElemType t, const ConvShape& s, bool bias, bool relu, const std::int64_t align[4])
{
  std::ostringstream os;
  os << static_cast<int> (kind) << ':' << static_cast<int> (t) << ':' << s.nd << ':' << s.n << ',' << s.c << ',' << s.k;
  for (int i = 0; i < s.nd; ++i)
    os << '|' << s.in[i] << ',' << s.kernel[i] << ',' << s.stride[i] << ',' << s.pad[i];
  os << ':' << bias << relu << s.channels_last << ':' << align[0] << align[1] << align[2] << align[3];
  return os.str ();
}

std::string
describe (const ConvShape& s)
{
  std::ostringstream os;
  os << s.nd << "D N=" << s.n << " C=" << s.c << " K=" << s.k << " in=";
  for (int i = 0; i < s.nd; ++i)
    os << (i ? "x" : "") << s.in[i];
  os << " k=";
  for (int i = 0; i < s.nd; ++i)
    os << (i ? "x" : "") << s.kernel[i];
  os << " s=" << s.stride[0] << " p=" << s.pad[0] << (s.channels_last ? " ndhwc" : " ncdhw");
  return os.str ();
}

cudnnStatus_t
tryExecute (State& st, const Plan& p, const std::vector<void*>& ptrs)
{
  void* ws = p.workspace > 0 ? st.ctx.workspace (static_cast<std::size_t> (p.workspace), kSlotLibrary) : nullptr;
  Desc pack (CUDNN_BACKEND_VARIANT_PACK_DESCRIPTOR);
  pack.set (CUDNN_ATTR_VARIANT_PACK_UNIQUE_IDS, CUDNN_TYPE_INT64, static_cast<std::int64_t> (p.uids.size ()),
            p.uids.data (), "variant uids");
  pack.set (CUDNN_ATTR_VARIANT_PACK_DATA_POINTERS, CUDNN_TYPE_VOID_PTR, static_cast<std::int64_t> (ptrs.size ()),
            ptrs.data (), "variant pointers");
  pack.set (CUDNN_ATTR_VARIANT_PACK_WORKSPACE, CUDNN_TYPE_VOID_PTR, 1, &ws, "variant workspace");
  pack.finalize ("variant pack");
  return cudnnBackendExecute (st.handle, p.plan->get (), pack.get ());
}

void
execute (State& st, const Plan& p, const std::vector<void*>& ptrs)
{
  check (tryExecute (st, p, ptrs), "cudnnBackendExecute");
}

/** ConvTuning::autotune_candidates: how many of the heuristics' candidates to time on the first call of each
 * problem (the fastest is kept); 1: the heuristics' first choice. */
std::size_t
autotuneCandidates (const State& st)
{
  return static_cast<std::size_t> (std::clamp (st.ctx.options ().conv.autotune_candidates, 1, 32));
}

/** Times \a p on the real operands: min of 3 runs after one warm-up, or just the first timed run when it is more
 * than 4x slower than \a best_so_far (some candidates take seconds); negative when it does not run. */
float
timePlan (State& st, const Plan& p, const std::vector<void*>& ptrs, float best_so_far)
{
  if (tryExecute (st, p, ptrs) != CUDNN_STATUS_SUCCESS) {
    (void)cudaGetLastError ();
    return -1.f;
  }
  cudaEvent_t a = nullptr, b = nullptr;
  if (cudaEventCreate (&a) != cudaSuccess || cudaEventCreate (&b) != cudaSuccess) {
    (void)cudaGetLastError ();
    return -1.f;
  }
  float best = -1.f;
  for (int r = 0; r < 3; ++r) {
    cudaEventRecord (a, st.ctx.stream ());
    const cudnnStatus_t e = tryExecute (st, p, ptrs);
    cudaEventRecord (b, st.ctx.stream ());
    if (e != CUDNN_STATUS_SUCCESS || cudaEventSynchronize (b) != cudaSuccess) {
      best = -1.f;
      break;
    }
    float ms = 0.f;
    cudaEventElapsedTime (&ms, a, b);
    best = best < 0.f ? ms : std::min (best, ms);
    if (best_so_far > 0.f && best > 4.f * best_so_far)
      break;
  }
  cudaEventDestroy (a);
  cudaEventDestroy (b);
  (void)cudaGetLastError ();
  return best;
}

/** The cached plan of a problem, built on its first use (with autotuning: the fastest candidate when timed on
 * \a ptrs; the caller's own execution then writes every output again); nullptr when no engine supports it. */
const Plan*
getPlan (State& st, Kind kind, ElemType t, const ConvShape& s, bool bias, bool relu, const std::int64_t align[4],
         const std::vector<void*>& ptrs)
{
  const std::string key = keyOf (kind, t, s, bias, relu, align);
  auto it = st.cache.plans.find (key);
  if (it != st.cache.plans.end ())
    return it->second.get ();
  auto plans = buildPlans (st.handle, kind, t, s, bias, relu, align, autotuneCandidates (st));
  std::unique_ptr<Plan> plan;
  std::string tuned;
  if (plans.size () == 1)
    plan = std::move (plans[0]);
  else if (plans.size () > 1) {
    std::size_t free_b = 0, total_b = 0;
    if (cudaMemGetInfo (&free_b, &total_b) != cudaSuccess) {
      (void)cudaGetLastError ();
      free_b = 0;
    }
    float best = -1.f;
    std::size_t best_i = 0;
    std::ostringstream os;
    for (std::size_t i = 0; i < plans.size (); ++i) {
      // a candidate whose workspace would take more than half of the free memory is not tried
      if (static_cast<std::size_t> (plans[i]->workspace) > free_b / 2) {
        os << " #" << i << "=ws";
        continue;
      }
      float ms = -1.f;
      try {
        ms = timePlan (st, *plans[i], ptrs, best);
      } catch (const Exception&) { // e.g. the workspace allocation failed
        ms = -1.f;
      }
      os << " #" << i << "=" << ms;
      if (ms >= 0.f && (best < 0.f || ms < best)) {
        best = ms;
        best_i = i;
      }
    }
    plan = std::move (plans[best_i]); // the heuristics' first when none ran on its own
    plan->engine += " tuned";
    tuned = " (candidates ms:" + os.str () + ")";
  }
  if (st.ctx.options ().conv.verbose) {
    static const char* kinds[] = {"fwd", "bwd-data", "bwd-filter"};
    std::fprintf (stderr, "[pcl::dss::cuda::conv] %s %s type %d%s%s -> %s%s\n", kinds[static_cast<int> (kind)],
                  describe (s).c_str (), static_cast<int> (t), bias ? " +bias" : "", relu ? " +relu" : "",
                  plan ? (plan->engine + ", workspace " + std::to_string (plan->workspace)).c_str () : "no engine",
                  tuned.c_str ());
  }
  if (!plan)
    return nullptr;
  const Plan* p = plan.get ();
  st.cache.plans.emplace (key, std::move (plan));
  return p;
}

std::int64_t
numel (std::int64_t a, std::int64_t b, const std::int64_t* sp, int nd)
{
  std::int64_t v = a * b;
  for (int i = 0; i < nd; ++i)
    v *= sp[i];
  return v;
}

} // namespace

void
convForward (gpu::Context& ctx, ElemType t, const ConvShape& s, const void* x, const void* w, const void* bias,
             bool relu, void* y)
{
  checkShape (s);
  State st (ctx);
  const std::int64_t align[4] = {alignmentOf (x), alignmentOf (w), alignmentOf (y), alignmentOf (bias)};
  const bool want_fused = bias != nullptr;
  const std::string fkey = keyOf (Kind::Fwd, t, s, true, relu, align);
  if (want_fused && !st.cache.no_fusion.count (fkey)) {
    const std::vector<void*> ptrs{const_cast<void*> (x), const_cast<void*> (w), y, const_cast<void*> (bias)};
    if (const Plan* p = getPlan (st, Kind::Fwd, t, s, true, relu, align, ptrs)) {
      execute (st, *p, ptrs);
      st.cache.last_fused = true;
      return;
    }
    st.cache.no_fusion[fkey] = true;
  }
  const std::vector<void*> ptrs{const_cast<void*> (x), const_cast<void*> (w), y};
  const Plan* p = getPlan (st, Kind::Fwd, t, s, false, false, align, ptrs);
  if (!p)
    DSS_THROW (Exception, kWhere, "no cuDNN engine supports the forward convolution " + describe (s));
  execute (st, *p, ptrs);
  st.cache.last_fused = false;
  if (bias || relu) {
    const std::int64_t inner = numel (1, 1, s.out, s.nd);
    if (bias && s.channels_last) // [N * spatial, K]
      biasForward (ctx.stream (), t, s.n * inner, s.k, 1, bias, y, relu);
    else if (bias)
      biasForward (ctx.stream (), t, s.n, s.k, inner, bias, y, relu);
    else
      reluForward (ctx.stream (), t, s.n * s.k * inner, y, y);
  }
}

void
convBackwardData (gpu::Context& ctx, ElemType t, const ConvShape& s, const void* dy, const void* w, void* dx,
                  float beta)
{
  checkShape (s);
  State st (ctx);
  const std::int64_t nx = numel (s.n, s.c, s.in, s.nd);
  void* out = beta == 0.f ? dx : ctx.workspace (static_cast<std::size_t> (nx) * elemSize (t), kSlotAccumulate);
  const std::int64_t align[4] = {alignmentOf (out), alignmentOf (w), alignmentOf (dy), 16};
  const std::vector<void*> ptrs{out, const_cast<void*> (w), const_cast<void*> (dy)};
  const Plan* p = getPlan (st, Kind::BwdData, t, s, false, false, align, ptrs);
  if (!p)
    DSS_THROW (Exception, kWhere, "no cuDNN engine supports the backward-data convolution " + describe (s));
  execute (st, *p, ptrs);
  if (out != dx)
    axpby (ctx.stream (), t, nx, 1.f, out, beta, dx);
}

void
convBackwardFilter (gpu::Context& ctx, ElemType t, const ConvShape& s, const void* x, const void* dy, void* dw,
                    float beta)
{
  checkShape (s);
  State st (ctx);
  const std::int64_t nw = numel (s.k, s.c, s.kernel, s.nd);
  void* out = beta == 0.f ? dw : ctx.workspace (static_cast<std::size_t> (nw) * elemSize (t), kSlotAccumulate);
  const std::int64_t align[4] = {alignmentOf (x), alignmentOf (out), alignmentOf (dy), 16};
  const std::vector<void*> ptrs{const_cast<void*> (x), out, const_cast<void*> (dy)};
  const Plan* p = getPlan (st, Kind::BwdFilter, t, s, false, false, align, ptrs);
  if (!p)
    DSS_THROW (Exception, kWhere, "no cuDNN engine supports the backward-filter convolution " + describe (s));
  execute (st, *p, ptrs);
  if (out != dw)
    axpby (ctx.stream (), t, nw, 1.f, out, beta, dw);
}

bool
convFusedLastCall (gpu::Context& ctx)
{
  return ctx.state<PlanCache> ().last_fused;
}

std::size_t
convPlanCount (gpu::Context& ctx)
{
  return ctx.state<PlanCache> ().plans.size ();
}

std::string
convPlanReport (gpu::Context& ctx)
{
  std::ostringstream os;
  for (const auto& kv : ctx.state<PlanCache> ().plans)
    os << kv.first << " -> " << kv.second->engine << (kv.second->fused ? " fused" : "") << " ws "
       << kv.second->workspace << "\n";
  return os.str ();
}

void
convClearCache (gpu::Context& ctx)
{
  PlanCache& c = ctx.state<PlanCache> ();
  c.plans.clear ();
  c.no_fusion.clear ();
}

} // namespace cuda
} // namespace dss
} // namespace pcl
