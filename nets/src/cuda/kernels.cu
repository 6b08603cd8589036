/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The CUDA backend's own kernels: element-wise ops, casts, bias, max pooling 2D/3D, ROI pooling, dropout and
 * the two losses. Raw pointers only (no PCL / Eigen / OpenCV headers). Storage is fp32, fp16 or bf16;
 * arithmetic is fp32.
 */
#include "cuda_ops.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/device.h>

#include <cuda_bf16.h>
#include <cuda_fp16.h>
#include <cuda_runtime_api.h>

#include <cub/block/block_reduce.cuh>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace pcl {
namespace dss {
namespace cuda {

namespace {

constexpr int kThreads = 256;

inline unsigned
gridFor (std::int64_t n)
{
  const std::int64_t b = (n + kThreads - 1) / kThreads;
  return static_cast<unsigned> (std::min<std::int64_t> (std::max<std::int64_t> (b, 1), 1 << 20));
}

__device__ __forceinline__ float
ld (const float* p, std::int64_t i)
{
  return p[i];
}
__device__ __forceinline__ float
ld (const __half* p, std::int64_t i)
{
  return __half2float (p[i]);
}
__device__ __forceinline__ float
ld (const __nv_bfloat16* p, std::int64_t i)
{
  return __bfloat162float (p[i]);
}
__device__ __forceinline__ void
st (float* p, std::int64_t i, float v)
{
  p[i] = v;
}
__device__ __forceinline__ void
st (__half* p, std::int64_t i, float v)
{
  p[i] = __float2half_rn (v);
}
__device__ __forceinline__ void
st (__nv_bfloat16* p, std::int64_t i, float v)
{
  p[i] = __float2bfloat16_rn (v);
}

// Reads an optional auxiliary array (labels, weights, targets) of any element type.
__device__ __forceinline__ float
ldAux (int aux_t, const void* p, std::int64_t i, float fallback)
{
  if (!p)
    return fallback;
  switch (aux_t) {
  case 1:
    return ld (static_cast<const __half*> (p), i);
  case 2:
    return ld (static_cast<const __nv_bfloat16*> (p), i);
  default:
    return ld (static_cast<const float*> (p), i);
  }
}

#define DSS_GRID_LOOP(i, n)                                                                                            \
  for (std::int64_t i = blockIdx.x * static_cast<std::int64_t> (blockDim.x) + threadIdx.x; i < (n);                    \
       i += static_cast<std::int64_t> (blockDim.x) * gridDim.x)

// Calls f(T*) with the pointer type of the element type (a generic lambda instantiated three times).
template <typename F>
void
dispatch (ElemType t, F&& f)
{
  switch (t) {
  case ElemType::F32:
    f (static_cast<float*> (nullptr));
    break;
  case ElemType::F16:
    f (static_cast<__half*> (nullptr));
    break;
  case ElemType::BF16:
    f (static_cast<__nv_bfloat16*> (nullptr));
    break;
  }
}

// ------------------------------------------------------------------------------------------------- transpose
// Batched tiled transpose of the last two axes: element (b, r, c) of src (row-major rows of C, rows at stride
// sR, batches at sB) goes to dst[b * dB + c * dC + r]; rows r in [R, Rp) of the destination are zero-filled.
// Raw bits: U is a 2- or 4-byte unsigned type (0 is +0.0 in every storage type). One block per 32 x 32 tile,
// flat grid.
constexpr int kTile = 32;

template <typename U>
__global__ void
kTranspose (std::int64_t R, std::int64_t Rp, std::int64_t C, std::int64_t sB, std::int64_t sR, std::int64_t dB,
            std::int64_t dC, std::int64_t tiles_r, std::int64_t tiles_c, const U* __restrict__ src, U* __restrict__ dst)
{
  __shared__ U tile[kTile][kTile + 1];
  const std::int64_t per_batch = tiles_r * tiles_c;
  const std::int64_t t = blockIdx.x;
  const std::int64_t b = t / per_batch;
  const std::int64_t q = t % per_batch;
  const std::int64_t r0 = (q / tiles_c) * kTile;
  const std::int64_t c0 = (q % tiles_c) * kTile;
  const U* sp = src + b * sB;
  U* dp = dst + b * dB;
  for (int j = threadIdx.y; j < kTile; j += blockDim.y) {
    const std::int64_t r = r0 + j, c = c0 + threadIdx.x;
    tile[j][threadIdx.x] = (r < R && c < C) ? sp[r * sR + c] : U (0);
  }
  __syncthreads ();
  for (int j = threadIdx.y; j < kTile; j += blockDim.y) {
    const std::int64_t c = c0 + j, r = r0 + threadIdx.x;
    if (c < C && r < Rp)
      dp[c * dC + r] = tile[threadIdx.x][j];
  }
}

void
launchTranspose (cudaStream_t stream, ElemType t, std::int64_t n, std::int64_t R, std::int64_t Rp, std::int64_t C,
                 std::int64_t sB, std::int64_t sR, std::int64_t dB, std::int64_t dC, const void* src, void* dst,
                 const char* where)
{
  if (n <= 0 || Rp <= 0 || C <= 0)
    return;
  const std::int64_t tr = (Rp + kTile - 1) / kTile, tc = (C + kTile - 1) / kTile;
  const std::int64_t blocks = n * tr * tc;
  if (blocks > std::numeric_limits<int>::max ())
    DSS_THROW (InvalidInput, where, "tensor too large for one transpose launch");
  const dim3 block (kTile, 8);
  if (elemSize (t) == 2)
    kTranspose<<<static_cast<unsigned> (blocks), block, 0, stream>>> (
        R, Rp, C, sB, sR, dB, dC, tr, tc, static_cast<const unsigned short*> (src), static_cast<unsigned short*> (dst));
  else
    kTranspose<<<static_cast<unsigned> (blocks), block, 0, stream>>> (
        R, Rp, C, sB, sR, dB, dC, tr, tc, static_cast<const unsigned int*> (src), static_cast<unsigned int*> (dst));
  gpu::checkLaunch (where);
}

// ------------------------------------------------------------------------------------------------- tap
// folding dst [n, d, oh, ow, cp] (channels last) with dst[.., (c * kh + j) * kw + l] = src[n, c, d, oh + j -
// ph, ow + l - pw] (src [n, c, d, h, w]; zero outside the source and for channels >= c * kh * kw). Raw bits,
// one thread per output.
template <typename U>
__global__ void
kUnfold (FoldShape a, const U* __restrict__ src, U* __restrict__ dst)
{
  // one block per destination row (n, d, oh); thread x = destination channel (fixed), thread y steps over ow:
  // no index division in the loop, and the warp's stores are contiguous
  const std::int64_t row = blockIdx.x;
  const std::int64_t oh = row % a.oh;
  const std::int64_t d = (row / a.oh) % a.d;
  const std::int64_t n = row / (a.oh * a.d);
  U* out = dst + row * a.ow * a.cp;
  const int ch = threadIdx.x;
  const std::int64_t taps = a.kh * a.kw;
  const bool real = ch < a.c * taps;
  const std::int64_t c = real ? ch / taps : 0, j = real ? (ch / a.kw) % a.kh : 0, l = real ? ch % a.kw : 0;
  const std::int64_t h = oh + j - a.ph;
  const bool hin = real && h >= 0 && h < a.h;
  const U* in = src + (((n * a.c + c) * a.d + d) * a.h + (hin ? h : 0)) * a.w + l - a.pw;
  for (std::int64_t ow = threadIdx.y; ow < a.ow; ow += blockDim.y) {
    const std::int64_t w = ow + l - a.pw;
    out[ow * a.cp + ch] = (hin && w >= 0 && w < a.w) ? in[ow] : U (0);
  }
}

// The adjoint of kUnfold: dst[n, c, d, h, w] = beta * dst + sum over the taps (j, l) of src[n, d, h - j + ph,
// w - l + pw, (c * kh + j) * kw + l] (a gather, no atomics).
template <typename T>
__global__ void
kFoldBack (FoldShape a, std::int64_t total, const T* __restrict__ src, T* __restrict__ dst, float beta)
{
  DSS_GRID_LOOP (idx, total)
  {
    std::int64_t r = idx;
    const std::int64_t w = r % a.w;
    r /= a.w;
    const std::int64_t h = r % a.h;
    r /= a.h;
    const std::int64_t d = r % a.d;
    r /= a.d;
    const std::int64_t c = r % a.c;
    const std::int64_t n = r / a.c;
    float g = 0.f;
    for (std::int64_t j = 0; j < a.kh; ++j) {
      const std::int64_t oh = h - j + a.ph;
      if (oh < 0 || oh >= a.oh)
        continue;
      for (std::int64_t l = 0; l < a.kw; ++l) {
        const std::int64_t ow = w - l + a.pw;
        if (ow < 0 || ow >= a.ow)
          continue;
        g += ld (src, (((n * a.d + d) * a.oh + oh) * a.ow + ow) * a.cp + (c * a.kh + j) * a.kw + l);
      }
    }
    st (dst, idx, beta == 0.f ? g : g + beta * ld (dst, idx));
  }
}

void
checkFold (const FoldShape& a, const char* where)
{
  if (a.n < 0 || a.c < 1 || a.d < 1 || a.h < 1 || a.w < 1 || a.oh < 1 || a.ow < 1 || a.kh < 1 || a.kw < 1 || a.ph < 0
      || a.pw < 0 || a.cp < a.c * a.kh * a.kw || a.oh + a.kh - 1 > a.h + 2 * a.ph || a.ow + a.kw - 1 > a.w + 2 * a.pw)
    DSS_THROW (InvalidInput, where, "bad tap-folding geometry");
}

// -------------------------------------------------------------------------------------------------
// element-wise
template <typename T>
__global__ void
kFill (T* d, std::int64_t n, float v)
{
  DSS_GRID_LOOP (i, n) st (d, i, v);
}

template <typename S, typename D>
__global__ void
kCast (const S* s, D* d, std::int64_t n)
{
  DSS_GRID_LOOP (i, n) st (d, i, ld (s, i));
}

template <typename T>
__global__ void
kAxpby (std::int64_t n, float a, const T* x, float b, T* y)
{
  DSS_GRID_LOOP (i, n) st (y, i, b == 0.f ? a * ld (x, i) : a * ld (x, i) + b * ld (y, i));
}

template <typename T>
__global__ void
kAccumF32 (std::int64_t n, const float* x, float b, T* y)
{
  DSS_GRID_LOOP (i, n) st (y, i, b == 0.f ? x[i] : x[i] + b * ld (y, i));
}

template <typename S, typename D>
__global__ void
kCastAcc (const S* s, D* d, std::int64_t n, float b)
{
  DSS_GRID_LOOP (i, n) st (d, i, b == 0.f ? ld (s, i) : ld (s, i) + b * ld (d, i));
}

template <typename T>
__global__ void
kRelu (std::int64_t n, const T* x, T* y, float slope)
{
  DSS_GRID_LOOP (i, n)
  {
    const float v = ld (x, i);
    st (y, i, v > 0.f ? v : slope * v);
  }
}

template <typename T>
__global__ void
kReluBwd (std::int64_t n, const T* x, const T* dy, T* dx, float beta, float slope)
{
  DSS_GRID_LOOP (i, n)
  {
    const float g = ld (x, i) > 0.f ? ld (dy, i) : slope * ld (dy, i);
    st (dx, i, beta == 0.f ? g : g + beta * ld (dx, i));
  }
}

__host__ __device__ __forceinline__ bool
keepHash (std::uint64_t seed, std::int64_t i, float ratio)
{
  // splitmix64 of (seed, i): 24 uniform bits compared with the drop ratio
  std::uint64_t z = seed + (static_cast<std::uint64_t> (i) + 1ull) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  const float u = static_cast<float> (z >> 40) * (1.f / 16777216.f);
  return u >= ratio;
}

template <typename T>
__global__ void
kDropout (std::int64_t n, float ratio, std::uint64_t seed, const T* x, T* y, float beta)
{
  const float scale = 1.f / (1.f - ratio);
  DSS_GRID_LOOP (i, n)
  {
    const float v = keepHash (seed, i, ratio) ? ld (x, i) * scale : 0.f;
    st (y, i, beta == 0.f ? v : v + beta * ld (y, i));
  }
}

template <typename T>
__global__ void
kBias (std::int64_t total, std::int64_t channels, std::int64_t inner, const T* b, T* y, bool relu)
{
  DSS_GRID_LOOP (i, total)
  {
    const std::int64_t c = (i / inner) % channels;
    float v = ld (y, i) + ld (b, c);
    st (y, i, relu ? fmaxf (v, 0.f) : v);
  }
}

// partial[c * splits + s] = sum over the s-th slice of (outer x inner) of dy[o, c, i]
template <typename T>
__global__ void
kBiasPartial (std::int64_t outer, std::int64_t channels, std::int64_t inner, int splits, const T* dy, float* partial)
{
  using Reduce = cub::BlockReduce<float, kThreads>;
  __shared__ typename Reduce::TempStorage tmp;
  const std::int64_t c = blockIdx.x;
  const int s = blockIdx.y;
  const std::int64_t per = outer * inner;
  float acc = 0.f;
  for (std::int64_t j = s * static_cast<std::int64_t> (kThreads) + threadIdx.x; j < per;
       j += static_cast<std::int64_t> (kThreads) * splits) {
    const std::int64_t o = j / inner, i = j % inner;
    acc += ld (dy, (o * channels + c) * inner + i);
  }
  const float tot = Reduce (tmp).Sum (acc);
  if (threadIdx.x == 0)
    partial[c * splits + s] = tot;
}

__global__ void
kBiasFinish (std::int64_t channels, int splits, const float* partial, float* db, float beta)
{
  DSS_GRID_LOOP (c, channels)
  {
    float acc = 0.f;
    for (int s = 0; s < splits; ++s)
      acc += partial[c * splits + s];
    db[c] = beta == 0.f ? acc : acc + beta * db[c];
  }
}

// ------------------------------------------------------------------------------------------------- max
// pooling
struct PoolArgs
{
  std::int64_t in[3], out[3], k[3], s[3], p[3];
  std::int64_t in_plane, out_plane;
};

template <typename T>
__global__ void
kMaxPool (PoolArgs a, std::int64_t total, const T* x, T* y, std::int32_t* argmax)
{
  DSS_GRID_LOOP (idx, total)
  {
    const std::int64_t plane = idx / a.out_plane;
    std::int64_t r = idx % a.out_plane;
    const std::int64_t ow = r % a.out[2];
    r /= a.out[2];
    const std::int64_t oh = r % a.out[1];
    const std::int64_t od = r / a.out[1];
    const std::int64_t d0 = max (od * a.s[0] - a.p[0], std::int64_t (0));
    const std::int64_t d1 = min (od * a.s[0] - a.p[0] + a.k[0], a.in[0]);
    const std::int64_t h0 = max (oh * a.s[1] - a.p[1], std::int64_t (0));
    const std::int64_t h1 = min (oh * a.s[1] - a.p[1] + a.k[1], a.in[1]);
    const std::int64_t w0 = max (ow * a.s[2] - a.p[2], std::int64_t (0));
    const std::int64_t w1 = min (ow * a.s[2] - a.p[2] + a.k[2], a.in[2]);
    const T* xp = x + plane * a.in_plane;
    float best = -INFINITY;
    std::int64_t arg = -1;
    for (std::int64_t d = d0; d < d1; ++d)
      for (std::int64_t h = h0; h < h1; ++h)
        for (std::int64_t w = w0; w < w1; ++w) {
          const std::int64_t j = (d * a.in[1] + h) * a.in[2] + w;
          const float v = ld (xp, j);
          if (v > best || arg < 0) { // first maximum wins; NaN-free inputs assumed, a NaN never displaces
            best = v;
            arg = j;
          }
        }
    st (y, idx, arg < 0 ? 0.f : best);
    if (argmax)
      argmax[idx] = static_cast<std::int32_t> (arg);
  }
}

template <typename T>
__global__ void
kMaxPoolBwd (PoolArgs a, std::int64_t total, const T* dy, const std::int32_t* argmax, T* dx, float beta)
{
  DSS_GRID_LOOP (idx, total)
  {
    const std::int64_t plane = idx / a.in_plane;
    const std::int64_t j = idx % a.in_plane;
    std::int64_t r = j;
    const std::int64_t iw = r % a.in[2];
    r /= a.in[2];
    const std::int64_t ih = r % a.in[1];
    const std::int64_t id = r / a.in[1];
    std::int64_t lo[3], hi[3];
    const std::int64_t iv[3] = {id, ih, iw};
    bool any = true;
    for (int q = 0; q < 3; ++q) {
      // outputs o with o*s - p <= i < o*s - p + k
      const std::int64_t num = iv[q] + a.p[q] - a.k[q] + 1;
      lo[q] = num <= 0 ? 0 : (num + a.s[q] - 1) / a.s[q];
      hi[q] = min ((iv[q] + a.p[q]) / a.s[q], a.out[q] - 1);
      if (iv[q] + a.p[q] < 0 || lo[q] > hi[q])
        any = false;
    }
    float g = 0.f;
    if (any) {
      const std::int64_t base = plane * a.out_plane;
      for (std::int64_t od = lo[0]; od <= hi[0]; ++od)
        for (std::int64_t oh = lo[1]; oh <= hi[1]; ++oh)
          for (std::int64_t ow = lo[2]; ow <= hi[2]; ++ow) {
            const std::int64_t o = base + (od * a.out[1] + oh) * a.out[2] + ow;
            if (argmax[o] == j)
              g += ld (dy, o);
          }
    }
    st (dx, idx, beta == 0.f ? g : g + beta * ld (dx, idx));
  }
}

PoolArgs
poolArgs (const PoolShape& s)
{
  if (s.nd < 1 || s.nd > 3)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::maxPool",
               "pooling needs 1 to 3 spatial dims, got " + std::to_string (s.nd));
  PoolArgs a{};
  // right-align the nd used dims into the 3 slots (depth, height, width)
  const int off = 3 - s.nd;
  for (int q = 0; q < 3; ++q) {
    a.in[q] = a.out[q] = a.k[q] = a.s[q] = 1;
    a.p[q] = 0;
  }
  for (int q = 0; q < s.nd; ++q) {
    a.in[off + q] = s.in[q];
    a.out[off + q] = s.out[q];
    a.k[off + q] = s.kernel[q];
    a.s[off + q] = s.stride[q];
    a.p[off + q] = s.pad[q];
    if (s.stride[q] < 1 || s.kernel[q] < 1 || s.pad[q] < 0 || s.in[q] < 1 || s.out[q] < 1)
      DSS_THROW (InvalidInput, "pcl::dss::cuda::maxPool", "bad pooling geometry");
  }
  a.in_plane = a.in[0] * a.in[1] * a.in[2];
  a.out_plane = a.out[0] * a.out[1] * a.out[2];
  if (a.in_plane > std::numeric_limits<std::int32_t>::max ())
    DSS_THROW (InvalidInput, "pcl::dss::cuda::maxPool", "input plane too large for int32 argmax");
  return a;
}

// ------------------------------------------------------------------------------------------------- ROI
// pooling
struct RoiArgs
{
  std::int64_t batch, channels, height, width, rois, ph, pw;
  float scale;
};

// Fast R-CNN's bin geometry (Caffe roi_pooling_layer): rounded roi corners, inclusive size at least 1; bins
// in double precision like the CPU layer so both pick the same cells.
__device__ __forceinline__ bool
roiBin (const RoiArgs& a, const float* roi, std::int64_t ph, std::int64_t pw, std::int64_t* h0, std::int64_t* h1,
        std::int64_t* w0, std::int64_t* w1, std::int64_t* b)
{
  *b = static_cast<std::int64_t> (roi[0]);
  const std::int64_t sw = llroundf (roi[1] * a.scale);
  const std::int64_t sh = llroundf (roi[2] * a.scale);
  const std::int64_t ew = llroundf (roi[3] * a.scale);
  const std::int64_t eh = llroundf (roi[4] * a.scale);
  const std::int64_t rw = max (ew - sw + 1, std::int64_t (1));
  const std::int64_t rh = max (eh - sh + 1, std::int64_t (1));
  const double bh = static_cast<double> (rh) / static_cast<double> (a.ph);
  const double bw = static_cast<double> (rw) / static_cast<double> (a.pw);
  *h0 = static_cast<std::int64_t> (floor (static_cast<double> (ph) * bh)) + sh;
  *w0 = static_cast<std::int64_t> (floor (static_cast<double> (pw) * bw)) + sw;
  *h1 = static_cast<std::int64_t> (ceil (static_cast<double> (ph + 1) * bh)) + sh;
  *w1 = static_cast<std::int64_t> (ceil (static_cast<double> (pw + 1) * bw)) + sw;
  *h0 = min (max (*h0, std::int64_t (0)), a.height);
  *h1 = min (max (*h1, std::int64_t (0)), a.height);
  *w0 = min (max (*w0, std::int64_t (0)), a.width);
  *w1 = min (max (*w1, std::int64_t (0)), a.width);
  return *b >= 0 && *b < a.batch;
}

template <typename T>
__global__ void
kRoiPool (RoiArgs a, std::int64_t total, const T* x, const float* rois, T* y, std::int32_t* argmax)
{
  DSS_GRID_LOOP (idx, total)
  {
    const std::int64_t pw = idx % a.pw;
    const std::int64_t ph = (idx / a.pw) % a.ph;
    const std::int64_t c = (idx / (a.pw * a.ph)) % a.channels;
    const std::int64_t r = idx / (a.pw * a.ph * a.channels);
    std::int64_t h0, h1, w0, w1, b;
    float best = -INFINITY;
    std::int64_t arg = -1;
    if (roiBin (a, rois + r * 5, ph, pw, &h0, &h1, &w0, &w1, &b)) {
      const T* xp = x + (b * a.channels + c) * a.height * a.width;
      for (std::int64_t h = h0; h < h1; ++h)
        for (std::int64_t w = w0; w < w1; ++w) {
          const std::int64_t j = h * a.width + w;
          const float v = ld (xp, j);
          if (v > best) {
            best = v;
            arg = j;
          }
        }
    }
    st (y, idx, arg < 0 ? 0.f : best);
    argmax[idx] = static_cast<std::int32_t> (arg);
  }
}

template <typename T>
__global__ void
kRoiPoolBwd (RoiArgs a, std::int64_t total, const T* dy, const float* rois, const std::int32_t* argmax, float* acc)
{
  DSS_GRID_LOOP (idx, total)
  {
    const std::int32_t j = argmax[idx];
    if (j < 0)
      continue;
    const std::int64_t c = (idx / (a.pw * a.ph)) % a.channels;
    const std::int64_t r = idx / (a.pw * a.ph * a.channels);
    const std::int64_t b = static_cast<std::int64_t> (rois[r * 5]);
    if (b < 0 || b >= a.batch)
      continue;
    atomicAdd (acc + (b * a.channels + c) * a.height * a.width + j, ld (dy, idx));
  }
}

// ------------------------------------------------------------------------------------------------- losses
// per-block partial sums: out[block * 5 + q] = (loss, weight sum, valid count, bad labels, bad weights)
template <typename T>
__global__ void
kSoftmaxLoss (std::int64_t n, std::int64_t c, std::int64_t inner, const T* s, int aux_t, const void* label,
              const void* weight, int ignore, float* prob, float* out)
{
  using Reduce = cub::BlockReduce<float, kThreads>;
  __shared__ typename Reduce::TempStorage tmp;
  const std::int64_t total = n * inner;
  float acc[5] = {0.f, 0.f, 0.f, 0.f, 0.f};
  DSS_GRID_LOOP (idx, total)
  {
    const std::int64_t b = idx / inner, i = idx % inner;
    const std::int64_t base = b * c * inner + i;
    float mx = -INFINITY;
    for (std::int64_t k = 0; k < c; ++k)
      mx = fmaxf (mx, ld (s, base + k * inner));
    float sum = 0.f;
    for (std::int64_t k = 0; k < c; ++k) {
      const float e = expf (ld (s, base + k * inner) - mx);
      prob[base + k * inner] = e;
      sum += e;
    }
    const float inv = 1.f / sum;
    for (std::int64_t k = 0; k < c; ++k)
      prob[base + k * inner] *= inv;
    const float lf = ldAux (aux_t, label, idx, static_cast<float> (ignore));
    const std::int64_t l = static_cast<std::int64_t> (lrintf (lf));
    if (lf == static_cast<float> (ignore))
      continue;
    if (l < 0 || l >= c || lf != static_cast<float> (l)) {
      acc[3] += 1.f;
      continue;
    }
    const float w = ldAux (aux_t, weight, idx, 1.f);
    if (!(w >= 0.f && w <= 3.4e38f)) {
      acc[4] += 1.f;
      continue;
    }
    // log p from the logits (stable): s_l - mx - log(sum)
    acc[0] -= w * (ld (s, base + l * inner) - mx - logf (sum));
    acc[1] += w;
    acc[2] += 1.f;
  }
  for (int q = 0; q < 5; ++q) {
    const float v = Reduce (tmp).Sum (acc[q]);
    if (threadIdx.x == 0)
      out[blockIdx.x * 5 + q] = v;
    __syncthreads ();
  }
}

template <typename T>
__global__ void
kSoftmaxLossBwd (std::int64_t n, std::int64_t c, std::int64_t inner, const float* prob, int aux_t, const void* label,
                 const void* weight, int ignore, float k_scale, T* ds, float beta)
{
  const std::int64_t total = n * c * inner;
  DSS_GRID_LOOP (idx, total)
  {
    const std::int64_t i = idx % inner;
    const std::int64_t k = (idx / inner) % c;
    const std::int64_t b = idx / (inner * c);
    const std::int64_t li = b * inner + i;
    const float lf = ldAux (aux_t, label, li, static_cast<float> (ignore));
    const std::int64_t l = static_cast<std::int64_t> (lrintf (lf));
    float g = 0.f;
    if (lf != static_cast<float> (ignore) && l >= 0 && l < c) {
      const float w = ldAux (aux_t, weight, li, 1.f);
      g = k_scale * w * (prob[idx] - (k == l ? 1.f : 0.f));
    }
    st (ds, idx, beta == 0.f ? g : g + beta * ld (ds, idx));
  }
}

// per-block partial sums: out[block * 4 + q] = (loss, weight sum, nonzero weights, bad weights)
template <typename T>
__global__ void
kSmoothL1 (std::int64_t count, const T* x, int aux_t, const void* target, const void* weight, float sigma, float* out)
{
  using Reduce = cub::BlockReduce<float, kThreads>;
  __shared__ typename Reduce::TempStorage tmp;
  const float s2 = sigma * sigma;
  float acc[4] = {0.f, 0.f, 0.f, 0.f};
  DSS_GRID_LOOP (i, count)
  {
    const float d = ld (x, i) - ldAux (aux_t, target, i, 0.f);
    const float ad = fabsf (d);
    const float w = ldAux (aux_t, weight, i, 1.f);
    if (!(w >= 0.f && w <= 3.4e38f))
      acc[3] += 1.f;
    acc[0] += w * (ad < 1.f / s2 ? 0.5f * s2 * d * d : ad - 0.5f / s2);
    acc[1] += w;
    acc[2] += w != 0.f ? 1.f : 0.f;
  }
  for (int q = 0; q < 4; ++q) {
    const float v = Reduce (tmp).Sum (acc[q]);
    if (threadIdx.x == 0)
      out[blockIdx.x * 4 + q] = v;
    __syncthreads ();
  }
}

template <typename T>
__global__ void
kSmoothL1Bwd (std::int64_t count, const T* x, int aux_t, const void* target, const void* weight, float sigma,
              float k_scale, T* dx, void* dt)
{
  const float s2 = sigma * sigma;
  DSS_GRID_LOOP (i, count)
  {
    const float d = ld (x, i) - ldAux (aux_t, target, i, 0.f);
    const float gd = fabsf (d) < 1.f / s2 ? s2 * d : (d > 0.f ? 1.f : -1.f);
    const float g = k_scale * ldAux (aux_t, weight, i, 1.f) * gd;
    if (dx)
      st (dx, i, g);
    if (dt) {
      if (aux_t == 1)
        st (static_cast<__half*> (dt), i, -g);
      else if (aux_t == 2)
        st (static_cast<__nv_bfloat16*> (dt), i, -g);
      else
        st (static_cast<float*> (dt), i, -g);
    }
  }
}

unsigned
reduceBlocks (std::int64_t n)
{
  return static_cast<unsigned> (
      std::min<std::int64_t> (std::max<std::int64_t> ((n + kThreads - 1) / kThreads, 1), 1024));
}

std::vector<float>
fetch (cudaStream_t stream, const float* d, std::size_t count)
{
  // a copy into pageable memory returns when it is complete; the synchronisation makes that explicit
  std::vector<float> h (count);
  gpu::checkCuda (cudaMemcpyAsync (h.data (), d, count * sizeof (float), cudaMemcpyDeviceToHost, stream),
                  "pcl::dss::cuda::fetch", "copy of the partial sums");
  gpu::checkCuda (cudaStreamSynchronize (stream), "pcl::dss::cuda::fetch", "CUDA error in queued work");
  return h;
}

void
checkCount (std::int64_t n, const char* where)
{
  if (n < 0)
    DSS_THROW (InvalidInput, where, "negative element count");
}

} // namespace

bool
dropoutKeep (std::uint64_t seed, std::int64_t i, float ratio)
{
  return keepHash (seed, i, ratio);
}

void
toChannelsLast (cudaStream_t stream, ElemType t, std::int64_t n, std::int64_t c, std::int64_t inner, std::int64_t c_dst,
                const void* src, void* dst)
{
  if (c_dst < c)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::toChannelsLast", "destination has fewer channels than the source");
  // rows = channels, cols = inner
  launchTranspose (stream, t, n, c, c_dst, inner, c * inner, inner, inner * c_dst, c_dst, src, dst,
                   "pcl::dss::cuda::toChannelsLast");
}

void
fromChannelsLast (cudaStream_t stream, ElemType t, std::int64_t n, std::int64_t c, std::int64_t inner,
                  std::int64_t c_src, const void* src, void* dst)
{
  if (c_src < c)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::fromChannelsLast", "source has fewer channels than the destination");
  // rows = inner, cols = the first c channels
  launchTranspose (stream, t, n, inner, inner, c, inner * c_src, c_src, c * inner, inner, src, dst,
                   "pcl::dss::cuda::fromChannelsLast");
}

void
unfoldTaps (cudaStream_t stream, ElemType t, const FoldShape& s, const void* src, void* dst)
{
  const char* where = "pcl::dss::cuda::unfoldTaps";
  checkFold (s, where);
  const std::int64_t rows = s.n * s.d * s.oh;
  if (rows == 0)
    return;
  if (s.cp > 1024 || rows > std::numeric_limits<int>::max ())
    DSS_THROW (InvalidInput, where, "too many channels or rows for one launch");
  const dim3 block (static_cast<unsigned> (s.cp), static_cast<unsigned> (std::max<std::int64_t> (1, 512 / s.cp)));
  if (elemSize (t) == 2)
    kUnfold<<<static_cast<unsigned> (rows), block, 0, stream>>> (s, static_cast<const unsigned short*> (src),
                                                                 static_cast<unsigned short*> (dst));
  else
    kUnfold<<<static_cast<unsigned> (rows), block, 0, stream>>> (s, static_cast<const unsigned int*> (src),
                                                                 static_cast<unsigned int*> (dst));
  gpu::checkLaunch (where);
}

void
foldTapsBack (cudaStream_t stream, ElemType t, const FoldShape& s, const void* src, void* dst, float beta)
{
  checkFold (s, "pcl::dss::cuda::foldTapsBack");
  const std::int64_t total = s.n * s.c * s.d * s.h * s.w;
  if (total == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kFoldBack<<<gridFor (total), kThreads, 0, stream>>> (s, total, static_cast<const T*> (src), static_cast<T*> (dst),
                                                         beta);
  });
  gpu::checkLaunch ("pcl::dss::cuda::foldTapsBack");
}

