/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Row-major GEMM through cuBLASLt (fp32 compute for every storage type, so fp32 stays exact: no TF32), with the
 * bias (+ ReLU) epilogue for the forward pass of InnerProduct.
 */
#include "cuda_ops.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>

#include <cublasLt.h>
#include <cuda_runtime_api.h>

#include <string>

namespace pcl {
namespace dss {
namespace cuda {

namespace {

const char* const kWhere = "pcl::dss::cuda::gemm";
constexpr std::size_t kMaxWorkspace = 32u << 20;

void
check (cublasStatus_t s, const char* what)
{
  if (s != CUBLAS_STATUS_SUCCESS)
    DSS_THROW (Exception, kWhere, std::string (what) + ": cuBLAS status " + std::to_string (static_cast<int> (s)));
}

cudaDataType_t
cudaType (ElemType t)
{
  switch (t) {
  case ElemType::F16:
    return CUDA_R_16F;
  case ElemType::BF16:
    return CUDA_R_16BF;
  default:
    return CUDA_R_32F;
  }
}

/** RAII holders of the cuBLASLt descriptors of one call. */
struct Layout
{
  cublasLtMatrixLayout_t l = nullptr;
  Layout (cudaDataType_t t, std::int64_t rows, std::int64_t cols, std::int64_t ld)
  {
    check (cublasLtMatrixLayoutCreate (&l, t, static_cast<std::uint64_t> (rows), static_cast<std::uint64_t> (cols), ld),
           "matrix layout");
  }
  ~Layout ()
  {
    if (l)
      cublasLtMatrixLayoutDestroy (l);
  }
  Layout (const Layout&) = delete;
  Layout&
  operator= (const Layout&)
      = delete;
};

struct MatmulDesc
{
  cublasLtMatmulDesc_t d = nullptr;
  MatmulDesc () { check (cublasLtMatmulDescCreate (&d, CUBLAS_COMPUTE_32F, CUDA_R_32F), "matmul descriptor"); }
  ~MatmulDesc ()
  {
    if (d)
      cublasLtMatmulDescDestroy (d);
  }
  MatmulDesc (const MatmulDesc&) = delete;
  MatmulDesc&
  operator= (const MatmulDesc&)
      = delete;
};

struct Preference
{
  cublasLtMatmulPreference_t p = nullptr;
  Preference () { check (cublasLtMatmulPreferenceCreate (&p), "matmul preference"); }
  ~Preference ()
  {
    if (p)
      cublasLtMatmulPreferenceDestroy (p);
  }
  Preference (const Preference&) = delete;
  Preference&
  operator= (const Preference&)
      = delete;
};

} // namespace

void
gemm (gpu::Context& ctx, ElemType t, bool trans_a, bool trans_b, std::int64_t m, std::int64_t n, std::int64_t k,
      float alpha, const void* a, const void* b, float beta, void* c, const void* bias, bool relu)
{
  if (m < 0 || n < 0 || k < 0)
    DSS_THROW (InvalidInput, kWhere, "negative matrix size");
  if (m == 0 || n == 0)
    return;
  if ((bias || relu) && beta != 0.f)
    DSS_THROW (InvalidInput, kWhere, "bias / relu epilogue needs beta = 0");
  if (k == 0) { // empty product: C = beta C
    axpby (ctx.stream (), t, m * n, 0.f, c, beta, c);
    if (bias)
      biasForward (ctx.stream (), t, m, n, 1, bias, c, relu);
    return;
  }
  cublasLtHandle_t handle = ctx.cublasLt ();
  const cudaDataType_t dt = cudaType (t);
  // Row-major C[m,n] = op(A) op(B) is column-major C^T[n,m] = op(B)^T op(A)^T: cuBLAS's "A" is our B.
  const cublasOperation_t op_b = trans_b ? CUBLAS_OP_T : CUBLAS_OP_N;
  const cublasOperation_t op_a = trans_a ? CUBLAS_OP_T : CUBLAS_OP_N;
  Layout lb (dt, trans_b ? k : n, trans_b ? n : k, trans_b ? k : n);
  Layout la (dt, trans_a ? m : k, trans_a ? k : m, trans_a ? m : k);
  Layout lc (dt, n, m, n);
  MatmulDesc desc;
  check (cublasLtMatmulDescSetAttribute (desc.d, CUBLASLT_MATMUL_DESC_TRANSA, &op_b, sizeof (op_b)), "transa");
  check (cublasLtMatmulDescSetAttribute (desc.d, CUBLASLT_MATMUL_DESC_TRANSB, &op_a, sizeof (op_a)), "transb");
  if (bias || relu) {
    const cublasLtEpilogue_t epi
        = bias ? (relu ? CUBLASLT_EPILOGUE_RELU_BIAS : CUBLASLT_EPILOGUE_BIAS) : CUBLASLT_EPILOGUE_RELU;
    check (cublasLtMatmulDescSetAttribute (desc.d, CUBLASLT_MATMUL_DESC_EPILOGUE, &epi, sizeof (epi)), "epilogue");
    if (bias)
      check (cublasLtMatmulDescSetAttribute (desc.d, CUBLASLT_MATMUL_DESC_BIAS_POINTER, &bias, sizeof (bias)),
             "bias pointer");
  }
  Preference pref;
  const std::size_t max_ws = kMaxWorkspace;
  check (
      cublasLtMatmulPreferenceSetAttribute (pref.p, CUBLASLT_MATMUL_PREF_MAX_WORKSPACE_BYTES, &max_ws, sizeof (max_ws)),
      "workspace preference");
  cublasLtMatmulHeuristicResult_t result{};
  int found = 0;
  check (cublasLtMatmulAlgoGetHeuristic (handle, desc.d, lb.l, la.l, lc.l, lc.l, pref.p, 1, &result, &found),
         "matmul heuristic");
  if (found < 1)
    DSS_THROW (Exception, kWhere,
               "no cuBLASLt algorithm for m=" + std::to_string (m) + " n=" + std::to_string (n)
                   + " k=" + std::to_string (k));
  void* ws = result.workspaceSize > 0 ? ctx.workspace (result.workspaceSize, kSlotLibrary) : nullptr;
  check (cublasLtMatmul (handle, desc.d, &alpha, b, lb.l, a, la.l, &beta, c, lc.l, c, lc.l, &result.algo, ws,
                         result.workspaceSize, ctx.stream ()),
         "cublasLtMatmul");
}

} // namespace cuda
} // namespace dss
} // namespace pcl
