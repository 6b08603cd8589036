/*
 * pcl_dss: element-wise kernels of the CUDA backend: fill, casts, axpby, ReLU, dropout (counter-based hash), bias
 * forward and its reduction backward.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/kernels/common.cuh"

#include <cub/block/block_reduce.cuh>

namespace pcl {
namespace dss {
namespace cuda {

using namespace kernels;

namespace {

// -------------------------------------------------------------------------------------------------
// element-wise
template <typename T>
__global__ void
kFill (T* d, std::int64_t n, float v)
{
  DSS_GRID_LOOP (i, n) st (d, i, v);
}

template <typename T>
__global__ void
kAxpby (std::int64_t n, float a, const T* x, float b, T* y)
{
  DSS_GRID_LOOP (i, n) st (y, i, b == 0.f ? a * ld (x, i) : a * ld (x, i) + b * ld (y, i));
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

} // namespace

bool
dropoutKeep (std::uint64_t seed, std::int64_t i, float ratio)
{
  return keepHash (seed, i, ratio);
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

namespace {

/** dst = cast(src) + beta * dst over n elements of any two element types (beta 0: dst is not read), the errors
 * naming \a where: cast and castAccumulate. */
void
castInto (cudaStream_t stream, ElemType src_t, const void* src, ElemType dst_t, void* dst, std::int64_t n, float beta,
          const char* where)
{
  checkCount (n, where);
  if (n == 0)
    return;
  dispatch (src_t, [&] (auto* stag) {
    using S = std::remove_pointer_t<decltype (stag)>;
    dispatch (dst_t, [&] (auto* dtag) {
      using D = std::remove_pointer_t<decltype (dtag)>;
      kCastAcc<<<gridFor (n), kThreads, 0, stream>>> (static_cast<const S*> (src), static_cast<D*> (dst), n, beta);
    });
  });
  gpu::checkLaunch (where);
}

} // namespace

void
cast (cudaStream_t stream, ElemType src_t, const void* src, ElemType dst_t, void* dst, std::int64_t n)
{
  castInto (stream, src_t, src, dst_t, dst, n, 0.f, "pcl::dss::cuda::cast");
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
  castInto (stream, src_t, src, dst_t, dst, n, beta, "pcl::dss::cuda::castAccumulate");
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

} // namespace cuda
} // namespace dss
} // namespace pcl
