/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Raw-pointer GPU operations behind the CUDA backend of pcl_dss_nets: convolutions through cuDNN's graph
 * (backend) API, matrix products through cuBLASLt, and this project's own kernels for everything else.
 * Nothing here knows Tensor or Layer: the layers (layers/<type>/<type>_cuda.cpp) pass device pointers, sizes and an
 * element type. Every operation runs on the stream it is given: pure kernels and copies take a cudaStream_t,
 * operations that need scratch memory or a library handle (convolutions, GEMMs, reductions) take the
 * gpu::Context whose stream, handles, workspaces and plan cache they use. Private to the library (not installed).
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <cuda_runtime_api.h>

namespace pcl {
namespace dss {
namespace gpu {
class Context;
} // namespace gpu
} // namespace dss
} // namespace pcl

namespace pcl {
namespace dss {
namespace cuda {

/** \brief Element type of device storage. Arithmetic is always fp32. */
enum class ElemType : int
{
  F32 = 0,
  F16 = 1,
  BF16 = 2
};

/** \brief Bytes per element of \a t (4, 2, 2). */
inline std::size_t
elemSize (ElemType t)
{
  return t == ElemType::F32 ? 4 : 2;
}

/** \brief Host <-> device / device <-> device copies on \a stream (cudaMemcpyAsync; a copy into pageable host
 * memory returns when it is complete). */
void
copyToDevice (cudaStream_t stream, void* dst, const void* src, std::size_t bytes);
void
copyToHost (cudaStream_t stream, void* dst, const void* src, std::size_t bytes);
void
copyDeviceToDevice (cudaStream_t stream, void* dst, const void* src, std::size_t bytes);
/** \brief Strided 2D copy on the device: \a rows rows of \a row_bytes each (cudaMemcpy2DAsync). */
void
copy2D (cudaStream_t stream, void* dst, std::size_t dst_pitch, const void* src, std::size_t src_pitch,
        std::size_t row_bytes, std::size_t rows);

/** Scratch slots of the context's workspaces used by these operations: 0 kernels' partial sums; 1 cuDNN /
 * cuBLASLt workspaces; 2 temporaries of accumulating (beta != 0) calls; 3 parameter gradients in the storage
 * dtype; 4 and 5 channels-last copies of a convolution's input and output. */
constexpr int kSlotPartial = 0, kSlotLibrary = 1, kSlotAccumulate = 2, kSlotParamGrad = 3, kSlotConvIn = 4,
              kSlotConvOut = 5;

// ---------------------------------------------------------------------------------------------------------------
// Element-wise kernels (n elements, any ElemType, fp32 arithmetic).

/** \brief dst[i] = value. */
void
fill (cudaStream_t stream, ElemType t, void* dst, std::int64_t n, float value);
/** \brief dst = cast(src) between element types (same count). */
void
cast (cudaStream_t stream, ElemType src_t, const void* src, ElemType dst_t, void* dst, std::int64_t n);
/** \brief y[i] = alpha * x[i] + beta * y[i] (beta = 0 never reads y). */
void
axpby (cudaStream_t stream, ElemType t, std::int64_t n, float alpha, const void* x, float beta, void* y);
/** \brief y = x > 0 ? x : slope * x (in place allowed). */
void
reluForward (cudaStream_t stream, ElemType t, std::int64_t n, const void* x, void* y, float slope = 0.f);
/** \brief dx = beta * dx + dy * (x > 0 ? 1 : slope) (dx may equal dy). */
void
reluBackward (cudaStream_t stream, ElemType t, std::int64_t n, const void* x, const void* dy, void* dx, float beta,
              float slope = 0.f);
/** \brief dst = cast(src) + beta * dst between element types (beta = 0 never reads dst). */
void
castAccumulate (cudaStream_t stream, ElemType src_t, const void* src, ElemType dst_t, void* dst, std::int64_t n,
                float beta);
/** \brief [n, c, inner] -> [n, inner, c_dst] (channels last), channels c..c_dst-1 zero (c_dst >= c). */
void
toChannelsLast (cudaStream_t stream, ElemType t, std::int64_t n, std::int64_t c, std::int64_t inner, std::int64_t c_dst,
                const void* src, void* dst);
/** \brief [n, inner, c_src] (channels last) -> [n, c, inner], keeping the first c channels (c_src >= c). */
void
fromChannelsLast (cudaStream_t stream, ElemType t, std::int64_t n, std::int64_t c, std::int64_t inner,
                  std::int64_t c_src, const void* src, void* dst);
/** \brief Geometry of a tap folding (an im2col over the last two spatial axes only): a source [n, c, d, h, w]
 * and a channels-last destination [n, d, oh, ow, cp] whose channel (ci * kh + j) * kw + l holds the source at
 * (d, oh + j - ph, ow + l - pw) (zero outside). A stride-1 convolution with kernel [kd, kh, kw] and pads [pd,
 * ph, pw] over the source equals one with kernel [kd, 1, 1] and pads [pd, 0, 0] over the destination (weights
 * folded likewise), whose c * kh * kw channels suit the tensor cores far better than a small c. */
struct FoldShape
{
  std::int64_t n = 1, c = 1, d = 1, h = 1, w = 1;
  std::int64_t oh = 1, ow = 1; ///< destination rows and columns (h + 2 ph - kh + 1 etc. for a full fold)
  std::int64_t kh = 1, kw = 1; ///< folded taps
  std::int64_t ph = 0, pw = 0; ///< their padding
  std::int64_t cp = 1;         ///< destination channels, >= c * kh * kw (the rest zero)
};
/** \brief dst = the tap folding of src (see FoldShape). */
void
unfoldTaps (cudaStream_t stream, ElemType t, const FoldShape& s, const void* src, void* dst);
/** \brief The adjoint: dst [n, c, d, h, w] = beta * dst + the sum over taps of src [n, d, oh, ow, cp]. */
void
foldTapsBack (cudaStream_t stream, ElemType t, const FoldShape& s, const void* src, void* dst, float beta);
/** \brief Inverted dropout: y = x * keep / (1 - ratio), keep drawn from a counter-based hash of (seed, i), so
 * the backward pass regenerates the same mask without storing it. */
void
dropoutForward (cudaStream_t stream, ElemType t, std::int64_t n, float ratio, std::uint64_t seed, const void* x,
                void* y);
/** \brief dx = dy * keep / (1 - ratio) with the mask of dropoutForward(seed); \a beta accumulates. */
void
dropoutBackward (cudaStream_t stream, ElemType t, std::int64_t n, float ratio, std::uint64_t seed, const void* dy,
                 void* dx, float beta);
/** \brief The keep decision of dropoutForward for element \a i (host copy of the device hash, for tests). */
bool
dropoutKeep (std::uint64_t seed, std::int64_t i, float ratio);

/** \brief y[o, c, i] += bias[c] (layout [outer, channels, inner]) and optionally ReLU. */
void
biasForward (cudaStream_t stream, ElemType t, std::int64_t outer, std::int64_t channels, std::int64_t inner,
             const void* bias, void* y, bool relu);
/** \brief db[c] = beta * db[c] + sum over outer and inner of dy[o, c, i] (fp32 accumulation; db is fp32, the
 * parameters' master type). */
void
biasBackward (gpu::Context& ctx, ElemType t, std::int64_t outer, std::int64_t channels, std::int64_t inner,
              const void* dy, float* db, float beta);

// ---------------------------------------------------------------------------------------------------------------
// Max pooling over 1 to 3 spatial dims, planes = N * C. Windows start at o * stride - pad and are clipped to
// the input; the argmax (flat index within the input plane, -1 for an empty window) is kept for the backward
// pass.

/** \brief Geometry of a pooling over planes x spatial (nd = 2 or 3; unused trailing dims = 1). */
struct PoolShape
{
  int nd = 3;
  std::int64_t planes = 0;
  std::int64_t in[3] = {1, 1, 1};
  std::int64_t out[3] = {1, 1, 1};
  std::int64_t kernel[3] = {1, 1, 1};
  std::int64_t stride[3] = {1, 1, 1};
  std::int64_t pad[3] = {0, 0, 0};
};
/** \brief y = max over each window; argmax (int32, one per output, may be nullptr at test time). */
void
maxPoolForward (cudaStream_t stream, ElemType t, const PoolShape& s, const void* x, void* y, std::int32_t* argmax);
/** \brief dx = beta * dx + the sum of dy over the outputs whose argmax is that input (a gather: no atomics).
 */
void
maxPoolBackward (cudaStream_t stream, ElemType t, const PoolShape& s, const void* dy, const std::int32_t* argmax,
                 void* dx, float beta);

// ---------------------------------------------------------------------------------------------------------------
// ROI max pooling (Fast R-CNN): rois [R, 5] fp32 = (batch index, x1, y1, x2, y2) in input-image pixels.

/** \brief Geometry of a ROI pooling. */
struct RoiPoolShape
{
  std::int64_t batch = 0, channels = 0, height = 0, width = 0;
  std::int64_t rois = 0, pooled_h = 7, pooled_w = 7;
  float spatial_scale = 1.f;
};
/** \brief y [R, C, ph, pw]; argmax (int32 flat index into the H x W plane, -1 for an empty bin). */
void
roiPoolForward (cudaStream_t stream, ElemType t, const RoiPoolShape& s, const void* x, const float* rois, void* y,
                std::int32_t* argmax);
/** \brief dx = beta * dx + scatter of dy through argmax (fp32 atomics into a scratch buffer, then one cast).
 */
void
roiPoolBackward (gpu::Context& ctx, ElemType t, const RoiPoolShape& s, const void* dy, const float* rois,
                 const std::int32_t* argmax, void* dx, float beta);

// ---------------------------------------------------------------------------------------------------------------
// Losses (fp32 results). Layout [N, C, inner]: class axis 1, inner = product of the spatial dims.

/** \brief Sums of a softmax log loss (before normalisation). */
struct SoftmaxLossSums
{
  double loss = 0;   ///< sum over non-ignored elements of -w log p_label
  double weight = 0; ///< sum of w over non-ignored elements
  double valid = 0;  ///< number of non-ignored elements
};
/** \brief Softmax over axis 1 of scores [N, C, inner] (logits, \a t) into prob (fp32, kept for backward);
 * labels [N, inner] hold class indices as floats (\a ignore = skip); weight [N, inner] may be nullptr (1).
 * Labels and weights use \a aux_t. \throw InvalidInput when a label is neither \a ignore nor an integer in
 * [0, C), or a weight is negative or not finite. */
SoftmaxLossSums
softmaxLossForward (gpu::Context& ctx, ElemType t, std::int64_t n, std::int64_t c, std::int64_t inner,
                    const void* scores, ElemType aux_t, const void* label, const void* weight, int ignore, float* prob);
/** \brief dscores = beta * dscores + scale * w * (prob - onehot(label)) (0 for ignored elements). */
void
softmaxLossBackward (cudaStream_t stream, ElemType t, std::int64_t n, std::int64_t c, std::int64_t inner,
                     const float* prob, ElemType aux_t, const void* label, const void* weight, int ignore, float scale,
                     void* dscores, float beta);

/** \brief Sums of a smooth L1 loss (before normalisation). */
struct SmoothL1Sums
{
  double loss = 0;    ///< sum_i w_i f(x_i - t_i)
  double weight = 0;  ///< sum_i w_i
  double nonzero = 0; ///< number of elements with w_i != 0
};
/** \brief (Thrown as InvalidInput by smoothL1Forward when a weight is negative or not finite.) */
/** \brief Smooth L1 (Fast R-CNN): f(d) = 0.5 (sigma d)^2 for |d| < 1 / sigma^2, |d| - 0.5 / sigma^2
 * otherwise. weight may be nullptr (1). Target and weight use \a aux_t. */
SmoothL1Sums
smoothL1Forward (gpu::Context& ctx, ElemType t, std::int64_t count, const void* x, ElemType aux_t, const void* target,
                 const void* weight, float sigma);
/** \brief dx = scale * w * f'(x - t) and dtarget = -dx (either may be nullptr; both overwritten). */
void
smoothL1Backward (cudaStream_t stream, ElemType t, std::int64_t count, const void* x, ElemType aux_t,
                  const void* target, const void* weight, float sigma, float scale, void* dx, void* dtarget);

// ---------------------------------------------------------------------------------------------------------------
// Convolution through cuDNN's graph API (2D or 3D, NC[D]HW packed, KC[T]RS filters, cross-correlation).
// Execution plans are built once per distinct problem (engine heuristics mode A, first engine that finalizes;
// for fp32 storage engines that down-convert to TF32 or use tensor cores are skipped so fp32 stays exact) and
// cached in the context; tuning comes from ctx.options ().conv.

/** \brief Geometry of one convolution. */
struct ConvShape
{
  int nd = 3;
  std::int64_t n = 1, c = 1, k = 1;
  std::int64_t in[3] = {1, 1, 1};
  std::int64_t kernel[3] = {1, 1, 1};
  std::int64_t stride[3] = {1, 1, 1};
  std::int64_t pad[3] = {0, 0, 0};
  std::int64_t out[3] = {1, 1, 1}; ///< (in + 2 pad - kernel) / stride + 1, filled by the caller
  /** x, y (and dx, dy) are [N, spatial..., C] in memory and w is [K, kernel..., C] (cuDNN's fast tensor-core
   * layout) instead of NC[D]HW / KC[T]RS; the dims are given in the same order either way. */
  bool channels_last = false;
};

/** \brief y = conv(x, w) [+ bias] [then ReLU]. The bias add and ReLU run inside cuDNN's fused graph where an
 * engine supports it (see convFusedLastCall()), else as a separate kernel. bias may be nullptr. */
void
convForward (gpu::Context& ctx, ElemType t, const ConvShape& s, const void* x, const void* w, const void* bias,
             bool relu, void* y);
/** \brief dx = beta * dx + conv_transpose(dy, w). */
void
convBackwardData (gpu::Context& ctx, ElemType t, const ConvShape& s, const void* dy, const void* w, void* dx,
                  float beta);
/** \brief dw = beta * dw + correlation of x and dy. */
void
convBackwardFilter (gpu::Context& ctx, ElemType t, const ConvShape& s, const void* x, const void* dy, void* dw,
                    float beta);
/** \brief Whether the last convForward on \a ctx ran bias/ReLU fused inside cuDNN. */
bool
convFusedLastCall (gpu::Context& ctx);
/** \brief Number of execution plans cached in \a ctx and a one-line description of the engines chosen (for
 * reports). */
std::size_t
convPlanCount (gpu::Context& ctx);
std::string
convPlanReport (gpu::Context& ctx);
/** \brief Drops the plans cached in \a ctx; used by tests. */
void
convClearCache (gpu::Context& ctx);

// ---------------------------------------------------------------------------------------------------------------
// Matrix products through cuBLASLt, row-major: C[m, n] = alpha * op(A) op(B) + beta * C (+ bias[n], + ReLU),
// with op(A) = A [m, k] or A^T when A is stored [k, m]; same for B ([k, n] or stored [n, k]). fp32
// accumulation.

/** \brief One row-major GEMM. bias (length n, same ElemType) and relu only with beta = 0. */
void
gemm (gpu::Context& ctx, ElemType t, bool trans_a, bool trans_b, std::int64_t m, std::int64_t n, std::int64_t k,
      float alpha, const void* a, const void* b, float beta, void* c, const void* bias = nullptr, bool relu = false);

} // namespace cuda
} // namespace dss
} // namespace pcl
