/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * CUDA TSDF: cell grid built on the GPU (atomic cell counts, cub exclusive scan, then either a cub radix sort of the
 * points by (cell, z) for the z-order search, the default for batches of boxes, or a counting-sort scatter, and the
 * summed-area table of the counts), then one thread per voxel, warps aligned to the grids' columns where that idles
 * few lanes (VoxelMap), running the per-voxel code shared with the CPU core (tsdf_kernel.h). Built with -fmad=false
 * so both give the same floats. Every launch, copy, memset and cub call is queued on the stream of the state's
 * gpu::Context; the host waits on that stream only (downloads, destruction, a buffer that grows).
 */
#include "tsdf_launch.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/device.h>
#include <pcl/dss/gpu/memory.h>

#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_scan.cuh>
#include <cuda_fp16.h>
#include <cuda_runtime.h>

#include <algorithm>
#include <string>

namespace pcl {
namespace dss {
namespace detail {

namespace {

const char* const kWhere = "pcl::dss::TSDFCudaContext";

/** Depth of every pixel (camera z of its point, 0 where missing) and, when \a cells is set, the cell of every point
 * with its rank inside the cell (atomicAdd on the cell's counter: a counting sort, the order inside a cell is
 * arbitrary, which the nearest-point search does not see: ties go to the lowest pixel index). */
__global__ void
depthKeyKernel (const float* __restrict__ pts, std::size_t n, TSDFCameraPOD cam, TSDFCellGridPOD cg, bool cells,
                float* __restrict__ depth, int* __restrict__ keys, int* __restrict__ ranks, int* __restrict__ counts)
{
  const std::size_t i = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (i >= n)
    return;
  const float x = pts[3 * i], y = pts[3 * i + 1], z = pts[3 * i + 2];
  const bool ok = isfinite (x) && isfinite (y) && isfinite (z);
  depth[i] = ok ? cam.R[6] * x + cam.R[7] * y + cam.R[8] * z + cam.t[2] : 0.f;
  if (!cells)
    return;
  int key = -1;
  if (ok) {
    const float p[3] = {x, y, z};
    int c[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      const float f = floorf ((p[a] - cg.lo[a]) * cg.inv);
      inside = inside && f >= 0.f && f < static_cast<float> (cg.n[a]);
      c[a] = inside ? static_cast<int> (f) : 0;
    }
    if (inside)
      key = (c[0] * cg.n[1] + c[1]) * cg.n[2] + c[2];
  }
  keys[i] = key;
  if (key >= 0)
    ranks[i] = atomicAdd (counts + key, 1);
}

/** sorted[offsets[key] + rank] = the point (CSR: the points of cell c are sorted[offsets[c] .. offsets[c + 1])). */
__global__ void
scatterKernel (const float* __restrict__ pts, std::size_t n, const int* __restrict__ keys,
               const int* __restrict__ ranks, const int* __restrict__ offsets, TSDFPoint* __restrict__ sorted)
{
  const std::size_t i = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (i >= n)
    return;
  const int key = keys[i];
  if (key < 0)
    return;
  TSDFPoint q;
  q.x = pts[3 * i];
  q.y = pts[3 * i + 1];
  q.z = pts[3 * i + 2];
  q.idx = static_cast<int> (i);
  sorted[offsets[key] + ranks[i]] = q;
}

/** Summed-area table of the cell counts (satIndex layout), pass 1, one thread per entry (coalesced, no memset):
 * entry (x, y, z) = the points of the cells [0, z) of row (x - 1, y - 1), from the CSR offsets (the scan already
 * summed along z); 0 on the planes x, y or z = 0. */
__global__ void
satInitKernel (const int* __restrict__ offsets, TSDFCellGridPOD cg, std::size_t entries, int* __restrict__ sat)
{
  const std::size_t t = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (t >= entries)
    return;
  const int z = static_cast<int> (t % static_cast<std::size_t> (cg.n[2] + 1));
  const std::size_t xy = t / static_cast<std::size_t> (cg.n[2] + 1);
  const int y = static_cast<int> (xy % static_cast<std::size_t> (cg.n[1] + 1));
  const int x = static_cast<int> (xy / static_cast<std::size_t> (cg.n[1] + 1));
  int v = 0;
  if (x > 0 && y > 0 && z > 0) {
    const std::size_t base = (static_cast<std::size_t> (x - 1) * cg.n[1] + (y - 1)) * cg.n[2];
    v = offsets[base + z] - offsets[base];
  }
  sat[t] = v;
}

/** Pass 2 (\a axis 1, one thread per (x, z)) and pass 3 (\a axis 0, one thread per (y, z)): running sums along y or
 * x, z fastest across threads (coalesced), 16 loads in flight per thread (the sum is serial, the loads are not). */
__global__ void
satXYKernel (TSDFCellGridPOD cg, int axis, int* __restrict__ sat)
{
  const int t = blockIdx.x * blockDim.x + threadIdx.x;
  const int other = axis == 1 ? cg.n[0] : cg.n[1];
  if (t >= other * cg.n[2])
    return;
  const int a = t / cg.n[2] + 1, z = t - (a - 1) * cg.n[2] + 1;
  const int len = axis == 1 ? cg.n[1] : cg.n[0];
  const std::size_t stride = axis == 1 ? cg.n[2] + 1 : static_cast<std::size_t> (cg.n[1] + 1) * (cg.n[2] + 1);
  int* p = sat + (axis == 1 ? satIndex (cg, a, 1, z) : satIndex (cg, 1, a, z));
  constexpr int kBatch = 16;
  int run = 0, i = 0;
  for (; i + kBatch <= len; i += kBatch, p += kBatch * stride) {
    int val[kBatch];
#pragma unroll
    for (int u = 0; u < kBatch; ++u)
      val[u] = p[u * stride];
#pragma unroll
    for (int u = 0; u < kBatch; ++u) {
      run += val[u];
      p[u * stride] = run;
    }
  }
  for (; i < len; ++i, p += stride) {
    run += *p;
    *p = run;
  }
}

enum : int
{
  kSearchRows = 0, ///< nearestPoint
  kSearchZ = 1     ///< nearestPointZ on rows sorted by z
};

/** Radix-sort key of a point: its cell in the high 32 bits, its z as an order-preserving unsigned in the low ones
 * (points outside the cell grid last). */
__global__ void
zKeyKernel (const float* __restrict__ pts, std::size_t n, const int* __restrict__ keys,
            unsigned long long* __restrict__ zkeys, int* __restrict__ vals)
{
  const std::size_t i = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (i >= n)
    return;
  const int key = keys[i];
  unsigned long long k = ~0ull;
  if (key >= 0) {
    unsigned u = __float_as_uint (pts[3 * i + 2]);
    u = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
    k = (static_cast<unsigned long long> (key) << 32) | u;
  }
  zkeys[i] = k;
  vals[i] = static_cast<int> (i);
}

/** sorted[r] = the point of rank r in (cell, z, index) order: the CSR layout of scatterKernel, each cell by z. */
__global__ void
gatherZKernel (const float* __restrict__ pts, std::size_t n, const unsigned long long* __restrict__ zkeys,
               const int* __restrict__ vals, TSDFPoint* __restrict__ sorted)
{
  const std::size_t r = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (r >= n || zkeys[r] == ~0ull)
    return;
  const int i = vals[r];
  TSDFPoint q;
  q.x = pts[3 * static_cast<std::size_t> (i)];
  q.y = pts[3 * static_cast<std::size_t> (i) + 1];
  q.z = pts[3 * static_cast<std::size_t> (i) + 2];
  q.idx = i;
  sorted[r] = q;
}

template <typename OutT> struct Store;

template <> struct Store<float>
{
  float* out;
  std::size_t base, stride;
  __device__ void
  operator() (int c, float v) const
  {
    out[base + c * stride] = v;
  }
};

template <> struct Store<__half>
{
  __half* out;
  std::size_t base, stride;
  __device__ void
  operator() (int c, float v) const
  {
    out[base + c * stride] = __float2half_rn (v);
  }
};

/** Which voxel a thread computes. Voxels are numbered grid by grid, k (the third grid axis) fastest, so a column
 * (i, j) of a grid is a run of nz voxels. \a cols_per_warp > 0 aligns warps to columns: a warp takes
 * cols_per_warp whole columns (nz <= 32; the lanes past cols_per_warp x nz idle), or, with \a warps_per_col > 0,
 * one 32-run of one column (nz > 32). The voxels of a column share their rows of cells and their xy distances to
 * them, so its lanes walk the same rows; a warp that straddled two columns walked both row sets one after the other.
 * Returns false for a thread without a voxel. */
struct VoxelMap
{
  int nz;
  int cols_per_warp; ///< 0: voxel = thread index
  int warps_per_col; ///< nz > 32: warps per column
};

__device__ __forceinline__ bool
voxelOfThread (const VoxelMap& map, std::size_t total, std::size_t& t)
{
  t = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (map.cols_per_warp > 0) { // 32-bit arithmetic: the host maps columns only for fewer than 2^31 threads
    const unsigned lane = threadIdx.x & 31u, w = static_cast<unsigned> (t >> 5), nz = map.nz;
    if (map.warps_per_col > 0) {
      const unsigned wpc = map.warps_per_col, col = w / wpc, k = (w - col * wpc) * 32u + lane;
      if (k >= nz)
        return false;
      t = static_cast<std::size_t> (col) * nz + k;
    } else { // the warp's columns are the voxels [w x cpw x nz, (w + 1) x cpw x nz)
      const unsigned run = static_cast<unsigned> (map.cols_per_warp) * nz;
      if (lane >= run)
        return false;
      t = static_cast<std::size_t> (w) * run + lane;
    }
  }
  return t < total;
}

template <typename OutT, int Search, int MinBlocks = 1>
__global__ void __launch_bounds__ (256, MinBlocks)
    tsdfKernel (const TSDFGridPOD* __restrict__ grids, std::size_t total, VoxelMap map, TSDFParamsPOD prm,
                TSDFCameraPOD cam, TSDFCellGridPOD cg, const float* __restrict__ depth, const float* __restrict__ pts,
                const std::uint8_t* __restrict__ rgb, const int* __restrict__ offsets,
                const TSDFPoint* __restrict__ sorted, const int* __restrict__ sat, OutT* __restrict__ out)
{
  std::size_t t;
  if (!voxelOfThread (map, total, t))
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
  } else if (Search == kSearchZ) {
    float d2;
    const int seed = pixel >= 0 && depth[pixel] > 0.f ? pixel : -1;
    const int b = nearestPointZ (v, mu, cg, offsets, sorted, sat, pts, seed, d2);
    if (b >= 0) {
      const float* p = pts + 3 * static_cast<std::size_t> (b);
      found = true;
      q[0] = p[0], q[1] = p[1], q[2] = p[2];
      if (rgb)
        col = rgb + 3 * static_cast<std::size_t> (b);
    }
  } else {
    float d2;
    const int b = nearestPoint (v, mu, cg, offsets, sorted, sat, d2);
    if (b >= 0) {
      const TSDFPoint s = sorted[b];
      found = true;
      q[0] = s.x, q[1] = s.y, q[2] = s.z;
      if (rgb)
        col = rgb + 3 * static_cast<std::size_t> (s.idx);
    }
  }
  Store<OutT> st{out, (g * prm.channels * nx) * ny * nz + r, vpg};
  // the grid is loaded again for the channels instead of being kept across the search: through an opaque copy of
  // the pointer, so that the compiler cannot reuse the first load (fewer register spills at the z-order kernel's
  // 32 registers; bench/NOTES.md)
  const TSDFGridPOD* gp = grids + g;
  asm volatile("" : "+l"(gp));
  writeVoxel (*gp, prm, v, sign, found, q, col, st);
}

constexpr int kBlock = 256;

/** The voxel kernel of the search asked for, on \a stream. Z order: 8 blocks of 256 per SM (32 registers: the search
 * no longer waits on loads as it did at 4 blocks; near issue-bound there). Row-wise: the compiler's register count
 * (48), which suits the scene grid better than 32 (bench/NOTES.md). */
template <typename OutT>
void
launchVoxels (cudaStream_t stream, unsigned nb, bool zsearch, const TSDFGridPOD* g, std::size_t total,
              const VoxelMap& map, const TSDFParamsPOD& prm, const TSDFCameraPOD& cam, const TSDFCellGridPOD& cells,
              const float* dep, const float* pts, const std::uint8_t* rgb, const int* off, const TSDFPoint* srt,
              const int* sat, OutT* out)
{
  if (zsearch)
    tsdfKernel<OutT, kSearchZ, 8>
        <<<nb, kBlock, 0, stream>>> (g, total, map, prm, cam, cells, dep, pts, rgb, off, srt, sat, out);
  else
    tsdfKernel<OutT, kSearchRows>
        <<<nb, kBlock, 0, stream>>> (g, total, map, prm, cam, cells, dep, pts, rgb, off, srt, sat, out);
}

unsigned
blocksFor (std::size_t n)
{
  return static_cast<unsigned> ((n + kBlock - 1) / kBlock);
}

} // namespace

struct TSDFCudaState
{
  cudaStream_t stream = nullptr;
  std::size_t npix = 0;
  bool has_rgb = false;
  gpu::DeviceBuffer points, rgb, depth, keys, ranks, counts, sorted, offsets, sat, grids, temp, out, zk0, zk1, zv0, zv1;
  std::size_t out_bytes = 0;

