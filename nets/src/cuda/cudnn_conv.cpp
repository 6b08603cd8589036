/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Convolutions through cuDNN's graph (backend) API: cudnnBackendCreateDescriptor / SetAttribute / Finalize build an
 * operation graph (CONVOLUTION_FORWARD [+ POINTWISE add bias [+ POINTWISE relu]], or CONVOLUTION_BACKWARD_DATA, or
 * CONVOLUTION_BACKWARD_FILTER), engine heuristics (mode A) rank the engines, and the first engine config that
 * finalizes into an execution plan is kept, cached per problem (shape, type, fusion, pointer alignment). Workspaces
 * come from the backend's shared scratch slot 1. No legacy cuDNN call is used.
 */
#include "cuda_ops.h"

#include <pcl/dss/common/error.h>

#include <cudnn.h>
#include <cuda_runtime_api.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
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
  operator= (const Desc&) = delete;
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

std::unique_ptr<Desc>
tensorDesc (std::int64_t uid, cudnnDataType_t type, const std::vector<std::int64_t>& dims, std::int64_t alignment,
            bool is_virtual)
{
  auto d = std::make_unique<Desc> (CUDNN_BACKEND_TENSOR_DESCRIPTOR);
  std::vector<std::int64_t> strides (dims.size ());
  std::int64_t s = 1;
  for (std::size_t i = dims.size (); i-- > 0;) {
    strides[i] = s;
    s *= dims[i];
  }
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
};

/** cuDNN handle (one per process, device current at first use) and the plan cache. */
struct State
{
  cudnnHandle_t handle = nullptr;
  std::map<std::string, std::unique_ptr<Plan>> plans;
  std::map<std::string, bool> no_fusion; // problems whose fused graph no engine supports
  bool last_fused = false;
  std::mutex mutex;
  ~State ()
  {
    plans.clear ();
    if (handle)
      cudnnDestroy (handle);
  }
};

State&
state ()
{
  static State s;
  if (!s.handle) {
    check (cudnnCreate (&s.handle), "cudnnCreate");
    check (cudnnSetStream (s.handle, nullptr), "cudnnSetStream");
  }
  return s;
}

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
  if (cudnnBackendGetAttribute (cfg, CUDNN_ATTR_ENGINECFG_ENGINE, CUDNN_TYPE_BACKEND_DESCRIPTOR, 1, &got, &e) !=
      CUDNN_STATUS_SUCCESS)
    return false;
  std::int64_t index = -1;
  cudnnBackendGetAttribute (e, CUDNN_ATTR_ENGINE_GLOBAL_INDEX, CUDNN_TYPE_INT64, 1, &got, &index);
  cudnnBackendNumericalNote_t notes[CUDNN_NUMERICAL_NOTE_TYPE_COUNT];
  std::int64_t n_notes = 0;
  if (cudnnBackendGetAttribute (e, CUDNN_ATTR_ENGINE_NUMERICAL_NOTE, CUDNN_TYPE_NUMERICAL_NOTE,
                                CUDNN_NUMERICAL_NOTE_TYPE_COUNT, &n_notes, notes) != CUDNN_STATUS_SUCCESS)
    n_notes = 0;
  std::ostringstream os;
  os << "engine " << index;
  for (std::int64_t i = 0; i < n_notes; ++i) {
    if (strict_fp32 && (notes[i] == CUDNN_NUMERICAL_NOTE_TENSOR_CORE ||
                        notes[i] == CUDNN_NUMERICAL_NOTE_DOWN_CONVERT_INPUTS ||
                        notes[i] == CUDNN_NUMERICAL_NOTE_REDUCED_PRECISION_REDUCTION))
      return false;
    os << (i == 0 ? " [" : ",") << static_cast<int> (notes[i]);
    if (i + 1 == n_notes)
      os << "]";
  }
  *name = os.str ();
  return true;
}

#if CUDNN_VERSION >= 91000
#define DSS_CUDNN_DEVICEPROP 1
#endif

