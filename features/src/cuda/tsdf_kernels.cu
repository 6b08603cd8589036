/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * CUDA TSDF: cell grid built on the GPU (counting sort: atomic cell counts, cub exclusive scan, scatter), then one
 * thread per voxel running the per-voxel code shared with the CPU core (tsdf_kernel.h). Built with -fmad=false so
 * both give the same floats.
 */
#include "tsdf_launch.h"

#include <pcl/dss/common/error.h>

#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_scan.cuh>
#include <cuda_fp16.h>
#include <cuda_runtime.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <cstring>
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

/** Summed-area table of the cell counts (satIndex layout, zero planes at x, y or z = 0 from a memset), pass 1: the
 * running sum along z of one (x, y) row of counts. */
__global__ void
satZKernel (const int* __restrict__ counts, TSDFCellGridPOD cg, int* __restrict__ sat)
{
  const int t = blockIdx.x * blockDim.x + threadIdx.x;
  if (t >= cg.n[0] * cg.n[1])
    return;
  const int x = t / cg.n[1], y = t - x * cg.n[1];
  const int* c = counts + static_cast<std::size_t> (t) * cg.n[2];
  int* o = sat + satIndex (cg, x + 1, y + 1, 1);
  int run = 0;
  for (int z = 0; z < cg.n[2]; ++z) {
    run += c[z];
    o[z] = run;
  }
}

/** Pass 2 (\a axis 1, one thread per (x, z)) and pass 3 (\a axis 0, one thread per (y, z)): running sums along y or
 * x, z fastest across threads (coalesced). */
__global__ void
satXYKernel (TSDFCellGridPOD cg, int axis, int* __restrict__ sat)
{
  const int t = blockIdx.x * blockDim.x + threadIdx.x;
  const int other = axis == 1 ? cg.n[0] : cg.n[1];
  if (t >= other * cg.n[2])
    return;
  const int a = t / cg.n[2] + 1, z = t - (a - 1) * cg.n[2] + 1;
  const int len = axis == 1 ? cg.n[1] : cg.n[0];
  const int stride = axis == 1 ? cg.n[2] + 1 : (cg.n[1] + 1) * (cg.n[2] + 1);
  int* p = sat + (axis == 1 ? satIndex (cg, a, 1, z) : satIndex (cg, 1, a, z));
  int run = 0;
  for (int i = 0; i < len; ++i, p += stride) {
    run += *p;
    *p = run;
  }
}