void
fill (cudaStream_t stream, ElemType t, void* dst, std::int64_t n, float value)
{
  checkCount (n, "pcl::dss::cuda::fill");
  if (n == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kFill<<<gridFor (n), kThreads, 0, stream>>> (static_cast<T*> (dst), n, value);
  });
  gpu::checkLaunch ("pcl::dss::cuda::fill");
}

void
cast (cudaStream_t stream, ElemType src_t, const void* src, ElemType dst_t, void* dst, std::int64_t n)
{
  checkCount (n, "pcl::dss::cuda::cast");
  if (n == 0)
    return;
  dispatch (src_t, [&] (auto* stag) {
    using S = std::remove_pointer_t<decltype (stag)>;
    dispatch (dst_t, [&] (auto* dtag) {
      using D = std::remove_pointer_t<decltype (dtag)>;
      kCast<<<gridFor (n), kThreads, 0, stream>>> (static_cast<const S*> (src), static_cast<D*> (dst), n);
    });
  });
  gpu::checkLaunch ("pcl::dss::cuda::cast");
}

void
axpby (cudaStream_t stream, ElemType t, std::int64_t n, float alpha, const void* x, float beta, void* y)
{
  checkCount (n, "pcl::dss::cuda::axpby");
  if (n == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kAxpby<<<gridFor (n), kThreads, 0, stream>>> (n, alpha, static_cast<const T*> (x), beta, static_cast<T*> (y));
  });
  gpu::checkLaunch ("pcl::dss::cuda::axpby");
}

