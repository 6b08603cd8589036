/*
 * pcl_dss: max pooling over 2 or 3 spatial dims on the GPU (argmax kept for the backward gather).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/kernels/common.cuh"

namespace pcl {
namespace dss {
namespace cuda {

using namespace kernels;

namespace {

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

} // namespace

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

} // namespace cuda
} // namespace dss
} // namespace pcl
