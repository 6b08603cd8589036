/*
 * pcl_dss: layout kernels of the CUDA backend: batched tiled transposes (channels first <-> channels last with
 * channel padding) and the tap folding of convolutions with few input channels (FoldShape).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/kernels/common.cuh"

namespace pcl {
namespace dss {
namespace cuda {

using namespace kernels;

namespace {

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

} // namespace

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

} // namespace cuda
} // namespace dss
} // namespace pcl