void
castAccumulate (cudaStream_t stream, ElemType src_t, const void* src, ElemType dst_t, void* dst, std::int64_t n,
                float beta)
{
  checkCount (n, "pcl::dss::cuda::castAccumulate");
  if (n == 0)
    return;
  dispatch (src_t, [&] (auto* stag) {
    using S = std::remove_pointer_t<decltype (stag)>;
    dispatch (dst_t, [&] (auto* dtag) {
      using D = std::remove_pointer_t<decltype (dtag)>;
      kCastAcc<<<gridFor (n), kThreads, 0, stream>>> (static_cast<const S*> (src), static_cast<D*> (dst), n, beta);
    });
  });
  gpu::checkLaunch ("pcl::dss::cuda::castAccumulate");
}

void
reluForward (cudaStream_t stream, ElemType t, std::int64_t n, const void* x, void* y, float slope)
{
  checkCount (n, "pcl::dss::cuda::reluForward");
  if (n == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kRelu<<<gridFor (n), kThreads, 0, stream>>> (n, static_cast<const T*> (x), static_cast<T*> (y), slope);
  });
  gpu::checkLaunch ("pcl::dss::cuda::reluForward");
}

void
reluBackward (cudaStream_t stream, ElemType t, std::int64_t n, const void* x, const void* dy, void* dx, float beta,
              float slope)
{
  checkCount (n, "pcl::dss::cuda::reluBackward");
  if (n == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kReluBwd<<<gridFor (n), kThreads, 0, stream>>> (n, static_cast<const T*> (x), static_cast<const T*> (dy),
                                                    static_cast<T*> (dx), beta, slope);
  });
  gpu::checkLaunch ("pcl::dss::cuda::reluBackward");
}

