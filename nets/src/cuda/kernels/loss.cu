/*
 * pcl_dss: the losses on the GPU: softmax log loss and smooth L1, block sums reduced on the host.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/kernels/common.cuh"

#include <cub/block/block_reduce.cuh>

#include <cmath>

namespace pcl {
namespace dss {
namespace cuda {

using namespace kernels;

namespace {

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

} // namespace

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
