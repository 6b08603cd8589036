/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Convolutions through cuDNN's graph (backend) API: cudnnBackendCreateDescriptor / SetAttribute / Finalize
 * build an operation graph (CONVOLUTION_FORWARD [+ POINTWISE add bias [+ POINTWISE relu]], or
 * CONVOLUTION_BACKWARD_DATA, or CONVOLUTION_BACKWARD_FILTER), engine heuristics (mode A) rank the engines,
 * and the first engine config that finalizes into an execution plan is kept, cached per problem (shape, type,
 * fusion, pointer alignment) in the gpu::Context's state, built with and run on the context's cuDNN handle
 * (bound to its stream). Workspaces come from the context's scratch slot 1. No legacy cuDNN call is used.
 */
#include "cuda_ops.h"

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

void
check (cudnnStatus_t s, const char* what)
{
  if (s == CUDNN_STATUS_SUCCESS)
    return;
  char detail[512] = {0};
  cudnnGetLastErrorString (detail, sizeof (detail));
  std::string msg = std::string (what) + ": " + cudnnGetErrorString (s);
  if (detail[0]) {
    std::string d (detail);
    for (char& ch : d)
      if (ch == '\n')
        ch = ' ';
    msg += " (" + d + ")";
  }
  DSS_THROW (Exception, kWhere, msg);
}

/** Owns one backend descriptor. */
class Desc
{
public:
  explicit Desc (cudnnBackendDescriptorType_t t) { check (cudnnBackendCreateDescriptor (t, &d_), "create descriptor"); }
  ~Desc ()
  {
    if (d_)
      cudnnBackendDestroyDescriptor (d_);
  }
  Desc (const Desc&) = delete;
  Desc&
  operator= (const Desc&)
      = delete;
  cudnnBackendDescriptor_t
  get () const
  {
    return d_;
  }
  void
  set (cudnnBackendAttributeName_t name, cudnnBackendAttributeType_t type, std::int64_t count, const void* values,
       const char* what)
  {
    check (cudnnBackendSetAttribute (d_, name, type, count, values), what);
  }
  void
  setDesc (cudnnBackendAttributeName_t name, const Desc& other, const char* what)
  {
    cudnnBackendDescriptor_t o = other.get ();
    set (name, CUDNN_TYPE_BACKEND_DESCRIPTOR, 1, &o, what);
  }
  void
  finalize (const char* what)
  {
    check (cudnnBackendFinalize (d_), what);
  }
  cudnnStatus_t
  tryFinalize ()
  {
    return cudnnBackendFinalize (d_);
  }

private:
  cudnnBackendDescriptor_t d_ = nullptr;
};

cudnnDataType_t
dataType (ElemType t)
{
  switch (t) {
  case ElemType::F16:
    return CUDNN_DATA_HALF;
  case ElemType::BF16:
    return CUDNN_DATA_BFLOAT16;
  default:
    return CUDNN_DATA_FLOAT;
  }
}

/** Packed strides of \a dims ([N, C, spatial...]): row-major, or channels last ([N, spatial..., C] in
 * memory). */
std::vector<std::int64_t>
stridesOf (const std::vector<std::int64_t>& dims, bool channels_last)
{
  std::vector<std::int64_t> strides (dims.size ());
  std::int64_t s = 1;
  if (!channels_last) {
    for (std::size_t i = dims.size (); i-- > 0;) {
      strides[i] = s;
      s *= dims[i];
    }
    return strides;
  }
  strides[1] = 1;
  s = dims[1];
  for (std::size_t i = dims.size (); i-- > 2;) {
    strides[i] = s;
    s *= dims[i];
  }
  strides[0] = s;
  return strides;
}

std::unique_ptr<Desc>
tensorDesc (std::int64_t uid, cudnnDataType_t type, const std::vector<std::int64_t>& dims, std::int64_t alignment,
            bool is_virtual, bool channels_last = false)
{
  auto d = std::make_unique<Desc> (CUDNN_BACKEND_TENSOR_DESCRIPTOR);
  const std::vector<std::int64_t> strides = stridesOf (dims, channels_last);
  d->set (CUDNN_ATTR_TENSOR_DATA_TYPE, CUDNN_TYPE_DATA_TYPE, 1, &type, "tensor data type");
  d->set (CUDNN_ATTR_TENSOR_DIMENSIONS, CUDNN_TYPE_INT64, static_cast<std::int64_t> (dims.size ()), dims.data (),
          "tensor dims");
  d->set (CUDNN_ATTR_TENSOR_STRIDES, CUDNN_TYPE_INT64, static_cast<std::int64_t> (strides.size ()), strides.data (),
          "tensor strides");
  d->set (CUDNN_ATTR_TENSOR_UNIQUE_ID, CUDNN_TYPE_INT64, 1, &uid, "tensor uid");
  d->set (CUDNN_ATTR_TENSOR_BYTE_ALIGNMENT, CUDNN_TYPE_INT64, 1, &alignment, "tensor alignment");
  bool v = is_virtual;
  d->set (CUDNN_ATTR_TENSOR_IS_VIRTUAL, CUDNN_TYPE_BOOLEAN, 1, &v, "tensor virtual");
  d->finalize ("tensor descriptor");
  return d;
}