void
dropoutForward (cudaStream_t stream, ElemType t, std::int64_t n, float ratio, std::uint64_t seed, const void* x,
                void* y)
{
  checkCount (n, "pcl::dss::cuda::dropoutForward");
  if (!(ratio >= 0.f && ratio < 1.f))
    DSS_THROW (InvalidInput, "pcl::dss::cuda::dropoutForward",
               "ratio must be in [0, 1), got " + std::to_string (ratio));
  if (n == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kDropout<<<gridFor (n), kThreads, 0, stream>>> (n, ratio, seed, static_cast<const T*> (x), static_cast<T*> (y),
                                                    0.f);
  });
  gpu::checkLaunch ("pcl::dss::cuda::dropoutForward");
}

void
dropoutBackward (cudaStream_t stream, ElemType t, std::int64_t n, float ratio, std::uint64_t seed, const void* dy,
                 void* dx, float beta)
{
  checkCount (n, "pcl::dss::cuda::dropoutBackward");
  if (!(ratio >= 0.f && ratio < 1.f))
    DSS_THROW (InvalidInput, "pcl::dss::cuda::dropoutBackward", "ratio must be in [0, 1)");
  if (n == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kDropout<<<gridFor (n), kThreads, 0, stream>>> (n, ratio, seed, static_cast<const T*> (dy), static_cast<T*> (dx),
                                                    beta);
  });
  gpu::checkLaunch ("pcl::dss::cuda::dropoutBackward");
}