/** Heuristics mode A (then the fallback list) over \a graph; the first acceptable config that finalizes wins. */
std::unique_ptr<Plan>
makePlan (State& st, const Desc& graph, bool strict_fp32)
{
#ifdef DSS_CUDNN_DEVICEPROP
  Desc devprop (CUDNN_BACKEND_DEVICEPROP_DESCRIPTOR);
  devprop.set (CUDNN_ATTR_DEVICEPROP_HANDLE, CUDNN_TYPE_HANDLE, 1, &st.handle, "deviceprop handle");
  devprop.finalize ("deviceprop");
#endif
  for (cudnnBackendHeurMode_t mode : {CUDNN_HEUR_MODE_A, CUDNN_HEUR_MODE_FALLBACK}) {
    Desc heur (CUDNN_BACKEND_ENGINEHEUR_DESCRIPTOR);
    heur.setDesc (CUDNN_ATTR_ENGINEHEUR_OPERATION_GRAPH, graph, "heuristics graph");
    heur.set (CUDNN_ATTR_ENGINEHEUR_MODE, CUDNN_TYPE_HEUR_MODE, 1, &mode, "heuristics mode");
#ifdef DSS_CUDNN_DEVICEPROP
    heur.setDesc (CUDNN_ATTR_ENGINEHEUR_DEVICEPROP, devprop, "heuristics deviceprop");
#endif
    if (heur.tryFinalize () != CUDNN_STATUS_SUCCESS)
      continue;
    std::int64_t count = 0;
    if (cudnnBackendGetAttribute (heur.get (), CUDNN_ATTR_ENGINEHEUR_RESULTS, CUDNN_TYPE_BACKEND_DESCRIPTOR, 0, &count,
                                  nullptr) != CUDNN_STATUS_SUCCESS ||
        count <= 0)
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
                                  &got, raw.data ()) != CUDNN_STATUS_SUCCESS)
      continue;
    for (std::int64_t i = 0; i < got && i < count; ++i) {
      std::string name;
      if (!acceptable (raw[i], strict_fp32, &name))
        continue;
      auto plan = std::make_unique<Desc> (CUDNN_BACKEND_EXECUTION_PLAN_DESCRIPTOR);
      if (cudnnBackendSetAttribute (plan->get (), CUDNN_ATTR_EXECUTION_PLAN_ENGINE_CONFIG,
                                    CUDNN_TYPE_BACKEND_DESCRIPTOR, 1, &raw[i]) != CUDNN_STATUS_SUCCESS)
        continue;
#ifdef DSS_CUDNN_DEVICEPROP
      cudnnBackendDescriptor_t dp = devprop.get ();
      if (cudnnBackendSetAttribute (plan->get (), CUDNN_ATTR_EXECUTION_PLAN_DEVICEPROP, CUDNN_TYPE_BACKEND_DESCRIPTOR,
                                    1, &dp) != CUDNN_STATUS_SUCCESS)
        continue;
#else
      if (cudnnBackendSetAttribute (plan->get (), CUDNN_ATTR_EXECUTION_PLAN_HANDLE, CUDNN_TYPE_HANDLE, 1,
                                    &st.handle) != CUDNN_STATUS_SUCCESS)
        continue;
#endif
      if (plan->tryFinalize () != CUDNN_STATUS_SUCCESS)
        continue;
      auto p = std::make_unique<Plan> ();
      std::int64_t ws = 0;
      cudnnBackendGetAttribute (plan->get (), CUDNN_ATTR_EXECUTION_PLAN_WORKSPACE_SIZE, CUDNN_TYPE_INT64, 1, &got,
                                &ws);
      p->plan = std::move (plan);
      p->workspace = ws;
      p->engine = name + (mode == CUDNN_HEUR_MODE_A ? " (heur A)" : " (fallback)");
      return p;
    }
  }
  return nullptr;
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