enum class Kind
{
  Fwd,
  BwdData,
  BwdFilter
};

struct Plan
{
  std::unique_ptr<Desc> plan;
  std::int64_t workspace = 0;
  std::vector<std::int64_t> uids;
  bool fused = false;
  std::string engine;
  std::string config; ///< engine index and numerical notes (the same config from two heuristics is tried once)
};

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

bool
acceptable (cudnnBackendDescriptor_t cfg, bool strict_fp32, std::string* name)
{
  Desc engine (CUDNN_BACKEND_ENGINE_DESCRIPTOR);
  cudnnBackendDescriptor_t e = engine.get ();
  std::int64_t got = 0;
  if (cudnnBackendGetAttribute (cfg, CUDNN_ATTR_ENGINECFG_ENGINE, CUDNN_TYPE_BACKEND_DESCRIPTOR, 1, &got, &e)
      != CUDNN_STATUS_SUCCESS)
    return false;
  std::int64_t index = -1;
  cudnnBackendGetAttribute (e, CUDNN_ATTR_ENGINE_GLOBAL_INDEX, CUDNN_TYPE_INT64, 1, &got, &index);
  cudnnBackendNumericalNote_t notes[CUDNN_NUMERICAL_NOTE_TYPE_COUNT];
  std::int64_t n_notes = 0;
  if (cudnnBackendGetAttribute (e, CUDNN_ATTR_ENGINE_NUMERICAL_NOTE, CUDNN_TYPE_NUMERICAL_NOTE,
                                CUDNN_NUMERICAL_NOTE_TYPE_COUNT, &n_notes, notes)
      != CUDNN_STATUS_SUCCESS)
    n_notes = 0;
  std::ostringstream os;
  os << "engine " << index;
  for (std::int64_t i = 0; i < n_notes; ++i) {
    if (strict_fp32
        && (notes[i] == CUDNN_NUMERICAL_NOTE_TENSOR_CORE || notes[i] == CUDNN_NUMERICAL_NOTE_DOWN_CONVERT_INPUTS
            || notes[i] == CUDNN_NUMERICAL_NOTE_REDUCED_PRECISION_REDUCTION))
      return false;
    os << (i == 0 ? " [" : ",") << static_cast<int> (notes[i]);
    if (i + 1 == n_notes)
      os << "]";
  }
  *name = os.str ();
  return true;
}

/** Engine configs for \a graph from cuDNN's heuristics: up to \a max_plans acceptable configs that finalize,
 * in the heuristics' order (one unless autotuning). */
