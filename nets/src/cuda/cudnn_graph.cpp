/*
 * pcl_dss: operation graphs (CONVOLUTION_FORWARD [+ POINTWISE add bias [+ POINTWISE relu]], CONVOLUTION_BACKWARD_DATA,
 * CONVOLUTION_BACKWARD_FILTER) and their execution plans from cuDNN's engine heuristics.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cudnn_graph.h"

#include <pcl/dss/common/error.h>

#include <algorithm>
#include <sstream>

namespace pcl {
namespace dss {
namespace cuda {
namespace cudnn {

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
  DSS_THROW (Exception, "pcl::dss::cuda::conv", msg);
}

namespace {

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
makePlans (cudnnHandle_t handle, const Desc& graph, bool strict_fp32, std::size_t max_plans)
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
      if (cudnnBackendSetAttribute (plan->get (), CUDNN_ATTR_EXECUTION_PLAN_HANDLE, CUDNN_TYPE_HANDLE, 1, &handle)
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

} // namespace

std::vector<std::unique_ptr<Plan>>
buildPlans (cudnnHandle_t handle, Kind kind, ElemType t, const ConvShape& s, bool bias, bool relu,
            const std::int64_t align[4], std::size_t max_plans)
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
  graph.set (CUDNN_ATTR_OPERATIONGRAPH_HANDLE, CUDNN_TYPE_HANDLE, 1, &handle, "graph handle");
  if (graph.tryFinalize () != CUDNN_STATUS_SUCCESS)
    return {}; // e.g. a fusion pattern this cuDNN does not know
  auto plans = makePlans (handle, graph, t == ElemType::F32, max_plans);
  for (auto& p : plans) {
    p->uids = uids;
    p->fused = kind == Kind::Fwd && bias;
  }
  return plans;
}

} // namespace cudnn
} // namespace cuda
} // namespace dss
} // namespace pcl