/** Builds the operation graph of \a kind and its plan; nullptr when no engine takes it. */
std::unique_ptr<Plan>
buildPlan (State& st, Kind kind, ElemType t, const ConvShape& s, bool bias, bool relu, const std::int64_t align[4])
{
  const cudnnDataType_t dt = dataType (t);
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
    tensors.push_back (tensorDesc (1, dt, xd, align[0], false));
    tensors.push_back (tensorDesc (2, dt, wd, align[1], false));
    uids = {1, 2, 3};
    const bool fused = bias;
    // conv output: y itself, or a virtual fp32 tensor feeding the pointwise chain
    tensors.push_back (fused ? tensorDesc (5, ct, yd, 16, true) : tensorDesc (3, dt, yd, align[2], false));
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
      tensors.push_back (tensorDesc (4, dt, bd, align[3], false));
      const Desc& conv_out = *tensors[2];
      tensors.push_back (relu ? tensorDesc (6, ct, yd, 16, true) : tensorDesc (3, dt, yd, align[2], false));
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
        tensors.push_back (tensorDesc (3, dt, yd, align[2], false));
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
  }
  else if (kind == Kind::BwdData) {
    tensors.push_back (tensorDesc (1, dt, xd, align[0], false)); // dx
    tensors.push_back (tensorDesc (2, dt, wd, align[1], false)); // w
    tensors.push_back (tensorDesc (3, dt, yd, align[2], false)); // dy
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
  }
  else {
    tensors.push_back (tensorDesc (1, dt, xd, align[0], false)); // x
    tensors.push_back (tensorDesc (2, dt, wd, align[1], false)); // dw
    tensors.push_back (tensorDesc (3, dt, yd, align[2], false)); // dy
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
#ifndef DSS_CUDNN_DEVICEPROP
  graph.set (CUDNN_ATTR_OPERATIONGRAPH_HANDLE, CUDNN_TYPE_HANDLE, 1, &st.handle, "graph handle");
#endif
  if (graph.tryFinalize () != CUDNN_STATUS_SUCCESS)
    return nullptr; // e.g. a fusion pattern this cuDNN does not know
  auto plan = makePlan (st, graph, t == ElemType::F32);
  if (plan) {
    plan->uids = uids;
    plan->fused = kind == Kind::Fwd && bias;
  }
  return plan;
}

std::string
keyOf (Kind kind, ElemType t, const ConvShape& s, bool bias, bool relu, const std::int64_t align[4])
{
  std::ostringstream os;
  os << static_cast<int> (kind) << ':' << static_cast<int> (t) << ':' << s.nd << ':' << s.n << ',' << s.c << ','
     << s.k;
  for (int i = 0; i < s.nd; ++i)
    os << '|' << s.in[i] << ',' << s.kernel[i] << ',' << s.stride[i] << ',' << s.pad[i];
  os << ':' << bias << relu << ':' << align[0] << align[1] << align[2] << align[3];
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
  return os.str ();
}

const Plan*
getPlan (State& st, Kind kind, ElemType t, const ConvShape& s, bool bias, bool relu, const std::int64_t align[4])
{
  const std::string key = keyOf (kind, t, s, bias, relu, align);
  auto it = st.plans.find (key);
  if (it != st.plans.end ())
    return it->second.get ();
  auto plan = buildPlan (st, kind, t, s, bias, relu, align);
  if (!plan)
    return nullptr;
  const Plan* p = plan.get ();
  st.plans.emplace (key, std::move (plan));
  return p;
}