  /** At least \a bytes in \a b. A buffer that grows drops its old allocation, which work queued earlier on the
   * stream may still read: the stream is waited for first (only then; a kept size costs nothing). */
  void
  grow (gpu::DeviceBuffer& b, std::size_t bytes, const char* what)
  {
    if (b.data () && bytes <= b.bytes ())
      return;
    if (b.data ())
      gpu::checkCuda (cudaStreamSynchronize (stream), kWhere, "CUDA error in queued work");
    b.reserve (bytes, what);
  }
};

TSDFCudaState*
tsdfCudaCreate (CUstream_st* stream)
{
  TSDFCudaState* s = new TSDFCudaState;
  s->stream = stream;
  return s;
}

void
tsdfCudaDestroy (TSDFCudaState* s) noexcept
{
  if (!s)
    return;
  // the buffers may still be in use by queued work: wait for this stream only (not the whole device)
  if (cudaStreamSynchronize (s->stream) != cudaSuccess)
    (void)cudaGetLastError ();
  delete s;
}

void
tsdfCudaUpload (TSDFCudaState* s, const float* points, const std::uint8_t* rgb, std::size_t npix)
{
  s->npix = npix;
  s->grow (s->points, npix * 3 * sizeof (float), "the points");
  gpu::checkCuda (
      cudaMemcpyAsync (s->points.data (), points, npix * 3 * sizeof (float), cudaMemcpyHostToDevice, s->stream), kWhere,
      "upload points");
  s->has_rgb = rgb != nullptr;
  if (rgb) {
    s->grow (s->rgb, npix * 3, "the colours");
    gpu::checkCuda (cudaMemcpyAsync (s->rgb.data (), rgb, npix * 3, cudaMemcpyHostToDevice, s->stream), kWhere,
                    "upload colour");
  }
}

void
tsdfCudaRun (TSDFCudaState* s, const TSDFCameraPOD& cam, const TSDFCellGridPOD& cells, std::size_t num_cells,
             const TSDFGridPOD* grids, std::size_t num_grids, const TSDFParamsPOD& prm, bool half)
{
  const std::size_t n = s->npix;
  if (n == 0)
    DSS_THROW (InvalidInput, "pcl::dss::TSDFCudaContext::run", "no frame uploaded");
  if (num_cells + 1 > static_cast<std::size_t> (0x7fffffff))
    DSS_THROW (InvalidInput, "pcl::dss::TSDFCudaContext::run", "too many cells");
  cudaStream_t st = s->stream;
  // the projective encoding reads the voxel's own pixel only: no cell grid
  const bool need_cells = prm.encoding != kEncProjectiveDirectional;
  // TSDFOptions::cuda_search, resolved by makeTSDFPlan: rows sorted by z for nearestPointZ
  const bool zsearch = need_cells && prm.zorder;
  s->grow (s->depth, n * sizeof (float), "the depth image");
  s->grow (s->keys, n * sizeof (int), "the point cells");
  s->grow (s->ranks, n * sizeof (int), "the point ranks");
  s->grow (s->sorted, n * sizeof (TSDFPoint), "the sorted points");
  s->grow (s->counts, (num_cells + 1) * sizeof (int), "the cell counts");
  s->grow (s->offsets, (num_cells + 1) * sizeof (int), "the cell offsets");
  s->grow (s->grids, num_grids * sizeof (TSDFGridPOD), "the grids");
  gpu::checkCuda (
      cudaMemcpyAsync (s->grids.data (), grids, num_grids * sizeof (TSDFGridPOD), cudaMemcpyHostToDevice, st), kWhere,
      "upload grids");
  if (need_cells)
    gpu::checkCuda (cudaMemsetAsync (s->counts.data (), 0, (num_cells + 1) * sizeof (int), st), kWhere,
                    "clear cell counts");
  depthKeyKernel<<<blocksFor (n), kBlock, 0, st>>> (s->points.as<float> (), n, cam, cells, need_cells,
                                                    s->depth.as<float> (), s->keys.as<int> (), s->ranks.as<int> (),
                                                    s->counts.as<int> ());
  gpu::checkLaunch ("pcl::dss::TSDFCudaContext: depthKeyKernel");
  if (need_cells) {
    std::size_t temp_bytes = 0;
    const int items = static_cast<int> (num_cells + 1);
    gpu::checkCuda (
        cub::DeviceScan::ExclusiveSum (nullptr, temp_bytes, s->counts.as<int> (), s->offsets.as<int> (), items, st),
        kWhere, "cub scan (size query)");
    std::size_t sort_bytes = 0;
    if (zsearch) {
      s->grow (s->zk0, n * 8, "the sort keys");
      s->grow (s->zk1, n * 8, "the sort keys");
      s->grow (s->zv0, n * 4, "the sort values");
      s->grow (s->zv1, n * 4, "the sort values");
      gpu::checkCuda (cub::DeviceRadixSort::SortPairs (nullptr, sort_bytes, s->zk0.as<unsigned long long> (),
                                                       s->zk1.as<unsigned long long> (), s->zv0.as<int> (),
                                                       s->zv1.as<int> (), static_cast<int> (n), 0, 64, st),
                      kWhere, "cub radix sort (size query)");
    }
    // one scratch buffer for the scan and the sort, sized for both before either is queued
    s->grow (s->temp, std::max (temp_bytes, sort_bytes), "the scan and sort scratch");
    gpu::checkCuda (cub::DeviceScan::ExclusiveSum (s->temp.data (), temp_bytes, s->counts.as<int> (),
                                                   s->offsets.as<int> (), items, st),
                    kWhere, "cub scan");
    if (zsearch) { // rows sorted by z: one radix sort of (cell, z) keys
      zKeyKernel<<<blocksFor (n), kBlock, 0, st>>> (s->points.as<float> (), n, s->keys.as<int> (),
                                                    s->zk0.as<unsigned long long> (), s->zv0.as<int> ());
      gpu::checkLaunch ("pcl::dss::TSDFCudaContext: zKeyKernel");
      gpu::checkCuda (cub::DeviceRadixSort::SortPairs (s->temp.data (), sort_bytes, s->zk0.as<unsigned long long> (),
                                                       s->zk1.as<unsigned long long> (), s->zv0.as<int> (),
                                                       s->zv1.as<int> (), static_cast<int> (n), 0, 64, st),
                      kWhere, "cub radix sort");
      gatherZKernel<<<blocksFor (n), kBlock, 0, st>>> (s->points.as<float> (), n, s->zk1.as<unsigned long long> (),
                                                       s->zv1.as<int> (), s->sorted.as<TSDFPoint> ());
      gpu::checkLaunch ("pcl::dss::TSDFCudaContext: gatherZKernel");
    } else {
      scatterKernel<<<blocksFor (n), kBlock, 0, st>>> (s->points.as<float> (), n, s->keys.as<int> (),
                                                       s->ranks.as<int> (), s->offsets.as<int> (),
                                                       s->sorted.as<TSDFPoint> ());
      gpu::checkLaunch ("pcl::dss::TSDFCudaContext: scatterKernel");
    }
    // summed-area table of the counts: voxels whose whole search box is empty skip the search
    const std::size_t sat_n = static_cast<std::size_t> (cells.n[0] + 1) * (cells.n[1] + 1) * (cells.n[2] + 1);
    s->grow (s->sat, sat_n * sizeof (int), "the cell count table");
    satInitKernel<<<blocksFor (sat_n), kBlock, 0, st>>> (s->offsets.as<int> (), cells, sat_n, s->sat.as<int> ());
    gpu::checkLaunch ("pcl::dss::TSDFCudaContext: satInitKernel");
    satXYKernel<<<blocksFor (static_cast<std::size_t> (cells.n[0]) * cells.n[2]), kBlock, 0, st>>> (cells, 1,
                                                                                                    s->sat.as<int> ());
    gpu::checkLaunch ("pcl::dss::TSDFCudaContext: satXYKernel(y)");
    satXYKernel<<<blocksFor (static_cast<std::size_t> (cells.n[1]) * cells.n[2]), kBlock, 0, st>>> (cells, 0,
                                                                                                    s->sat.as<int> ());
    gpu::checkLaunch ("pcl::dss::TSDFCudaContext: satXYKernel(x)");
  }

  const std::size_t vpg = static_cast<std::size_t> (prm.dims[0]) * prm.dims[1] * prm.dims[2];
  const std::size_t total = num_grids * vpg;
  const std::size_t values = total * prm.channels;
  s->out_bytes = values * (half ? 2 : 4);
  s->grow (s->out, s->out_bytes, "the TSDF result");
  const std::uint8_t* rgb = prm.encoding == kEncDirectionalRGB && s->has_rgb ? s->rgb.as<std::uint8_t> () : nullptr;
  // warps aligned to the grids' columns where that idles at most 1 lane in 8 (30^3 boxes: 30 of 32 lanes; the
  // 208 x 208 x 100 scene grid would idle 28 of 128 and keeps one voxel per thread)
  VoxelMap map{prm.dims[2], 0, 0};
  std::size_t threads = total;
  {
    const std::size_t nz = static_cast<std::size_t> (prm.dims[2]), cols = total / nz;
    const std::size_t cpw = nz <= 32 ? 32 / nz : 1, wpc = nz <= 32 ? 1 : (nz + 31) / 32;
    const std::size_t warps = nz <= 32 ? (cols + cpw - 1) / cpw : cols * wpc;
    if ((warps * 32 - total) * 8 <= warps * 32 && warps * 32 < (std::size_t{1} << 31)) {
      map.cols_per_warp = static_cast<int> (cpw);
      map.warps_per_col = nz <= 32 ? 0 : static_cast<int> (wpc);
      threads = warps * 32;
    }
  }
  const unsigned nb = blocksFor (threads);
  const TSDFGridPOD* g = s->grids.as<TSDFGridPOD> ();
  const float* dep = s->depth.as<float> ();
  const float* pts = s->points.as<float> ();
  const int* off = s->offsets.as<int> ();
  const TSDFPoint* srt = s->sorted.as<TSDFPoint> ();
  const int* sat = s->sat.as<int> ();
  if (half)
    launchVoxels (st, nb, zsearch, g, total, map, prm, cam, cells, dep, pts, rgb, off, srt, sat, s->out.as<__half> ());
  else
    launchVoxels (st, nb, zsearch, g, total, map, prm, cam, cells, dep, pts, rgb, off, srt, sat, s->out.as<float> ());
  gpu::checkLaunch ("pcl::dss::TSDFCudaContext: tsdfKernel");
}

const void*
tsdfCudaResult (const TSDFCudaState* s, std::size_t& bytes)
{
  bytes = s->out_bytes;
  return s->out.data ();
}

void
tsdfCudaDownload (TSDFCudaState* s, void* host, std::size_t bytes)
{
  if (bytes != s->out_bytes)
    DSS_THROW (InvalidInput, "pcl::dss::TSDFCudaContext::download", "result size mismatch");
  gpu::checkCuda (cudaMemcpyAsync (host, s->out.data (), bytes, cudaMemcpyDeviceToHost, s->stream), kWhere, "download");
}

} // namespace detail
} // namespace dss
} // namespace pcl