enum : int
{
  kSearchRows = 0,    ///< nearestPoint (v3)
  kSearchBatched = 1, ///< nearestPointBatched
  kSearchZ = 2        ///< nearestPointZ on rows sorted by z (v6)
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

template <typename OutT, int Search, int MinBlocks = 1>
__global__ void __launch_bounds__ (256, MinBlocks)
tsdfKernel (const TSDFGridPOD* __restrict__ grids, std::size_t total, TSDFParamsPOD prm, TSDFCameraPOD cam,
            TSDFCellGridPOD cg, const float* __restrict__ depth, const float* __restrict__ pts,
            const std::uint8_t* __restrict__ rgb, const int* __restrict__ offsets,
            const TSDFPoint* __restrict__ sorted, const int* __restrict__ sat, OutT* __restrict__ out)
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
  else if (Search == kSearchZ) {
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
  }
  else {
    float d2;
    const int b = Search == kSearchBatched ? nearestPointBatched (v, mu, cg, offsets, sorted, sat, d2)
                                           : nearestPoint (v, mu, cg, offsets, sorted, sat, d2);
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


/** One warp per tile of tx x ty x tz voxels of one grid (v5, the default search): every lane takes one voxel and
 * its search box, as nearestPoint; the warp walks the columns of the union of its lanes' boxes in rings around the
 * union's centre, and loads the points of a column once for all lanes (32 at a time, coalesced, into shared memory),
 * each lane then testing every point of the warp's range against its own voxel (a broadcast read). A lane only
 * takes points of its own cells (the range [ls, le) of its row cut to its own z range), so it gets exactly
 * nearestPoint's result; a column no lane can use is skipped (one ballot), and the rings stop when no lane can
 * find a nearer point further out. */
struct TileShapePOD
{
  int t[3];     ///< voxels of a tile along i, j, k (t0 * t1 * t2 <= 32)
  int n[3];     ///< tiles along each axis of a grid
  long long per_grid;
};

template <typename OutT>
__global__ void __launch_bounds__ (128)
tsdfTileKernel (const TSDFGridPOD* __restrict__ grids, std::size_t num_tiles, TileShapePOD ts, TSDFParamsPOD prm,
                TSDFCameraPOD cam, TSDFCellGridPOD cg, const float* __restrict__ depth,
                const std::uint8_t* __restrict__ rgb, const int* __restrict__ offsets,
                const TSDFPoint* __restrict__ sorted, const int* __restrict__ sat, OutT* __restrict__ out)
{
  __shared__ TSDFPoint stash[4][32];
  constexpr unsigned kAll = 0xffffffffu;
  const int lane = threadIdx.x & 31, w = threadIdx.x >> 5;
  const std::size_t tile = blockIdx.x * static_cast<std::size_t> (4) + w;
  if (tile >= num_tiles) // the whole warp
    return;
  const std::size_t g = tile / ts.per_grid;
  const int tr = static_cast<int> (tile - g * ts.per_grid);
  const int ti = tr / (ts.n[1] * ts.n[2]), tj = (tr / ts.n[2]) % ts.n[1], tk = tr % ts.n[2];
  const int li = lane / (ts.t[1] * ts.t[2]), lj = (lane / ts.t[2]) % ts.t[1], lk = lane % ts.t[2];
  const int i = ti * ts.t[0] + li, j = tj * ts.t[1] + lj, k = tk * ts.t[2] + lk;
  const bool valid =
      lane < ts.t[0] * ts.t[1] * ts.t[2] && i < prm.dims[0] && j < prm.dims[1] && k < prm.dims[2];
  const TSDFGridPOD gr = grids[g];
  const float mu = prm.truncation * maxVoxel (gr);
  float v[3];
  voxelCenter (gr, valid ? i : 0, valid ? j : 0, valid ? k : 0, v);
  int pixel;
  const float sign = voxelSign (v, cam, depth, pixel);
  int lo[3], hi[3], c0[3];
  bool act = valid;
  for (int a = 0; a < 3; ++a) {
    lo[a] = cellCoord (v[a] - mu, cg.lo[a], cg.inv);
    hi[a] = cellCoord (v[a] + mu, cg.lo[a], cg.inv);
    lo[a] = lo[a] < 0 ? 0 : lo[a];
    hi[a] = hi[a] >= cg.n[a] ? cg.n[a] - 1 : hi[a];
    act = act && lo[a] <= hi[a];
    c0[a] = cellCoord (v[a], cg.lo[a], cg.inv);
    c0[a] = c0[a] < lo[a] ? lo[a] : c0[a] > hi[a] ? hi[a] : c0[a];
  }
  if (act && pointsInCells (cg, sat, lo, hi) == 0)
    act = false;
  float best_d2 = mu * mu;
  int best = -1, best_idx = 0x7fffffff;
  if (__ballot_sync (kAll, act)) {
    const int ulo0 = __reduce_min_sync (kAll, act ? lo[0] : 0x7fffffff);
    const int ulo1 = __reduce_min_sync (kAll, act ? lo[1] : 0x7fffffff);
    const int uhi0 = __reduce_max_sync (kAll, act ? hi[0] : -1);
    const int uhi1 = __reduce_max_sync (kAll, act ? hi[1] : -1);
    const int cc0 = (ulo0 + uhi0) / 2, cc1 = (ulo1 + uhi1) / 2;
    const int kmax = max (max (cc0 - ulo0, uhi0 - cc0), max (cc1 - ulo1, uhi1 - cc1));
    // Chebyshev distance of the lane's own column from the centre column: ring k is at least k - dl columns away
    const int dl = max (abs (c0[0] - cc0), abs (c0[1] - cc1));
    const float C = cg.cell;
    TSDFPoint* st = stash[w];
    for (int r = 0; r <= kmax; ++r) {
      const int m = r - dl; // the lane's own ring index of this ring's nearest column
      const float ring = static_cast<float> (m - 1) * C * 0.9999f;
      const bool done = !act || (m >= 2 && ring * ring > best_d2);
      if (__all_sync (kAll, done))
        break;
      const int count = r == 0 ? 1 : 8 * r;
      for (int t = 0; t < count; ++t) {
        int cx, cy;
        if (t < 2 * r + 1)
          cx = cc0 - r + t, cy = cc1 - r;
        else if (t < 4 * r + 2)
          cx = cc0 - r + (t - 2 * r - 1), cy = cc1 + r;
        else if (t < 6 * r + 1)
          cx = cc0 - r, cy = cc1 - r + 1 + (t - 4 * r - 2);
        else
          cx = cc0 + r, cy = cc1 - r + 1 + (t - 6 * r - 1);
        if (cx < ulo0 || cx > uhi0 || cy < ulo1 || cy > uhi1) // warp-uniform
          continue;
        bool want = !done && cx >= lo[0] && cx <= hi[0] && cy >= lo[1] && cy <= hi[1];
        int z0 = 0x7fffffff, z1 = -1;
        if (want) {
          const float ax = cg.lo[0] + static_cast<float> (cx) * C;
          const float ay = cg.lo[1] + static_cast<float> (cy) * C;
          float dx = ax - v[0], dy = ay - v[1];
          const float dx2 = v[0] - (ax + C), dy2 = v[1] - (ay + C);
          dx = dx > dx2 ? dx : dx2;
          dx = dx > 0.f ? dx : 0.f;
          dy = dy > dy2 ? dy : dy2;
          dy = dy > 0.f ? dy : 0.f;
          const float dxy2 = dist2 (dx, dy, 0.f) * 0.9998f; // the margins of nearestPoint
          want = !(dxy2 > best_d2);
          if (want) {
            const float rz = sqrtf (best_d2 - dxy2) * 1.0001f + 1e-6f;
            z0 = cellCoord (v[2] - rz, cg.lo[2], cg.inv);
            z1 = cellCoord (v[2] + rz, cg.lo[2], cg.inv);
            z0 = z0 < lo[2] ? lo[2] : z0;
            z1 = z1 > hi[2] ? hi[2] : z1;
            want = z0 <= z1;
          }
        }
        if (!__any_sync (kAll, want))
          continue;
        const int uz0 = __reduce_min_sync (kAll, want ? z0 : 0x7fffffff);
        const int uz1 = __reduce_max_sync (kAll, want ? z1 : -1);
        const int base = (cx * cg.n[1] + cy) * cg.n[2];
        const int s = offsets[base + uz0], e = offsets[base + uz1 + 1];
        const int ls = want ? offsets[base + z0] : 0, le = want ? offsets[base + z1 + 1] : 0;
        for (int p0 = s; p0 < e; p0 += 32) {
          if (p0 + lane < e)
            st[lane] = sorted[p0 + lane];
          __syncwarp ();
          const int n = e - p0 < 32 ? e - p0 : 32;
          for (int jj = 0; jj < n; ++jj) {
            const TSDFPoint q = st[jj];
            const int p = p0 + jj;
            const float d2 = dist2 (q.x - v[0], q.y - v[1], q.z - v[2]);
            if (p >= ls && p < le && (d2 < best_d2 || (d2 == best_d2 && q.idx < best_idx))) {
              best_d2 = d2;
              best = p;
              best_idx = q.idx;
            }
          }
          __syncwarp ();
        }
      }
    }
  }
  if (!valid)
    return;
  bool found = false;
  float q[3] = {0.f, 0.f, 0.f};
  const std::uint8_t* col = nullptr;
  if (best >= 0) {
    const TSDFPoint s = sorted[best];
    found = true;
    q[0] = s.x, q[1] = s.y, q[2] = s.z;
    if (rgb)
      col = rgb + 3 * static_cast<std::size_t> (s.idx);
  }
  const std::size_t nz = prm.dims[2], ny = prm.dims[1], nx = prm.dims[0];
  const std::size_t vpg = nx * ny * nz;
  const std::size_t rr = (static_cast<std::size_t> (i) * ny + j) * nz + k;
  Store<OutT> sto{out, (g * prm.channels * nx) * ny * nz + rr, vpg};
  writeVoxel (gr, prm, v, sign, found, q, col, sto);
}


/** v6, the default search: one block of 256 threads per chunk of \a rounds x 256 consecutive voxels. Pass 1 gives
 * every voxel its sign and the count of points in its search box (summed-area table); a voxel with none is written at
 * once, the others are queued in shared memory by log2 of that count (a counting sort into 16 bins, heaviest first).
 * Pass 2 runs nearestPoint on the queue, 256 at a time, so a warp's lanes are all busy and hold voxels of similar
 * work (v3 ran the search on the grid's own order: 10 of 32 lanes active, ncu). Same result as nearestPoint. */
constexpr int kCompactThreads = 256;
constexpr int kCompactMaxRounds = 16;

template <typename OutT>
__global__ void __launch_bounds__ (kCompactThreads)
tsdfCompactKernel (const TSDFGridPOD* __restrict__ grids, std::size_t total, int rounds, int sort_bins,
                   TSDFParamsPOD prm, TSDFCameraPOD cam, TSDFCellGridPOD cg, const float* __restrict__ depth,
                   const std::uint8_t* __restrict__ rgb, const int* __restrict__ offsets,
                   const TSDFPoint* __restrict__ sorted, const int* __restrict__ sat, OutT* __restrict__ out)
{
  __shared__ unsigned short s_vox[kCompactThreads * kCompactMaxRounds];
  __shared__ unsigned short s_sorted[kCompactThreads * kCompactMaxRounds];
  __shared__ unsigned char s_bin[kCompactThreads * kCompactMaxRounds];
  __shared__ int s_hist[16], s_start[16], s_count;
  const int tid = threadIdx.x;
  if (tid < 16)
    s_hist[tid] = 0;
  if (tid == 0)
    s_count = 0;
  __syncthreads ();
  const std::size_t chunk = static_cast<std::size_t> (rounds) * kCompactThreads;
  const std::size_t base = blockIdx.x * chunk;
  const std::size_t nz = prm.dims[2], ny = prm.dims[1], nx = prm.dims[0];
  const std::size_t vpg = nx * ny * nz;
  for (int rr = 0; rr < rounds; ++rr) {
    const int local = rr * kCompactThreads + tid;
    const std::size_t t = base + local;
    if (t >= total)
      break;
    const std::size_t g = t / vpg;
    const std::size_t r = t - g * vpg;
    const int k = static_cast<int> (r % nz);
    const int j = static_cast<int> ((r / nz) % ny);
    const int i = static_cast<int> (r / (nz * ny));
    const TSDFGridPOD gr = grids[g];
    const float mu = prm.truncation * maxVoxel (gr);
    float v[3];
    voxelCenter (gr, i, j, k, v);
    int lo[3], hi[3];
    bool any = true;
    for (int a = 0; a < 3; ++a) {
      lo[a] = cellCoord (v[a] - mu, cg.lo[a], cg.inv);
      hi[a] = cellCoord (v[a] + mu, cg.lo[a], cg.inv);
      lo[a] = lo[a] < 0 ? 0 : lo[a];
      hi[a] = hi[a] >= cg.n[a] ? cg.n[a] - 1 : hi[a];
      any = any && lo[a] <= hi[a];
    }
    const int n = any ? pointsInCells (cg, sat, lo, hi) : 0;
    if (n > 0) {
      const int bin = sort_bins ? 15 - min (15, 31 - __clz (n)) : 0; // heaviest first
      const int pos = atomicAdd (&s_count, 1);
      s_vox[pos] = static_cast<unsigned short> (local);
      s_bin[pos] = static_cast<unsigned char> (bin);
      atomicAdd (&s_hist[bin], 1);
      continue;
    }
    int pixel;
    const float sign = voxelSign (v, cam, depth, pixel);
    const float q[3] = {0.f, 0.f, 0.f};
    Store<OutT> st{out, (g * prm.channels * nx) * ny * nz + r, vpg};
    writeVoxel (gr, prm, v, sign, false, q, nullptr, st);
  }
  __syncthreads ();
  if (tid == 0) {
    int run = 0;
    for (int b = 0; b < 16; ++b) {
      s_start[b] = run;
      run += s_hist[b];
    }
  }
  __syncthreads ();
  const int nq = s_count;
  for (int q = tid; q < nq; q += kCompactThreads)
    s_sorted[atomicAdd (&s_start[s_bin[q]], 1)] = s_vox[q];
  __syncthreads ();
  for (int q = tid; q < nq; q += kCompactThreads) {
    const std::size_t t = base + s_sorted[q];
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
    float d2;
    const int b = nearestPoint (v, mu, cg, offsets, sorted, nullptr, d2);
    bool found = false;
    float qq[3] = {0.f, 0.f, 0.f};
    const std::uint8_t* col = nullptr;
    if (b >= 0) {
      const TSDFPoint sp = sorted[b];
      found = true;
      qq[0] = sp.x, qq[1] = sp.y, qq[2] = sp.z;
      if (rgb)
        col = rgb + 3 * static_cast<std::size_t> (sp.idx);
    }
    Store<OutT> st{out, (g * prm.channels * nx) * ny * nz + r, vpg};
    writeVoxel (gr, prm, v, sign, found, qq, col, st);
  }
}


/** v7: one warp per column of 32 voxels along k of a grid whose k axis is the world's z (proposal boxes, scene
 * grids): the voxels of a column share x and y, so they share the rows of cells and each row's distance. The warp
 * walks the rows once (rings around the column, as nearestPoint), takes the union of its voxels' z windows in a row,
 * and its lanes load the row's points 32 at a time (coalesced); each lane then tests its point against every voxel
 * of the column within reach in z (the xy part of the distance computed once) and keeps the best as a 64-bit key
 * (squared distance, pixel) with a shared-memory atomicMin, so ties go to the lowest pixel as on the CPU. Rows and
 * rings are pruned by each voxel's best so far, with nearestPoint's margins: the same result. */
constexpr int kColumnWarps = 4;

template <typename OutT>
__global__ void __launch_bounds__ (32 * kColumnWarps)
tsdfColumnKernel (const TSDFGridPOD* __restrict__ grids, std::size_t num_columns, int chunks, TSDFParamsPOD prm,
                  TSDFCameraPOD cam, TSDFCellGridPOD cg, const float* __restrict__ depth,
                  const float* __restrict__ pts, const std::uint8_t* __restrict__ rgb,
                  const int* __restrict__ offsets, const TSDFPoint* __restrict__ sorted,
                  const int* __restrict__ sat, OutT* __restrict__ out)
{
  __shared__ unsigned long long s_key[kColumnWarps][32];
  __shared__ float s_vz[kColumnWarps][32];
  __shared__ int s_zlo[kColumnWarps][32], s_zhi[kColumnWarps][32];
  constexpr unsigned kAll = 0xffffffffu;
  const int lane = threadIdx.x & 31, w = threadIdx.x >> 5;
  const std::size_t col = blockIdx.x * static_cast<std::size_t> (kColumnWarps) + w;
  if (col >= num_columns) // the whole warp
    return;
  const int nx = prm.dims[0], ny = prm.dims[1], nz = prm.dims[2];
  const std::size_t per_grid = static_cast<std::size_t> (nx) * ny * chunks;
  const std::size_t g = col / per_grid;
  const int rem = static_cast<int> (col - g * per_grid);
  const int i = rem / (ny * chunks), j = (rem / chunks) % ny, k0 = (rem % chunks) * 32;
  const int k = k0 + lane;
  const bool valid = k < nz;
  const TSDFGridPOD gr = grids[g];
  const float mu = prm.truncation * maxVoxel (gr);
  float v[3];
  voxelCenter (gr, i, j, valid ? k : k0, v);
  int pixel;
  const float sign = voxelSign (v, cam, depth, pixel);
  int lo[3], hi[3];
  bool act = valid;
  for (int a = 0; a < 3; ++a) {
    lo[a] = cellCoord (v[a] - mu, cg.lo[a], cg.inv);
    hi[a] = cellCoord (v[a] + mu, cg.lo[a], cg.inv);
    lo[a] = lo[a] < 0 ? 0 : lo[a];
    hi[a] = hi[a] >= cg.n[a] ? cg.n[a] - 1 : hi[a];
    act = act && lo[a] <= hi[a];
  }
  if (act && pointsInCells (cg, sat, lo, hi) == 0)
    act = false;
  const unsigned long long init = static_cast<unsigned long long> (__float_as_uint (mu * mu)) << 32;
  unsigned long long* key = s_key[w];
  key[lane] = act ? init : 0ull; // 0: nothing beats it (inactive lanes take no point)
  s_vz[w][lane] = v[2];
  s_zlo[w][lane] = lo[2];
  s_zhi[w][lane] = hi[2];
  __syncwarp ();
  const unsigned am = __ballot_sync (kAll, act);
  if (am) {
    // x and y of the search box and of the column's cell are those of every lane of the column
    const int src = __ffs (am) - 1;
    const int lx = __shfl_sync (kAll, lo[0], src), hx = __shfl_sync (kAll, hi[0], src);
    const int ly = __shfl_sync (kAll, lo[1], src), hy = __shfl_sync (kAll, hi[1], src);
    int c0x = cellCoord (v[0], cg.lo[0], cg.inv), c0y = cellCoord (v[1], cg.lo[1], cg.inv);
    c0x = c0x < lx ? lx : c0x > hx ? hx : c0x;
    c0y = c0y < ly ? ly : c0y > hy ? hy : c0y;
    const int ka = src, kb = 31 - __clz (am);
    const float z_first = __shfl_sync (kAll, v[2], 0);
    const float step = gr.voxel[2] * gr.axes[8];
    const float inv_step = 1.f / step;
    const float C = cg.cell;
    int kmax = c0x - lx;
    kmax = hx - c0x > kmax ? hx - c0x : kmax;
    kmax = c0y - ly > kmax ? c0y - ly : kmax;
    kmax = hy - c0y > kmax ? hy - c0y : kmax;
    for (int r = 0; r <= kmax; ++r) {
      float best = __uint_as_float (static_cast<unsigned> (key[lane] >> 32));
      const float ring = static_cast<float> (r - 1) * C * 0.9999f;
      if (__all_sync (kAll, !act || (r >= 2 && ring * ring > best)))
        break;
      const int x0 = c0x - r < lx ? lx : c0x - r, x1 = c0x + r > hx ? hx : c0x + r;
      const int y0 = c0y - r < ly ? ly : c0y - r, y1 = c0y + r > hy ? hy : c0y + r;
      for (int cx = x0; cx <= x1; ++cx) {
        const bool xedge = cx == c0x - r || cx == c0x + r;
        const float ax = cg.lo[0] + static_cast<float> (cx) * C;
        float dx = ax - v[0];
        const float dx2 = v[0] - (ax + C);
        dx = dx > dx2 ? dx : dx2;
        dx = dx > 0.f ? dx : 0.f;
        const int ystep = xedge ? 1 : 2 * r;
        for (int cy = xedge ? y0 : c0y - r; cy <= y1; cy += ystep) {
          if (cy < y0)
            continue;
          const float ay = cg.lo[1] + static_cast<float> (cy) * C;
          float dy = ay - v[1];
          const float dy2 = v[1] - (ay + C);
          dy = dy > dy2 ? dy : dy2;
          dy = dy > 0.f ? dy : 0.f;
          const float dxy2 = dist2 (dx, dy, 0.f) * 0.9998f;
          best = __uint_as_float (static_cast<unsigned> (key[lane] >> 32));
          bool want = act && !(dxy2 > best);
          int z0 = 0x7fffffff, z1 = -1;
          float rz = 0.f;
          if (want) {
            rz = sqrtf (best - dxy2) * 1.0001f + 1e-6f;
            z0 = cellCoord (v[2] - rz, cg.lo[2], cg.inv);
            z1 = cellCoord (v[2] + rz, cg.lo[2], cg.inv);
            z0 = z0 < lo[2] ? lo[2] : z0;
            z1 = z1 > hi[2] ? hi[2] : z1;
            want = z0 <= z1;
          }
          if (!__any_sync (kAll, want))
            continue;
          const int uz0 = __reduce_min_sync (kAll, want ? z0 : 0x7fffffff);
          const int uz1 = __reduce_max_sync (kAll, want ? z1 : -1);
          const float rzmax = __uint_as_float (__reduce_max_sync (kAll, want ? __float_as_uint (rz) : 0u));
          const int base = (cx * cg.n[1] + cy) * cg.n[2];
          const int s = offsets[base + uz0], e = offsets[base + uz1 + 1];
          for (int p = s + lane; p < e; p += 32) {
            const TSDFPoint q = sorted[p];
            const float qx = q.x - v[0], qy = q.y - v[1];
            const float A = __fadd_rn (__fmul_rn (qx, qx), __fmul_rn (qy, qy));
            const int qcz = cellCoord (q.z, cg.lo[2], cg.inv);
            int kl = static_cast<int> (floorf ((q.z - rzmax - z_first) * inv_step)) - 1;
            int kh = static_cast<int> (floorf ((q.z + rzmax - z_first) * inv_step)) + 1;
            kl = kl < ka ? ka : kl;
            kh = kh > kb ? kb : kh;
            for (int kk = kl; kk <= kh; ++kk) {
              if (qcz < s_zlo[w][kk] || qcz > s_zhi[w][kk])
                continue;
              const float dz = q.z - s_vz[w][kk];
              const float d2 = __fadd_rn (A, __fmul_rn (dz, dz));
              const unsigned long long kq =
                  (static_cast<unsigned long long> (__float_as_uint (d2)) << 32) | static_cast<unsigned> (q.idx);
              if (kq < key[kk])
                atomicMin (&key[kk], kq);
            }
          }
          __syncwarp ();
        }
      }
    }
  }
  if (!valid)
    return;
  const unsigned long long kf = key[lane];
  bool found = false;
  float q[3] = {0.f, 0.f, 0.f};
  const std::uint8_t* colr = nullptr;
  if (act && kf != init) {
    const int idx = static_cast<int> (kf & 0xffffffffu);
    const float* p = pts + 3 * static_cast<std::size_t> (idx);
    found = true;
    q[0] = p[0], q[1] = p[1], q[2] = p[2];
    if (rgb)
      colr = rgb + 3 * static_cast<std::size_t> (idx);
  }
  const std::size_t vpg = static_cast<std::size_t> (nx) * ny * nz;
  const std::size_t rr = (static_cast<std::size_t> (i) * ny + j) * nz + k;
  Store<OutT> sto{out, (g * prm.channels) * vpg + rr, vpg};
  writeVoxel (gr, prm, v, sign, found, q, colr, sto);
}

/** The tile shape with the fewest tiles (warps) for \a dims, ties to the most compact one; \a env (DSS_TSDF_TILE)
 * may force one as "AxBxC". */
TileShapePOD
chooseTile (const int* dims, const char* env)
{
  static const int cand[][3] = {{2, 4, 4}, {4, 4, 2}, {4, 2, 4}, {2, 3, 5}, {3, 2, 5}, {3, 3, 3},
                                {2, 2, 8}, {4, 4, 1}, {1, 4, 8}, {2, 4, 3}, {4, 8, 1}, {2, 2, 6}};
  TileShapePOD best{};
  long long best_n = -1;
  int best_sum = 0;
  int forced[3] = {0, 0, 0};
  if (env && std::sscanf (env, "%dx%dx%d", forced, forced + 1, forced + 2) == 3 && forced[0] > 0 &&
      forced[1] > 0 && forced[2] > 0 && forced[0] * forced[1] * forced[2] <= 32) {
    for (int a = 0; a < 3; ++a) {
      best.t[a] = forced[a];
      best.n[a] = (dims[a] + forced[a] - 1) / forced[a];
    }
    best.per_grid = static_cast<long long> (best.n[0]) * best.n[1] * best.n[2];
    return best;
  }
  for (const auto& c : cand) {
    long long n = 1;
    for (int a = 0; a < 3; ++a)
      n *= (dims[a] + c[a] - 1) / c[a];
    const int sum = c[0] + c[1] + c[2];
    if (best_n < 0 || n < best_n || (n == best_n && sum < best_sum)) {
      best_n = n;
      best_sum = sum;
      for (int a = 0; a < 3; ++a) {
        best.t[a] = c[a];
        best.n[a] = (dims[a] + c[a] - 1) / c[a];
      }
    }
  }
  best.per_grid = best_n;
  return best;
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
  DevBuf points, rgb, depth, keys, ranks, counts, sorted, offsets, sat, grids, temp, out, zk0, zk1, zv0, zv1;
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
  if (num_cells + 1 > static_cast<std::size_t> (0x7fffffff))
    throw Exception ("[pcl::dss::TSDFCudaContext::run] too many cells");
  // the projective encoding reads the voxel's own pixel only: no cell grid
  const bool need_cells = prm.encoding != kEncProjectiveDirectional;
  const char* zenv = std::getenv ("DSS_TSDF_ZSEARCH"); // experiment switch: 0 = v3 rows
  // v7 (columns) when every grid's k axis is the world's z (so a column of voxels shares x and y)
  bool vertical = need_cells && !prm.batched && !std::getenv ("DSS_TSDF_TILE") && !std::getenv ("DSS_TSDF_COMPACT") &&
                  !(std::getenv ("DSS_TSDF_COLUMNS") && std::strcmp (std::getenv ("DSS_TSDF_COLUMNS"), "0") == 0);
  for (std::size_t q = 0; vertical && q < num_grids; ++q)
    vertical = grids[q].axes[6] == 0.f && grids[q].axes[7] == 0.f && grids[q].axes[8] > 0.f;
  const bool zsearch = need_cells && !prm.batched && !vertical && !(zenv && std::strcmp (zenv, "0") == 0) &&
                       !std::getenv ("DSS_TSDF_TILE") && !std::getenv ("DSS_TSDF_COMPACT");
  s->depth.reserve (n * sizeof (float), "cudaMalloc(depth)");
  s->keys.reserve (n * sizeof (int), "cudaMalloc(keys)");
  s->ranks.reserve (n * sizeof (int), "cudaMalloc(ranks)");
  s->sorted.reserve (n * sizeof (TSDFPoint), "cudaMalloc(sorted points)");
  s->counts.reserve ((num_cells + 1) * sizeof (int), "cudaMalloc(cell counts)");
  s->offsets.reserve ((num_cells + 1) * sizeof (int), "cudaMalloc(cell offsets)");
  s->grids.reserve (num_grids * sizeof (TSDFGridPOD), "cudaMalloc(grids)");
  check (cudaMemcpyAsync (s->grids.ptr, grids, num_grids * sizeof (TSDFGridPOD), cudaMemcpyHostToDevice, 0),
         "upload grids");
  if (need_cells)
    check (cudaMemsetAsync (s->counts.ptr, 0, (num_cells + 1) * sizeof (int), 0), "clear cell counts");
  depthKeyKernel<<<blocksFor (n), kBlock>>> (s->points.as<float> (), n, cam, cells, need_cells,
                                             s->depth.as<float> (), s->keys.as<int> (), s->ranks.as<int> (),
                                             s->counts.as<int> ());
  checkLaunch ("depthKeyKernel");
  if (need_cells) {
    std::size_t temp_bytes = 0;
    const int items = static_cast<int> (num_cells + 1);
    check (cub::DeviceScan::ExclusiveSum (nullptr, temp_bytes, s->counts.as<int> (), s->offsets.as<int> (), items, 0),
           "cub scan (size query)");
    s->temp.reserve (temp_bytes, "cudaMalloc(scan temp)");
    check (cub::DeviceScan::ExclusiveSum (s->temp.ptr, temp_bytes, s->counts.as<int> (), s->offsets.as<int> (), items,
                                          0),
           "cub scan");
    if (zsearch) { // rows sorted by z: one radix sort of (cell, z) keys
      s->zk0.reserve (n * 8, "cudaMalloc(sort keys)");
      s->zk1.reserve (n * 8, "cudaMalloc(sort keys)");
      s->zv0.reserve (n * 4, "cudaMalloc(sort values)");
      s->zv1.reserve (n * 4, "cudaMalloc(sort values)");
      zKeyKernel<<<blocksFor (n), kBlock>>> (s->points.as<float> (), n, s->keys.as<int> (),
                                             s->zk0.as<unsigned long long> (), s->zv0.as<int> ());
      checkLaunch ("zKeyKernel");
      std::size_t sort_bytes = 0;
      check (cub::DeviceRadixSort::SortPairs (nullptr, sort_bytes, s->zk0.as<unsigned long long> (),
                                              s->zk1.as<unsigned long long> (), s->zv0.as<int> (), s->zv1.as<int> (),
                                              static_cast<int> (n), 0, 64, 0),
             "cub radix sort (size query)");
      s->temp.reserve (std::max (temp_bytes, sort_bytes), "cudaMalloc(sort temp)");
      check (cub::DeviceRadixSort::SortPairs (s->temp.ptr, sort_bytes, s->zk0.as<unsigned long long> (),
                                              s->zk1.as<unsigned long long> (), s->zv0.as<int> (), s->zv1.as<int> (),
                                              static_cast<int> (n), 0, 64, 0),
             "cub radix sort");
      gatherZKernel<<<blocksFor (n), kBlock>>> (s->points.as<float> (), n, s->zk1.as<unsigned long long> (),
                                                s->zv1.as<int> (), s->sorted.as<TSDFPoint> ());
      checkLaunch ("gatherZKernel");
    }
    else {
      scatterKernel<<<blocksFor (n), kBlock>>> (s->points.as<float> (), n, s->keys.as<int> (), s->ranks.as<int> (),
                                                s->offsets.as<int> (), s->sorted.as<TSDFPoint> ());
      checkLaunch ("scatterKernel");
    }
    // summed-area table of the counts: voxels whose whole search box is empty skip the search
    const std::size_t sat_n = static_cast<std::size_t> (cells.n[0] + 1) * (cells.n[1] + 1) * (cells.n[2] + 1);
    s->sat.reserve (sat_n * sizeof (int), "cudaMalloc(cell count table)");
    check (cudaMemsetAsync (s->sat.ptr, 0, sat_n * sizeof (int), 0), "clear cell count table");
    satZKernel<<<blocksFor (static_cast<std::size_t> (cells.n[0]) * cells.n[1]), kBlock>>> (
        s->counts.as<int> (), cells, s->sat.as<int> ());
    checkLaunch ("satZKernel");
    satXYKernel<<<blocksFor (static_cast<std::size_t> (cells.n[0]) * cells.n[2]), kBlock>>> (cells, 1,
                                                                                             s->sat.as<int> ());
    checkLaunch ("satXYKernel(y)");
    satXYKernel<<<blocksFor (static_cast<std::size_t> (cells.n[1]) * cells.n[2]), kBlock>>> (cells, 0,
                                                                                             s->sat.as<int> ());
    checkLaunch ("satXYKernel(x)");
  }

  const std::size_t vpg = static_cast<std::size_t> (prm.dims[0]) * prm.dims[1] * prm.dims[2];
  const std::size_t total = num_grids * vpg;
  const std::size_t values = total * prm.channels;
  s->out_bytes = values * (half ? 2 : 4);
  s->out.reserve (s->out_bytes, "cudaMalloc(output)");
  const std::uint8_t* rgb =
      prm.encoding == kEncDirectionalRGB && s->has_rgb ? s->rgb.as<std::uint8_t> () : nullptr;
  const unsigned nb = blocksFor (total);
  const TSDFGridPOD* g = s->grids.as<TSDFGridPOD> ();
  const float* dep = s->depth.as<float> ();
  const float* pts = s->points.as<float> ();
  const int* off = s->offsets.as<int> ();
  const TSDFPoint* srt = s->sorted.as<TSDFPoint> ();
  const int* sat = s->sat.as<int> ();
  // v5 (warp tiles) unless the encoding needs no search, the batched experiment is asked for, or DSS_TSDF_TILE=0
  const char* env = std::getenv ("DSS_TSDF_TILE");
  const char* cenv = std::getenv ("DSS_TSDF_COMPACT"); // rounds (1-16; default 8), negative: no bins; 0: off
  const int crounds = cenv ? std::atoi (cenv) : 0;
  const bool compact = need_cells && !prm.batched && crounds != 0 && !env;
  const bool tiles = need_cells && !prm.batched && !compact && env && std::strcmp (env, "0") != 0;
  if (vertical) {
    const int chunks = (prm.dims[2] + 31) / 32;
    const std::size_t cols = num_grids * static_cast<std::size_t> (prm.dims[0]) * prm.dims[1] * chunks;
    const unsigned cb = static_cast<unsigned> ((cols + kColumnWarps - 1) / kColumnWarps);
    if (half)
      tsdfColumnKernel<__half><<<cb, 32 * kColumnWarps>>> (g, cols, chunks, prm, cam, cells, dep, pts, rgb, off, srt,
                                                           sat, s->out.as<__half> ());
    else
      tsdfColumnKernel<float><<<cb, 32 * kColumnWarps>>> (g, cols, chunks, prm, cam, cells, dep, pts, rgb, off, srt,
                                                          sat, s->out.as<float> ());
  }
  else if (compact) {
    const int rounds = std::min (kCompactMaxRounds, std::abs (crounds));
    const std::size_t chunk = static_cast<std::size_t> (rounds) * kCompactThreads;
    const unsigned cb = static_cast<unsigned> ((total + chunk - 1) / chunk);
    const int bins = crounds > 0 ? 1 : 0;
    if (half)
      tsdfCompactKernel<__half><<<cb, kCompactThreads>>> (g, total, rounds, bins, prm, cam, cells, dep, rgb, off, srt,
                                                          sat, s->out.as<__half> ());
    else
      tsdfCompactKernel<float><<<cb, kCompactThreads>>> (g, total, rounds, bins, prm, cam, cells, dep, rgb, off, srt,
                                                         sat, s->out.as<float> ());
  }
  else if (tiles) {
    const TileShapePOD ts = chooseTile (prm.dims, env);
    const std::size_t num_tiles = num_grids * static_cast<std::size_t> (ts.per_grid);
    const unsigned tb = static_cast<unsigned> ((num_tiles + 3) / 4);
    if (half)
      tsdfTileKernel<__half><<<tb, 128>>> (g, num_tiles, ts, prm, cam, cells, dep, rgb, off, srt, sat,
                                           s->out.as<__half> ());
    else
      tsdfTileKernel<float><<<tb, 128>>> (g, num_tiles, ts, prm, cam, cells, dep, rgb, off, srt, sat,
                                          s->out.as<float> ());
  }
  else {
    const char* benv = std::getenv ("DSS_TSDF_BLOCK");
    const int bs = benv ? std::atoi (benv) : kBlock;
    const int block = bs == 64 || bs == 128 ? bs : kBlock;
    const unsigned nbb = static_cast<unsigned> ((total + block - 1) / block);
    const bool minb = std::getenv ("DSS_TSDF_MINB") && std::atoi (std::getenv ("DSS_TSDF_MINB")) == 8;
#define DSS_TSDF_LAUNCH(T, S, M, OUTP)                                                                                 \
  tsdfKernel<T, S, M><<<nbb, block>>> (g, total, prm, cam, cells, dep, pts, rgb, off, srt, sat, OUTP)
    if (half && zsearch)
      minb ? DSS_TSDF_LAUNCH (__half, kSearchZ, 8, s->out.as<__half> ()) : DSS_TSDF_LAUNCH (__half, kSearchZ, 1, s->out.as<__half> ());
    else if (zsearch)
      minb ? DSS_TSDF_LAUNCH (float, kSearchZ, 8, s->out.as<float> ()) : DSS_TSDF_LAUNCH (float, kSearchZ, 1, s->out.as<float> ());
    else if (half && prm.batched)
      DSS_TSDF_LAUNCH (__half, kSearchBatched, 1, s->out.as<__half> ());
    else if (half)
      minb ? DSS_TSDF_LAUNCH (__half, kSearchRows, 8, s->out.as<__half> ()) : DSS_TSDF_LAUNCH (__half, kSearchRows, 1, s->out.as<__half> ());
    else if (prm.batched)
      DSS_TSDF_LAUNCH (float, kSearchBatched, 1, s->out.as<float> ());
    else
      minb ? DSS_TSDF_LAUNCH (float, kSearchRows, 8, s->out.as<float> ()) : DSS_TSDF_LAUNCH (float, kSearchRows, 1, s->out.as<float> ());
#undef DSS_TSDF_LAUNCH
  }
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
