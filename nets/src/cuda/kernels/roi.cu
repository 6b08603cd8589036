/*
 * pcl_dss: ROI max pooling (Fast R-CNN) on the GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/kernels/common.cuh"

namespace pcl {
namespace dss {
namespace cuda {

using namespace kernels;

namespace {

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

} // namespace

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

} // namespace cuda
} // namespace dss
} // namespace pcl
