/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * CUDA TSDF: cell grid built on the GPU (cub radix sort of the points by cell), then one thread per voxel running
 * the per-voxel code shared with the CPU core (tsdf_kernel.h). Built with -fmad=false so both give the same floats.
 */
#include "tsdf_launch.h"

#include <pcl/dss/common/error.h>

#include <cub/device/device_radix_sort.cuh>
#include <cuda_fp16.h>
#include <cuda_runtime.h>

#include <string>

namespace pcl {
namespace dss {
namespace detail {

namespace {

void
check (cudaError_t e, const char* what)
{
  if (e != cudaSuccess)
    throw Exception (std::string ("[pcl::dss::TSDFCudaContext] ") + what + ": " + cudaGetErrorString (e));
}

void
checkLaunch (const char* what)
{
  check (cudaGetLastError (), what);
}

/** A growable device buffer. */
struct DevBuf
{
  void* ptr = nullptr;
  std::size_t bytes = 0;
  void
  reserve (std::size_t b, const char* what)
  {
    if (b <= bytes)
      return;
    if (ptr)
      cudaFree (ptr);
    ptr = nullptr;
    bytes = 0;
    check (cudaMalloc (&ptr, b), what);
    bytes = b;
  }
  ~DevBuf ()
  {
    if (ptr)
      cudaFree (ptr);
  }
  template <typename T>
  T*
  as () const
  {
    return static_cast<T*> (ptr);
  }
};

__global__ void
depthKeyKernel (const float* __restrict__ pts, std::size_t n, TSDFCameraPOD cam, TSDFCellGridPOD cg,
                unsigned invalid, float* __restrict__ depth, unsigned* __restrict__ keys, int* __restrict__ vals)
{
  const std::size_t i = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (i >= n)
    return;
  const float x = pts[3 * i], y = pts[3 * i + 1], z = pts[3 * i + 2];
  const bool ok = isfinite (x) && isfinite (y) && isfinite (z);
  depth[i] = ok ? cam.R[6] * x + cam.R[7] * y + cam.R[8] * z + cam.t[2] : 0.f;
  unsigned key = invalid;
  if (ok) {
    const float p[3] = {x, y, z};
    int c[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      const float f = floorf ((p[a] - cg.lo[a]) / cg.cell);
      inside = inside && f >= 0.f && f < static_cast<float> (cg.n[a]);
      c[a] = inside ? static_cast<int> (f) : 0;
    }
    if (inside)
      key = (static_cast<unsigned> (c[0]) * cg.n[1] + c[1]) * cg.n[2] + c[2];
  }
  keys[i] = key;
  vals[i] = static_cast<int> (i);
}

__global__ void
gatherKernel (const int* __restrict__ vals, const float* __restrict__ pts, std::size_t n,
              TSDFPoint* __restrict__ sorted)
{
  const std::size_t i = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (i >= n)
    return;
  const int src = vals[i];
  TSDFPoint q;
  q.x = pts[3 * static_cast<std::size_t> (src)];
  q.y = pts[3 * static_cast<std::size_t> (src) + 1];
  q.z = pts[3 * static_cast<std::size_t> (src) + 2];
  q.idx = src;
  sorted[i] = q;
}

/** offsets[c] = first sorted position whose key is >= c (CSR row pointers; c in [0, num_cells]). */
__global__ void
offsetsKernel (const unsigned* __restrict__ keys, std::size_t n, std::size_t num_cells, int* __restrict__ offsets)
{
  const std::size_t c = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (c > num_cells)
    return;
  std::size_t lo = 0, hi = n;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (keys[mid] < c)
      lo = mid + 1;
    else
      hi = mid;
  }
  offsets[c] = static_cast<int> (lo);
}

template <typename OutT>
struct Store;

template <>
struct Store<float>
{
  float* out;
  std::size_t base, stride;
  __device__ void
  operator() (int c, float v) const
  {
    out[base + c * stride] = v;
  }
};

template <>
struct Store<__half>
{
  __half* out;
  std::size_t base, stride;
  __device__ void
  operator() (int c, float v) const
  {
    out[base + c * stride] = __float2half_rn (v);
  }
};

template <typename OutT>
__global__ void __launch_bounds__ (256)
tsdfKernel (const TSDFGridPOD* __restrict__ grids, std::size_t total, TSDFParamsPOD prm, TSDFCameraPOD cam,
            TSDFCellGridPOD cg, const float* __restrict__ depth, const float* __restrict__ pts,
            const std::uint8_t* __restrict__ rgb, const int* __restrict__ offsets,
            const TSDFPoint* __restrict__ sorted, OutT* __restrict__ out)
{
  const std::size_t t = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (t >= total)
    return;
  const std::size_t nz = prm.dims[2], ny = prm.dims[1], nx = prm.dims[0];
  const std::size_t vpg = nx * ny * nz;
  const std::size_t g = t / vpg;
  const std::size_t r = t - g * vpg;
  const int k = static_cast<int> (r % nz);
  const int j = static_cast<int> ((r / nz) % ny);
  const int i = static_cast<int> (r / (nz * ny));
  const TSDFGridPOD gr = grids[g];
  const float mu = prm.truncation * maxVoxel (gr);
  float v[3];
  voxelCenter (gr, i, j, k, v);
  int pixel;
  const float sign = voxelSign (v, cam, depth, pixel);
  bool found = false;
  float q[3] = {0.f, 0.f, 0.f};
  const std::uint8_t* col = nullptr;
  if (prm.encoding == kEncProjectiveDirectional) {
    if (pixel >= 0 && depth[pixel] > 0.f) {
      const float* p = pts + 3 * static_cast<std::size_t> (pixel);
      if (dist2 (p[0] - v[0], p[1] - v[1], p[2] - v[2]) <= __fmul_rn (mu, mu)) {
        found = true;
        q[0] = p[0], q[1] = p[1], q[2] = p[2];
      }
    }
  }
  else {
    float d2;
    const int b = nearestPoint (v, mu, cg, offsets, sorted, d2);
    if (b >= 0) {
      const TSDFPoint s = sorted[b];
      found = true;
      q[0] = s.x, q[1] = s.y, q[2] = s.z;
      if (rgb)
        col = rgb + 3 * static_cast<std::size_t> (s.idx);
    }
  }
  Store<OutT> st{out, (g * prm.channels * nx) * ny * nz + r, vpg};
  writeVoxel (gr, prm, v, sign, found, q, col, st);
}

constexpr int kBlock = 256;

unsigned
blocksFor (std::size_t n)
{
  return static_cast<unsigned> ((n + kBlock - 1) / kBlock);
}

} // namespace

struct TSDFCudaState
{
  std::size_t npix = 0;
  bool has_rgb = false;
  DevBuf points, rgb, depth, keys_in, keys_out, vals_in, vals_out, sorted, offsets, grids, temp, out;
  std::size_t out_bytes = 0;
};

bool
tsdfCudaDeviceAvailable ()
{
  int n = 0;
  if (cudaGetDeviceCount (&n) != cudaSuccess) {
    (void)cudaGetLastError ();
    return false;
  }
  return n > 0;
}

TSDFCudaState*
tsdfCudaCreate ()
{
  if (!tsdfCudaDeviceAvailable ())
    throw Exception ("[pcl::dss::TSDFCudaContext] no CUDA device available");
  return new TSDFCudaState;
}

void
tsdfCudaDestroy (TSDFCudaState* s)
{
  if (s) {
    cudaDeviceSynchronize ();
    delete s;
  }
}

void
tsdfCudaUpload (TSDFCudaState* s, const float* points, const std::uint8_t* rgb, std::size_t npix)
{
  s->npix = npix;
  s->points.reserve (npix * 3 * sizeof (float), "cudaMalloc(points)");
  check (cudaMemcpy (s->points.ptr, points, npix * 3 * sizeof (float), cudaMemcpyHostToDevice), "upload points");
  s->has_rgb = rgb != nullptr;
  if (rgb) {
    s->rgb.reserve (npix * 3, "cudaMalloc(rgb)");
    check (cudaMemcpy (s->rgb.ptr, rgb, npix * 3, cudaMemcpyHostToDevice), "upload colour");
  }
}

void
tsdfCudaRun (TSDFCudaState* s, const TSDFCameraPOD& cam, const TSDFCellGridPOD& cells, std::size_t num_cells,
             const TSDFGridPOD* grids, std::size_t num_grids, const TSDFParamsPOD& prm, bool half)
{
  const std::size_t n = s->npix;
  if (n == 0)
    throw Exception ("[pcl::dss::TSDFCudaContext::run] no frame uploaded");
  const unsigned invalid = static_cast<unsigned> (num_cells);
  s->depth.reserve (n * sizeof (float), "cudaMalloc(depth)");
  s->keys_in.reserve (n * sizeof (unsigned), "cudaMalloc(keys)");
  s->keys_out.reserve (n * sizeof (unsigned), "cudaMalloc(keys)");
  s->vals_in.reserve (n * sizeof (int), "cudaMalloc(values)");
  s->vals_out.reserve (n * sizeof (int), "cudaMalloc(values)");
  s->sorted.reserve (n * sizeof (TSDFPoint), "cudaMalloc(sorted points)");
  s->offsets.reserve ((num_cells + 1) * sizeof (int), "cudaMalloc(cell offsets)");
  s->grids.reserve (num_grids * sizeof (TSDFGridPOD), "cudaMalloc(grids)");
  check (cudaMemcpyAsync (s->grids.ptr, grids, num_grids * sizeof (TSDFGridPOD), cudaMemcpyHostToDevice, 0),
         "upload grids");

  depthKeyKernel<<<blocksFor (n), kBlock>>> (s->points.as<float> (), n, cam, cells, invalid, s->depth.as<float> (),
                                             s->keys_in.as<unsigned> (), s->vals_in.as<int> ());
  checkLaunch ("depthKeyKernel");
  int bits = 1;
  while (bits < 32 && (static_cast<unsigned long long> (1) << bits) <= invalid)
    ++bits;
  std::size_t temp_bytes = 0;
  check (cub::DeviceRadixSort::SortPairs (nullptr, temp_bytes, s->keys_in.as<unsigned> (),
                                          s->keys_out.as<unsigned> (), s->vals_in.as<int> (),
                                          s->vals_out.as<int> (), static_cast<int> (n), 0, bits, 0),
         "cub sort (size query)");
  s->temp.reserve (temp_bytes, "cudaMalloc(sort temp)");
  check (cub::DeviceRadixSort::SortPairs (s->temp.ptr, temp_bytes, s->keys_in.as<unsigned> (),
                                          s->keys_out.as<unsigned> (), s->vals_in.as<int> (),
                                          s->vals_out.as<int> (), static_cast<int> (n), 0, bits, 0),
         "cub sort");
  gatherKernel<<<blocksFor (n), kBlock>>> (s->vals_out.as<int> (), s->points.as<float> (), n,
                                           s->sorted.as<TSDFPoint> ());
  checkLaunch ("gatherKernel");
  offsetsKernel<<<blocksFor (num_cells + 1), kBlock>>> (s->keys_out.as<unsigned> (), n, num_cells,
                                                        s->offsets.as<int> ());
  checkLaunch ("offsetsKernel");

  const std::size_t vpg = static_cast<std::size_t> (prm.dims[0]) * prm.dims[1] * prm.dims[2];
  const std::size_t total = num_grids * vpg;
  const std::size_t values = total * prm.channels;
  s->out_bytes = values * (half ? 2 : 4);
  s->out.reserve (s->out_bytes, "cudaMalloc(output)");
  const std::uint8_t* rgb =
      prm.encoding == kEncDirectionalRGB && s->has_rgb ? s->rgb.as<std::uint8_t> () : nullptr;
  if (half)
    tsdfKernel<__half><<<blocksFor (total), kBlock>>> (
        s->grids.as<TSDFGridPOD> (), total, prm, cam, cells, s->depth.as<float> (), s->points.as<float> (), rgb,
        s->offsets.as<int> (), s->sorted.as<TSDFPoint> (), s->out.as<__half> ());
  else
    tsdfKernel<float><<<blocksFor (total), kBlock>>> (
        s->grids.as<TSDFGridPOD> (), total, prm, cam, cells, s->depth.as<float> (), s->points.as<float> (), rgb,
        s->offsets.as<int> (), s->sorted.as<TSDFPoint> (), s->out.as<float> ());
  checkLaunch ("tsdfKernel");
}

void
tsdfCudaSynchronize (TSDFCudaState*)
{
  check (cudaDeviceSynchronize (), "synchronize");
}

void
tsdfCudaDownload (TSDFCudaState* s, void* host, std::size_t bytes)
{
  if (bytes != s->out_bytes)
    throw Exception ("[pcl::dss::TSDFCudaContext::download] result size mismatch");
  check (cudaMemcpy (host, s->out.ptr, bytes, cudaMemcpyDeviceToHost), "download");
}

} // namespace detail
} // namespace dss
} // namespace pcl