void
biasForward (cudaStream_t stream, ElemType t, std::int64_t outer, std::int64_t channels, std::int64_t inner,
             const void* bias, void* y, bool relu)
{
  const std::int64_t total = outer * channels * inner;
  checkCount (total, "pcl::dss::cuda::biasForward");
  if (total == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kBias<<<gridFor (total), kThreads, 0, stream>>> (total, channels, inner, static_cast<const T*> (bias),
                                                     static_cast<T*> (y), relu);
  });
  gpu::checkLaunch ("pcl::dss::cuda::biasForward");
}

void
biasBackward (gpu::Context& ctx, ElemType t, std::int64_t outer, std::int64_t channels, std::int64_t inner,
              const void* dy, float* db, float beta)
{
  cudaStream_t stream = ctx.stream ();
  if (outer < 0 || channels < 0 || inner < 0)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::biasBackward", "negative size");
  if (channels == 0)
    return;
  const std::int64_t per = outer * inner;
  // enough blocks to fill the chip (~4 per SM on 132 SMs), at most one per kThreads elements of a channel
  const int splits = static_cast<int> (std::max<std::int64_t> (
      1, std::min<std::int64_t> ((528 + channels - 1) / channels, (per + kThreads - 1) / kThreads)));
  float* partial = static_cast<float*> (
      ctx.workspace (static_cast<std::size_t> (channels) * splits * sizeof (float), kSlotPartial));
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kBiasPartial<<<dim3 (static_cast<unsigned> (channels), static_cast<unsigned> (splits)), kThreads, 0, stream>>> (
        outer, channels, inner, splits, static_cast<const T*> (dy), partial);
  });
  kBiasFinish<<<gridFor (channels), kThreads, 0, stream>>> (channels, splits, partial, db, beta);
  gpu::checkLaunch ("pcl::dss::cuda::biasBackward");
}