void
execute (State& st, const Plan& p, const std::vector<void*>& ptrs)
{
  void* ws = p.workspace > 0 ? workspace (static_cast<std::size_t> (p.workspace), 1) : nullptr;
  Desc pack (CUDNN_BACKEND_VARIANT_PACK_DESCRIPTOR);
  pack.set (CUDNN_ATTR_VARIANT_PACK_UNIQUE_IDS, CUDNN_TYPE_INT64, static_cast<std::int64_t> (p.uids.size ()),
            p.uids.data (), "variant uids");
  pack.set (CUDNN_ATTR_VARIANT_PACK_DATA_POINTERS, CUDNN_TYPE_VOID_PTR, static_cast<std::int64_t> (ptrs.size ()),
            ptrs.data (), "variant pointers");
  pack.set (CUDNN_ATTR_VARIANT_PACK_WORKSPACE, CUDNN_TYPE_VOID_PTR, 1, &ws, "variant workspace");
  pack.finalize ("variant pack");
  check (cudnnBackendExecute (st.handle, p.plan->get (), pack.get ()), "cudnnBackendExecute");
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
convForward (ElemType t, const ConvShape& s, const void* x, const void* w, const void* bias, bool relu, void* y)
{
  checkShape (s);
  State& st = state ();
  std::lock_guard<std::mutex> lock (st.mutex);
  const std::int64_t align[4] = {alignmentOf (x), alignmentOf (w), alignmentOf (y), alignmentOf (bias)};
  const bool want_fused = bias != nullptr;
  const std::string fkey = keyOf (Kind::Fwd, t, s, true, relu, align);
  if (want_fused && !st.no_fusion.count (fkey)) {
    if (const Plan* p = getPlan (st, Kind::Fwd, t, s, true, relu, align)) {
      execute (st, *p, {const_cast<void*> (x), const_cast<void*> (w), y, const_cast<void*> (bias)});
      st.last_fused = true;
      return;
    }
    st.no_fusion[fkey] = true;
  }
  const Plan* p = getPlan (st, Kind::Fwd, t, s, false, false, align);
  if (!p)
    DSS_THROW (Exception, kWhere, "no cuDNN engine supports the forward convolution " + describe (s));
  execute (st, *p, {const_cast<void*> (x), const_cast<void*> (w), y});
  st.last_fused = false;
  if (bias || relu) {
    const std::int64_t inner = numel (1, 1, s.out, s.nd);
    if (bias)
      biasForward (t, s.n, s.k, inner, bias, y, relu);
    else
      reluForward (t, s.n * s.k * inner, y, y);
  }
}

void
convBackwardData (ElemType t, const ConvShape& s, const void* dy, const void* w, void* dx, float beta)
{
  checkShape (s);
  State& st = state ();
  std::lock_guard<std::mutex> lock (st.mutex);
  const std::int64_t nx = numel (s.n, s.c, s.in, s.nd);
  void* out = beta == 0.f ? dx : workspace (static_cast<std::size_t> (nx) * elemSize (t), 2);
  const std::int64_t align[4] = {alignmentOf (out), alignmentOf (w), alignmentOf (dy), 16};
  const Plan* p = getPlan (st, Kind::BwdData, t, s, false, false, align);
  if (!p)
    DSS_THROW (Exception, kWhere, "no cuDNN engine supports the backward-data convolution " + describe (s));
  execute (st, *p, {out, const_cast<void*> (w), const_cast<void*> (dy)});
  if (out != dx)
    axpby (t, nx, 1.f, out, beta, dx);
}

void
convBackwardFilter (ElemType t, const ConvShape& s, const void* x, const void* dy, void* dw, float beta)
{
  checkShape (s);
  State& st = state ();
  std::lock_guard<std::mutex> lock (st.mutex);
  const std::int64_t nw = numel (s.k, s.c, s.kernel, s.nd);
  void* out = beta == 0.f ? dw : workspace (static_cast<std::size_t> (nw) * elemSize (t), 2);
  const std::int64_t align[4] = {alignmentOf (x), alignmentOf (out), alignmentOf (dy), 16};
  const Plan* p = getPlan (st, Kind::BwdFilter, t, s, false, false, align);
  if (!p)
    DSS_THROW (Exception, kWhere, "no cuDNN engine supports the backward-filter convolution " + describe (s));
  execute (st, *p, {const_cast<void*> (x), out, const_cast<void*> (dy)});
  if (out != dw)
    axpby (t, nw, 1.f, out, beta, dw);
}

bool
convFusedLastCall ()
{
  return state ().last_fused;
}

std::size_t
convPlanCount ()
{
  State& st = state ();
  std::lock_guard<std::mutex> lock (st.mutex);
  return st.plans.size ();
}

std::string
convPlanReport ()
{
  State& st = state ();
  std::lock_guard<std::mutex> lock (st.mutex);
  std::ostringstream os;
  for (const auto& kv : st.plans)
    os << kv.first << " -> " << kv.second->engine << (kv.second->fused ? " fused" : "") << " ws "
       << kv.second->workspace << "\n";
  return os.str ();
}

void
convClearCache ()
{
  State& st = state ();
  std::lock_guard<std::mutex> lock (st.mutex);
  st.plans.clear ();
  st.no_fusion.clear ();
}

} // namespace cuda
} // namespace dss
} // namespace pcl