std::vector<std::unique_ptr<Plan>>
makePlans (State& st, const Desc& graph, bool strict_fp32, std::size_t max_plans)
{
  std::vector<std::unique_ptr<Plan>> out;
  // one plan: mode A's first that finalizes (the fallback list only when A has none); several (autotuning):
  // the candidates of modes A, B and the fallback list in that order, each engine config once
  for (cudnnBackendHeurMode_t mode : {CUDNN_HEUR_MODE_A, CUDNN_HEUR_MODE_B, CUDNN_HEUR_MODE_FALLBACK}) {
    if (max_plans == 1 && mode == CUDNN_HEUR_MODE_B)
      continue;
    Desc heur (CUDNN_BACKEND_ENGINEHEUR_DESCRIPTOR);
    heur.setDesc (CUDNN_ATTR_ENGINEHEUR_OPERATION_GRAPH, graph, "heuristics graph");
    heur.set (CUDNN_ATTR_ENGINEHEUR_MODE, CUDNN_TYPE_HEUR_MODE, 1, &mode, "heuristics mode");
    if (heur.tryFinalize () != CUDNN_STATUS_SUCCESS)
      continue;
    std::int64_t count = 0;
    if (cudnnBackendGetAttribute (heur.get (), CUDNN_ATTR_ENGINEHEUR_RESULTS, CUDNN_TYPE_BACKEND_DESCRIPTOR, 0, &count,
                                  nullptr)
            != CUDNN_STATUS_SUCCESS
        || count <= 0)
      count = 16;
    count = std::min<std::int64_t> (count, 64);
    std::vector<std::unique_ptr<Desc>> cfgs;
    std::vector<cudnnBackendDescriptor_t> raw;
    for (std::int64_t i = 0; i < count; ++i) {
      cfgs.push_back (std::make_unique<Desc> (CUDNN_BACKEND_ENGINECFG_DESCRIPTOR));
      raw.push_back (cfgs.back ()->get ());
    }
    std::int64_t got = 0;
    if (cudnnBackendGetAttribute (heur.get (), CUDNN_ATTR_ENGINEHEUR_RESULTS, CUDNN_TYPE_BACKEND_DESCRIPTOR, count,
                                  &got, raw.data ())
        != CUDNN_STATUS_SUCCESS)
      continue;
    for (std::int64_t i = 0; i < got && i < count && out.size () < max_plans; ++i) {
      std::string name;
      if (!acceptable (raw[i], strict_fp32, &name))
        continue;
      bool seen = false;
      for (const auto& o : out)
        seen = seen || o->config == name;
      if (seen)
        continue;
      auto plan = std::make_unique<Desc> (CUDNN_BACKEND_EXECUTION_PLAN_DESCRIPTOR);
      if (cudnnBackendSetAttribute (plan->get (), CUDNN_ATTR_EXECUTION_PLAN_ENGINE_CONFIG,
                                    CUDNN_TYPE_BACKEND_DESCRIPTOR, 1, &raw[i])
          != CUDNN_STATUS_SUCCESS)
        continue;
      if (cudnnBackendSetAttribute (plan->get (), CUDNN_ATTR_EXECUTION_PLAN_HANDLE, CUDNN_TYPE_HANDLE, 1, &st.handle)
          != CUDNN_STATUS_SUCCESS)
        continue;
      if (plan->tryFinalize () != CUDNN_STATUS_SUCCESS)
        continue;
      auto p = std::make_unique<Plan> ();
      std::int64_t ws = 0, n_ws = 0; // (not into got: that bounds this loop)
      cudnnBackendGetAttribute (plan->get (), CUDNN_ATTR_EXECUTION_PLAN_WORKSPACE_SIZE, CUDNN_TYPE_INT64, 1, &n_ws,
                                &ws);
      p->plan = std::move (plan);
      p->workspace = ws;
      p->engine = name
                  + (mode == CUDNN_HEUR_MODE_A   ? " (heur A #"
                     : mode == CUDNN_HEUR_MODE_B ? " (heur B #"
                                                 : " (fallback #")
                  + std::to_string (i) + ")";
      p->config = name;
      out.push_back (std::move (p));
    }
    if (out.size () >= max_plans || (max_plans == 1 && !out.empty ()))
      break;
  }
  return out;
}