void
maxPoolForward (cudaStream_t stream, ElemType t, const PoolShape& s, const void* x, void* y, std::int32_t* argmax)
{
  const PoolArgs a = poolArgs (s);
  const std::int64_t total = s.planes * a.out_plane;
  if (total == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kMaxPool<<<gridFor (total), kThreads, 0, stream>>> (a, total, static_cast<const T*> (x), static_cast<T*> (y),
                                                        argmax);
  });
  gpu::checkLaunch ("pcl::dss::cuda::maxPoolForward");
}

void
maxPoolBackward (cudaStream_t stream, ElemType t, const PoolShape& s, const void* dy, const std::int32_t* argmax,
                 void* dx, float beta)
{
  const PoolArgs a = poolArgs (s);
  if (!argmax)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::maxPoolBackward", "no argmax (forward ran without it)");
  const std::int64_t total = s.planes * a.in_plane;
  if (total == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kMaxPoolBwd<<<gridFor (total), kThreads, 0, stream>>> (a, total, static_cast<const T*> (dy), argmax,
                                                           static_cast<T*> (dx), beta);
  });
  gpu::checkLaunch ("pcl::dss::cuda::maxPoolBackward");
}

namespace {
RoiArgs
roiArgs (const RoiPoolShape& s)
{
  if (s.batch < 0 || s.channels < 0 || s.height < 1 || s.width < 1 || s.rois < 0 || s.pooled_h < 1 || s.pooled_w < 1
      || !(s.spatial_scale > 0.f))
    DSS_THROW (InvalidInput, "pcl::dss::cuda::roiPool", "bad ROI pooling geometry");
  if (s.height * s.width > std::numeric_limits<std::int32_t>::max ())
    DSS_THROW (InvalidInput, "pcl::dss::cuda::roiPool", "feature map too large for int32 argmax");
  return RoiArgs{s.batch, s.channels, s.height, s.width, s.rois, s.pooled_h, s.pooled_w, s.spatial_scale};
}
} // namespace

void
roiPoolForward (cudaStream_t stream, ElemType t, const RoiPoolShape& s, const void* x, const float* rois, void* y,
                std::int32_t* argmax)
{
  const RoiArgs a = roiArgs (s);
  const std::int64_t total = s.rois * s.channels * s.pooled_h * s.pooled_w;
  if (total == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kRoiPool<<<gridFor (total), kThreads, 0, stream>>> (a, total, static_cast<const T*> (x), rois, static_cast<T*> (y),
                                                        argmax);
  });
  gpu::checkLaunch ("pcl::dss::cuda::roiPoolForward");
}

void
roiPoolBackward (gpu::Context& ctx, ElemType t, const RoiPoolShape& s, const void* dy, const float* rois,
                 const std::int32_t* argmax, void* dx, float beta)
{
  cudaStream_t stream = ctx.stream ();
  const RoiArgs a = roiArgs (s);
  const std::int64_t nin = s.batch * s.channels * s.height * s.width;
  const std::int64_t total = s.rois * s.channels * s.pooled_h * s.pooled_w;
  if (nin == 0)
    return;
  float* acc = static_cast<float*> (ctx.workspace (static_cast<std::size_t> (nin) * sizeof (float), kSlotPartial));
  fill (stream, ElemType::F32, acc, nin, 0.f);
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    if (total > 0)
      kRoiPoolBwd<<<gridFor (total), kThreads, 0, stream>>> (a, total, static_cast<const T*> (dy), rois, argmax, acc);
    kAccumF32<<<gridFor (nin), kThreads, 0, stream>>> (nin, acc, beta, static_cast<T*> (dx));
  });
  gpu::checkLaunch ("pcl::dss::cuda::roiPoolBackward");
}