std::vector<std::int64_t>
dimsOf (std::int64_t n, std::int64_t c, const std::int64_t* sp, int nd)
{
  std::vector<std::int64_t> d{n, c};
  for (int i = 0; i < nd; ++i)
    d.push_back (sp[i]);
  return d;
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

/** Builds the operation graph of \a kind and up to \a max_plans candidate plans; empty when no engine takes
 * it. */
std::vector<std::unique_ptr<Plan>>
buildPlans (State& st, Kind kind, ElemType t, const ConvShape& s, bool bias, bool relu, const std::int64_t align[4],
            std::size_t max_plans)
{
  const cudnnDataType_t dt = dataType (t);
  const bool cl = s.channels_last;
  const cudnnDataType_t ct = CUDNN_DATA_FLOAT;
  const auto xd = dimsOf (s.n, s.c, s.in, s.nd);
  const auto yd = dimsOf (s.n, s.k, s.out, s.nd);
  const auto wd = dimsOf (s.k, s.c, s.kernel, s.nd);
  std::vector<std::int64_t> bd (s.nd + 2, 1);
  bd[1] = s.k;

  Desc conv (CUDNN_BACKEND_CONVOLUTION_DESCRIPTOR);
  const std::int64_t nd = s.nd;
  const std::vector<std::int64_t> pad (s.pad, s.pad + s.nd), stride (s.stride, s.stride + s.nd), dil (s.nd, 1);
  const cudnnConvolutionMode_t mode = CUDNN_CROSS_CORRELATION;
  conv.set (CUDNN_ATTR_CONVOLUTION_SPATIAL_DIMS, CUDNN_TYPE_INT64, 1, &nd, "conv dims");
  conv.set (CUDNN_ATTR_CONVOLUTION_COMP_TYPE, CUDNN_TYPE_DATA_TYPE, 1, &ct, "conv compute type");
  conv.set (CUDNN_ATTR_CONVOLUTION_CONV_MODE, CUDNN_TYPE_CONVOLUTION_MODE, 1, &mode, "conv mode");
  conv.set (CUDNN_ATTR_CONVOLUTION_PRE_PADDINGS, CUDNN_TYPE_INT64, nd, pad.data (), "conv pre pad");
  conv.set (CUDNN_ATTR_CONVOLUTION_POST_PADDINGS, CUDNN_TYPE_INT64, nd, pad.data (), "conv post pad");
  conv.set (CUDNN_ATTR_CONVOLUTION_FILTER_STRIDES, CUDNN_TYPE_INT64, nd, stride.data (), "conv strides");
  conv.set (CUDNN_ATTR_CONVOLUTION_DILATIONS, CUDNN_TYPE_INT64, nd, dil.data (), "conv dilations");
  conv.finalize ("convolution descriptor");

  const float alpha = 1.f, beta = 0.f;
  std::vector<std::unique_ptr<Desc>> tensors, ops;
  std::vector<std::int64_t> uids;
  if (kind == Kind::Fwd) {
    tensors.push_back (tensorDesc (1, dt, xd, align[0], false, cl));
    tensors.push_back (tensorDesc (2, dt, wd, align[1], false, cl));
    uids = {1, 2, 3};
    const bool fused = bias;
    // conv output: y itself, or a virtual fp32 tensor feeding the pointwise chain
    tensors.push_back (fused ? tensorDesc (5, ct, yd, 16, true, cl) : tensorDesc (3, dt, yd, align[2], false, cl));
    auto op = std::make_unique<Desc> (CUDNN_BACKEND_OPERATION_CONVOLUTION_FORWARD_DESCRIPTOR);
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_FORWARD_X, *tensors[0], "fwd x");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_FORWARD_W, *tensors[1], "fwd w");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_FORWARD_Y, *tensors[2], "fwd y");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_FORWARD_CONV_DESC, conv, "fwd conv");
    op->set (CUDNN_ATTR_OPERATION_CONVOLUTION_FORWARD_ALPHA, CUDNN_TYPE_FLOAT, 1, &alpha, "fwd alpha");
    op->set (CUDNN_ATTR_OPERATION_CONVOLUTION_FORWARD_BETA, CUDNN_TYPE_FLOAT, 1, &beta, "fwd beta");
    op->finalize ("conv forward op");
    ops.push_back (std::move (op));
    if (fused) {
      uids.push_back (4);
      tensors.push_back (tensorDesc (4, dt, bd, align[3], false, cl));
      const Desc& conv_out = *tensors[2];
      tensors.push_back (relu ? tensorDesc (6, ct, yd, 16, true, cl) : tensorDesc (3, dt, yd, align[2], false, cl));
      const Desc& add_out = *tensors.back ();
      Desc add_pw (CUDNN_BACKEND_POINTWISE_DESCRIPTOR);
      const cudnnPointwiseMode_t add_mode = CUDNN_POINTWISE_ADD;
      add_pw.set (CUDNN_ATTR_POINTWISE_MODE, CUDNN_TYPE_POINTWISE_MODE, 1, &add_mode, "add mode");
      add_pw.set (CUDNN_ATTR_POINTWISE_MATH_PREC, CUDNN_TYPE_DATA_TYPE, 1, &ct, "add precision");
      add_pw.finalize ("add pointwise");
      auto add = std::make_unique<Desc> (CUDNN_BACKEND_OPERATION_POINTWISE_DESCRIPTOR);
      add->setDesc (CUDNN_ATTR_OPERATION_POINTWISE_PW_DESCRIPTOR, add_pw, "add pw");
      add->setDesc (CUDNN_ATTR_OPERATION_POINTWISE_XDESC, conv_out, "add x");
      add->setDesc (CUDNN_ATTR_OPERATION_POINTWISE_BDESC, *tensors[3], "add b");
      add->setDesc (CUDNN_ATTR_OPERATION_POINTWISE_YDESC, add_out, "add y");
      add->finalize ("add op");
      ops.push_back (std::move (add));
      if (relu) {
        tensors.push_back (tensorDesc (3, dt, yd, align[2], false, cl));
        Desc relu_pw (CUDNN_BACKEND_POINTWISE_DESCRIPTOR);
        const cudnnPointwiseMode_t relu_mode = CUDNN_POINTWISE_RELU_FWD;
        relu_pw.set (CUDNN_ATTR_POINTWISE_MODE, CUDNN_TYPE_POINTWISE_MODE, 1, &relu_mode, "relu mode");
        relu_pw.set (CUDNN_ATTR_POINTWISE_MATH_PREC, CUDNN_TYPE_DATA_TYPE, 1, &ct, "relu precision");
        relu_pw.finalize ("relu pointwise");
        auto r = std::make_unique<Desc> (CUDNN_BACKEND_OPERATION_POINTWISE_DESCRIPTOR);
        r->setDesc (CUDNN_ATTR_OPERATION_POINTWISE_PW_DESCRIPTOR, relu_pw, "relu pw");
        r->setDesc (CUDNN_ATTR_OPERATION_POINTWISE_XDESC, add_out, "relu x");
        r->setDesc (CUDNN_ATTR_OPERATION_POINTWISE_YDESC, *tensors.back (), "relu y");
        r->finalize ("relu op");
        ops.push_back (std::move (r));
      }
    }
  } else if (kind == Kind::BwdData) {
    tensors.push_back (tensorDesc (1, dt, xd, align[0], false, cl)); // dx
    tensors.push_back (tensorDesc (2, dt, wd, align[1], false, cl)); // w
    tensors.push_back (tensorDesc (3, dt, yd, align[2], false, cl)); // dy
    uids = {1, 2, 3};
    auto op = std::make_unique<Desc> (CUDNN_BACKEND_OPERATION_CONVOLUTION_BACKWARD_DATA_DESCRIPTOR);
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_DATA_DX, *tensors[0], "bwd data dx");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_DATA_W, *tensors[1], "bwd data w");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_DATA_DY, *tensors[2], "bwd data dy");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_DATA_CONV_DESC, conv, "bwd data conv");
    op->set (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_DATA_ALPHA, CUDNN_TYPE_FLOAT, 1, &alpha, "bwd data alpha");
    op->set (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_DATA_BETA, CUDNN_TYPE_FLOAT, 1, &beta, "bwd data beta");
    op->finalize ("conv backward data op");
    ops.push_back (std::move (op));
  } else {
    tensors.push_back (tensorDesc (1, dt, xd, align[0], false, cl)); // x
    tensors.push_back (tensorDesc (2, dt, wd, align[1], false, cl)); // dw
    tensors.push_back (tensorDesc (3, dt, yd, align[2], false, cl)); // dy
    uids = {1, 2, 3};
    auto op = std::make_unique<Desc> (CUDNN_BACKEND_OPERATION_CONVOLUTION_BACKWARD_FILTER_DESCRIPTOR);
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_FILTER_X, *tensors[0], "bwd filter x");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_FILTER_DW, *tensors[1], "bwd filter dw");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_FILTER_DY, *tensors[2], "bwd filter dy");
    op->setDesc (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_FILTER_CONV_DESC, conv, "bwd filter conv");
    op->set (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_FILTER_ALPHA, CUDNN_TYPE_FLOAT, 1, &alpha, "bwd filter alpha");
    op->set (CUDNN_ATTR_OPERATION_CONVOLUTION_BWD_FILTER_BETA, CUDNN_TYPE_FLOAT, 1, &beta, "bwd filter beta");
    op->finalize ("conv backward filter op");
    ops.push_back (std::move (op));
  }

  Desc graph (CUDNN_BACKEND_OPERATIONGRAPH_DESCRIPTOR);
  std::vector<cudnnBackendDescriptor_t> raw_ops;
  for (auto& o : ops)
    raw_ops.push_back (o->get ());
  graph.set (CUDNN_ATTR_OPERATIONGRAPH_OPS, CUDNN_TYPE_BACKEND_DESCRIPTOR, static_cast<std::int64_t> (raw_ops.size ()),
             raw_ops.data (), "graph ops");
  graph.set (CUDNN_ATTR_OPERATIONGRAPH_HANDLE, CUDNN_TYPE_HANDLE, 1, &st.handle, "graph handle");
  if (graph.tryFinalize () != CUDNN_STATUS_SUCCESS)
    return {}; // e.g. a fusion pattern this cuDNN does not know
  auto plans = makePlans (st, graph, t == ElemType::F32, max_plans);
  for (auto& p : plans) {
    p->uids = uids;
    p->fused = kind == Kind::Fwd && bias;
  }
  return plans;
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
  auto plans = buildPlans (st, kind, t, s, bias, relu, align, autotuneCandidates (st));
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