SoftmaxLossSums
softmaxLossForward (gpu::Context& ctx, ElemType t, std::int64_t n, std::int64_t c, std::int64_t inner,
                    const void* scores, ElemType aux_t, const void* label, const void* weight, int ignore, float* prob)
{
  cudaStream_t stream = ctx.stream ();
  if (n < 0 || c < 1 || inner < 0)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::softmaxLossForward", "bad shape");
  if (!label)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::softmaxLossForward", "no label blob");
  SoftmaxLossSums r;
  const std::int64_t total = n * inner;
  if (total == 0)
    return r;
  const unsigned blocks = reduceBlocks (total);
  float* part = static_cast<float*> (ctx.workspace (blocks * 5 * sizeof (float), kSlotPartial));
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kSoftmaxLoss<<<blocks, kThreads, 0, stream>>> (n, c, inner, static_cast<const T*> (scores),
                                                   static_cast<int> (aux_t), label, weight, ignore, prob, part);
  });
  gpu::checkLaunch ("pcl::dss::cuda::softmaxLossForward");
  const std::vector<float> h = fetch (stream, part, blocks * 5);
  double bad = 0, bad_w = 0;
  for (unsigned b = 0; b < blocks; ++b) {
    r.loss += h[b * 5];
    r.weight += h[b * 5 + 1];
    r.valid += h[b * 5 + 2];
    bad += h[b * 5 + 3];
    bad_w += h[b * 5 + 4];
  }
  if (bad_w > 0)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::softmaxLossForward",
               std::to_string (static_cast<long long> (bad_w)) + " weights are negative or not finite");
  if (bad > 0)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::softmaxLossForward",
               std::to_string (static_cast<long long> (bad)) + " labels are neither " + std::to_string (ignore)
                   + " nor a class index in [0, " + std::to_string (c) + ")");
  return r;
}

void
softmaxLossBackward (cudaStream_t stream, ElemType t, std::int64_t n, std::int64_t c, std::int64_t inner,
                     const float* prob, ElemType aux_t, const void* label, const void* weight, int ignore, float scale,
                     void* dscores, float beta)
{
  const std::int64_t total = n * c * inner;
  if (total <= 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kSoftmaxLossBwd<<<gridFor (total), kThreads, 0, stream>>> (n, c, inner, prob, static_cast<int> (aux_t), label,
                                                               weight, ignore, scale, static_cast<T*> (dscores), beta);
  });
  gpu::checkLaunch ("pcl::dss::cuda::softmaxLossBackward");
}

SmoothL1Sums
smoothL1Forward (gpu::Context& ctx, ElemType t, std::int64_t count, const void* x, ElemType aux_t, const void* target,
                 const void* weight, float sigma)
{
  cudaStream_t stream = ctx.stream ();
  checkCount (count, "pcl::dss::cuda::smoothL1Forward");
  if (!target)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::smoothL1Forward", "no target blob");
  if (!(sigma > 0.f))
    DSS_THROW (InvalidInput, "pcl::dss::cuda::smoothL1Forward", "sigma must be > 0");
  SmoothL1Sums r;
  if (count == 0)
    return r;
  const unsigned blocks = reduceBlocks (count);
  float* part = static_cast<float*> (ctx.workspace (blocks * 4 * sizeof (float), kSlotPartial));
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kSmoothL1<<<blocks, kThreads, 0, stream>>> (count, static_cast<const T*> (x), static_cast<int> (aux_t), target,
                                                weight, sigma, part);
  });
  gpu::checkLaunch ("pcl::dss::cuda::smoothL1Forward");
  const std::vector<float> h = fetch (stream, part, blocks * 4);
  double bad_w = 0;
  for (unsigned b = 0; b < blocks; ++b) {
    r.loss += h[b * 4];
    r.weight += h[b * 4 + 1];
    r.nonzero += h[b * 4 + 2];
    bad_w += h[b * 4 + 3];
  }
  if (bad_w > 0)
    DSS_THROW (InvalidInput, "pcl::dss::cuda::smoothL1Forward",
               std::to_string (static_cast<long long> (bad_w)) + " weights are negative or not finite");
  return r;
}

void
smoothL1Backward (cudaStream_t stream, ElemType t, std::int64_t count, const void* x, ElemType aux_t,
                  const void* target, const void* weight, float sigma, float scale, void* dx, void* dtarget)
{
  checkCount (count, "pcl::dss::cuda::smoothL1Backward");
  if (count == 0)
    return;
  dispatch (t, [&] (auto* tag) {
    using T = std::remove_pointer_t<decltype (tag)>;
    kSmoothL1Bwd<<<gridFor (count), kThreads, 0, stream>>> (count, static_cast<const T*> (x), static_cast<int> (aux_t),
                                                            target, weight, sigma, scale, static_cast<T*> (dx),
                                                            dtarget);
  });
  gpu::checkLaunch ("pcl::dss::cuda::smoothL1Backward");
}

} // namespace cuda
} // namespace dss
} // namespace pcl
