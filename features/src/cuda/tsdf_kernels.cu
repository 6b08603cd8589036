/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * CUDA TSDF: the cell grid built on the GPU (atomic cell counts, cub exclusive scan for the offsets, cub radix sort
 * of the points by (cell, z), summed-area table of the counts), then three voxel passes (classify, single-thread
 * search, shared search; see launchVoxelPasses) running the per-voxel code shared with the CPU core
 * (tsdf_kernel.h). Built with -fmad=false so that both give the same floats.
 */
#include "tsdf_launch.h"

#include <pcl/dss/common/error.h>

#include <cooperative_groups.h>
#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_scan.cuh>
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

/** Ascending order of floats as unsigned integers. */
__device__ __forceinline__ unsigned
orderedBits (float f)
{
  const unsigned b = __float_as_uint (f);
  return (b & 0x80000000u) ? ~b : (b | 0x80000000u);
}

/** Depth of every pixel (camera z of its point, 0 where missing) and, when \a cells is set, the count of every
 * cell (atomicAdd) and each point's sort key, (cell << 32) | (z as ordered bits), with its pixel index as the value;
 * points outside the cell grid or missing get the largest key (they sort last and are dropped). */
__global__ void
depthKeyKernel (const float* __restrict__ pts, std::size_t n, TSDFCameraPOD cam, TSDFCellGridPOD cg, bool cells,
                float* __restrict__ depth, unsigned long long* __restrict__ keys, int* __restrict__ vals,
                int* __restrict__ counts)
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
  keys[i] = key < 0 ? ~0ull : (static_cast<unsigned long long> (key) << 32) | orderedBits (z);
  vals[i] = static_cast<int> (i);
  if (key >= 0)
    atomicAdd (counts + key, 1);
}

/** sorted[j] = the point of pixel vals[j] for the \a valid points at the front of the key-sorted order (CSR by
 * cell, ascending z inside a cell; offsets from the exclusive scan of the counts). */
__global__ void
gatherKernel (const float* __restrict__ pts, const int* __restrict__ vals, const int* __restrict__ valid,
              std::size_t n, TSDFPoint* __restrict__ sorted)
{
  const std::size_t j = blockIdx.x * static_cast<std::size_t> (blockDim.x) + threadIdx.x;
  if (j >= n || j >= static_cast<std::size_t> (*valid))
    return;
  const int i = vals[j];
  TSDFPoint q;
  q.x = pts[3 * static_cast<std::size_t> (i)];
  q.y = pts[3 * static_cast<std::size_t> (i) + 1];
  q.z = pts[3 * static_cast<std::size_t> (i) + 2];
  q.idx = i;
  sorted[j] = q;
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

__device__ __forceinline__ void
storeValue (float* out, std::size_t i, float v)
{
  out[i] = v;
}

__device__ __forceinline__ void
storeValue (__half* out, std::size_t i, float v)
{
  out[i] = __float2half_rn (v);
}

/** writeVoxel's store: channel c of the voxel at out[base + c * stride], written by lane c mod lanes of the threads
 * that computed the voxel together (all of them hold the same values). */
template <typename OutT>
struct Store
{
  OutT* out;
  std::size_t base, stride;
  int lane, lanes;
  __device__ void
  operator() (int c, float v) const
  {
    if ((c & (lanes - 1)) == lane)
      storeValue (out, base + c * stride, v);
  }
};

/** Voxel \a t of a run (grids one after another, k fastest): its grid \a g, index \a r inside the grid, (i, j, k). */
struct VoxelRef
{
  std::size_t g, r;
  int i, j, k;
};

__device__ __forceinline__ VoxelRef
decodeVoxel (std::size_t t, const TSDFParamsPOD& prm)
{
  const std::size_t nz = prm.dims[2], ny = prm.dims[1], nx = prm.dims[0];
  const std::size_t vpg = nx * ny * nz;
  VoxelRef ref;
  ref.g = t / vpg;
  ref.r = t - ref.g * vpg;
  ref.k = static_cast<int> (ref.r % nz);
  ref.j = static_cast<int> ((ref.r / nz) % ny);
  ref.i = static_cast<int> (ref.r / (nz * ny));
  return ref;
}

template <typename OutT>
__device__ __forceinline__ Store<OutT>
storeFor (OutT* out, const VoxelRef& ref, const TSDFParamsPOD& prm, int lane, int lanes)
{
  const std::size_t vpg = static_cast<std::size_t> (prm.dims[0]) * prm.dims[1] * prm.dims[2];
  return Store<OutT>{out, ref.g * prm.channels * vpg + ref.r, vpg, lane, lanes};
}

/** Voxels per chunk of a run (a queued voxel is its 32-bit index in the chunk). */
constexpr std::size_t kChunk = std::size_t (1) << 30;

/** Pass 1, one thread per voxel of the chunk [t0, t0 + count): the sign, then the projective encoding in full, or
 * the count of points in the voxel's search box (summed-area table). A voxel without any is written at once (its
 * seed candidate, the point of its own pixel, is all it can have, as in nearestPoint); the others are queued: those with at most prm.shared_points points at the front of \a list
 * (counters[0]), the busy ones at the back (counters[1]). Warp-aggregated appends: one atomic per warp and class. */
template <typename OutT>
__global__ void __launch_bounds__ (256)
classifyKernel (const TSDFGridPOD* __restrict__ grids, std::size_t t0, unsigned count, TSDFParamsPOD prm,
                TSDFCameraPOD cam, TSDFCellGridPOD cg, const float* __restrict__ depth, const float* __restrict__ pts,
                const std::uint8_t* __restrict__ rgb, const int* __restrict__ sat, OutT* __restrict__ out,
                unsigned* __restrict__ list, unsigned* __restrict__ counters)
{
  const unsigned loc = blockIdx.x * blockDim.x + threadIdx.x;
  if (loc >= count)
    return;
  const VoxelRef ref = decodeVoxel (t0 + loc, prm);
  const TSDFGridPOD gr = grids[ref.g];
  const float mu = prm.truncation * maxVoxel (gr);
  float v[3];
  voxelCenter (gr, ref.i, ref.j, ref.k, v);
  int pixel;
  const float sign = voxelSign (v, cam, depth, pixel);
  const Store<OutT> st = storeFor (out, ref, prm, 0, 1);
  float q[3] = {0.f, 0.f, 0.f};
  if (prm.encoding == kEncProjectiveDirectional) {
    bool found = false;
    if (pixel >= 0 && depth[pixel] > 0.f) {
      const float* p = pts + 3 * static_cast<std::size_t> (pixel);
      if (dist2 (p[0] - v[0], p[1] - v[1], p[2] - v[2]) <= __fmul_rn (mu, mu)) {
        found = true;
        q[0] = p[0], q[1] = p[1], q[2] = p[2];
      }
    }
    writeVoxel (gr, prm, v, sign, found, q, nullptr, st);
    return;
  }
  int lo[3], hi[3], c0[3];
  const int n = searchBox (v, mu, cg, lo, hi, c0) ? pointsInCells (cg, sat, lo, hi) : 0;
  if (n == 0) {
    float d2;
    int idx;
    seedCandidate (v, __fmul_rn (mu, mu), pts, depth, pixel, d2, idx);
    const bool found = idx != 0x7fffffff;
    if (found)
      for (int a = 0; a < 3; ++a)
        q[a] = pts[3 * static_cast<std::size_t> (idx) + a];
    writeVoxel (gr, prm, v, sign, found, q, rgb && found ? rgb + 3 * static_cast<std::size_t> (idx) : nullptr, st);
    return;
  }
  const unsigned item = loc;
  const bool busy = n > prm.shared_points;
  const unsigned mask = __activemask ();
  const unsigned lane = threadIdx.x & 31u;
  const unsigned below = (1u << lane) - 1u;
  const unsigned m1 = __ballot_sync (mask, busy), m0 = mask & ~m1;
  unsigned b0 = 0, b1 = 0;
  if (m0 && lane == static_cast<unsigned> (__ffs (m0) - 1))
    b0 = atomicAdd (counters, static_cast<unsigned> (__popc (m0)));
  if (m1 && lane == static_cast<unsigned> (__ffs (m1) - 1))
    b1 = atomicAdd (counters + 1, static_cast<unsigned> (__popc (m1)));
  if (m0)
    b0 = __shfl_sync (mask, b0, __ffs (m0) - 1);
  if (m1)
    b1 = __shfl_sync (mask, b1, __ffs (m1) - 1);
  if (busy)
    list[count - 1u - (b1 + __popc (m1 & below))] = item;
  else
    list[b0 + __popc (m0 & below)] = item;
}

/** Everything a queued voxel needs from its list entry. */
struct QueuedVoxel
{
  VoxelRef ref;
  TSDFGridPOD gr;
  float mu, sign, v[3];
  int pixel;
};

__device__ __forceinline__ QueuedVoxel
loadQueued (unsigned item, const TSDFGridPOD* grids, std::size_t t0, const TSDFParamsPOD& prm,
            const TSDFCameraPOD& cam, const float* depth)
{
  QueuedVoxel qv;
  qv.ref = decodeVoxel (t0 + item, prm);
  qv.gr = grids[qv.ref.g];
  qv.mu = prm.truncation * maxVoxel (qv.gr);
  voxelCenter (qv.gr, qv.ref.i, qv.ref.j, qv.ref.k, qv.v);
  qv.sign = voxelSign (qv.v, cam, depth, qv.pixel);
  return qv;
}

/** Pass 2: the voxels at the front of the list (few points in their search box), one thread each (nearestPoint,
 * as on the CPU). Persistent threads: a grid-stride loop up to counters[0]. */
template <typename OutT>
__global__ void __launch_bounds__ (256)
singleSearchKernel (const TSDFGridPOD* __restrict__ grids, std::size_t t0, TSDFParamsPOD prm, TSDFCameraPOD cam,
                    TSDFCellGridPOD cg, const float* __restrict__ depth, const float* __restrict__ pts,
                    const std::uint8_t* __restrict__ rgb, const int* __restrict__ offsets,
                    const TSDFPoint* __restrict__ sorted, OutT* __restrict__ out, const unsigned* __restrict__ list,
                    const unsigned* __restrict__ counters)
{
  const unsigned n = counters[0];
  for (unsigned w = blockIdx.x * blockDim.x + threadIdx.x; w < n; w += gridDim.x * blockDim.x) {
    const QueuedVoxel qv = loadQueued (list[w], grids, t0, prm, cam, depth);
    float d2;
    // sat null: the search box is known to hold points
    const int b = nearestPoint (qv.v, qv.mu, cg, offsets, sorted, nullptr, pts, depth, qv.pixel, d2);
    float q[3] = {0.f, 0.f, 0.f};
    const std::uint8_t* col = nullptr;
    if (b >= 0) {
      for (int a = 0; a < 3; ++a)
        q[a] = pts[3 * static_cast<std::size_t> (b) + a];
      if (rgb)
        col = rgb + 3 * static_cast<std::size_t> (b);
    }
    writeVoxel (qv.gr, prm, qv.v, qv.sign, b >= 0, q, col, storeFor (out, qv.ref, prm, 0, 1));
  }
}

/** Pass 3: the busy voxels (back of the list), \a G threads each. walkRows runs in step on the G threads (same
 * voxel, same bounds); they test G consecutive points of a row at a time, outwards from the voxel's height as
 * testRow does, then agree on the best (squared distance, pixel index) as one 64-bit key (a non-negative float's
 * bits order like the float), which lowers the bound for the next row. Ties go to the lowest pixel index, as on the
 * CPU. */
template <typename OutT, int G>
__global__ void __launch_bounds__ (256)
sharedSearchKernel (const TSDFGridPOD* __restrict__ grids, std::size_t t0, unsigned count, TSDFParamsPOD prm,
                    TSDFCameraPOD cam, TSDFCellGridPOD cg, const float* __restrict__ depth, const float* __restrict__ pts, const std::uint8_t* __restrict__ rgb,
                    const int* __restrict__ offsets, const TSDFPoint* __restrict__ sorted, OutT* __restrict__ out,
                    const unsigned* __restrict__ list, const unsigned* __restrict__ counters)
{
  namespace cgr = cooperative_groups;
  const cgr::thread_block_tile<G> tile = cgr::tiled_partition<G> (cgr::this_thread_block ());
  const int lane = static_cast<int> (tile.thread_rank ());
  const unsigned n = counters[1];
  const unsigned groups = gridDim.x * blockDim.x / G;
  for (unsigned w = (blockIdx.x * blockDim.x + threadIdx.x) / G; w < n; w += groups) {
    const QueuedVoxel qv = loadQueued (list[count - 1u - w], grids, t0, prm, cam, depth);
    const float* v = qv.v;
    int lo[3], hi[3], c0[3];
    searchBox (v, qv.mu, cg, lo, hi, c0); // not empty: the voxel was queued
    float best_d2;
    int seed;
    seedCandidate (v, __fmul_rn (qv.mu, qv.mu), pts, depth, qv.pixel, best_d2, seed);
    // the key of "none": a point at exactly mu with any pixel index is accepted, as nearestPoint does
    const unsigned long long none =
        (static_cast<unsigned long long> (__float_as_uint (__fmul_rn (qv.mu, qv.mu))) << 32) | 0x7fffffffull;
    unsigned long long best = (static_cast<unsigned long long> (__float_as_uint (best_d2)) << 32) |
                              static_cast<unsigned> (seed);
    walkRows (v, cg, offsets, lo, hi, c0, best_d2, [&] (int s, int m, int e) {
      // testRow with G points at a time: upwards from m, then downwards from m - 1; a chunk ends its direction when
      // any of its points is beyond the lane's bound in z alone (the row is sorted by z, and a lane's bound is never
      // below the tile's best)
      for (int p0 = m; p0 < e; p0 += G) {
        const int p = p0 + lane;
        bool beyond = p >= e;
        if (!beyond) {
          const TSDFPoint q = sorted[p];
          const float dz = q.z - v[2];
          const float d2 = dist2 (q.x - v[0], q.y - v[1], dz);
          const unsigned long long key =
              (static_cast<unsigned long long> (__float_as_uint (d2)) << 32) | static_cast<unsigned> (q.idx);
          best = key < best ? key : best;
          beyond = dz > 0.f && dz * dz > __uint_as_float (static_cast<unsigned> (best >> 32));
        }
        if (tile.any (beyond))
          break;
      }
      for (int p0 = m - 1; p0 >= s; p0 -= G) {
        const int p = p0 - lane;
        bool beyond = p < s;
        if (!beyond) {
          const TSDFPoint q = sorted[p];
          const float dz = q.z - v[2];
          const float d2 = dist2 (q.x - v[0], q.y - v[1], dz);
          const unsigned long long key =
              (static_cast<unsigned long long> (__float_as_uint (d2)) << 32) | static_cast<unsigned> (q.idx);
          best = key < best ? key : best;
          beyond = dz * dz > __uint_as_float (static_cast<unsigned> (best >> 32));
        }
        if (tile.any (beyond))
          break;
      }
#pragma unroll
      for (int o = G / 2; o > 0; o >>= 1) {
        const unsigned long long other = tile.shfl_xor (best, o);
        best = other < best ? other : best;
      }
      best_d2 = __uint_as_float (static_cast<unsigned> (best >> 32));
    });
    const bool found = best < none;
    float q[3] = {0.f, 0.f, 0.f};
    const std::uint8_t* col = nullptr;
    if (found) {
      const std::size_t idx = static_cast<std::size_t> (best & 0x7fffffffull);
      q[0] = pts[3 * idx], q[1] = pts[3 * idx + 1], q[2] = pts[3 * idx + 2];
      if (rgb)
        col = rgb + 3 * idx;
    }
    writeVoxel (qv.gr, prm, v, qv.sign, found, q, col, storeFor (out, qv.ref, prm, lane, G));
  }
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
  DevBuf points, rgb, depth, keys, keys_sorted, vals, vals_sorted, counts, sorted, offsets, sat, grids, temp, out, list,
      counters;
  std::size_t out_bytes = 0;
  int sms = 0; ///< multiprocessors of the device (for the persistent search blocks)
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

namespace {

template <typename OutT, int G>
void
launchShared (unsigned blocks, const TSDFGridPOD* g, std::size_t t0, unsigned count, const TSDFParamsPOD& prm,
              const TSDFCameraPOD& cam, const TSDFCellGridPOD& cells, const float* dep, const float* pts, const std::uint8_t* rgb, const int* off,
              const TSDFPoint* srt, OutT* out, const unsigned* list, const unsigned* counters)
{
  sharedSearchKernel<OutT, G><<<blocks, kBlock>>> (g, t0, count, prm, cam, cells, dep, pts, rgb, off, srt, out, list,
                                                   counters);
}

/** The voxel passes over the run, in chunks of at most kChunk voxels: classify (writes the voxels without candidate
 * points, queues the others), then the single-thread and the shared searches over the queue (persistent blocks). */
template <typename OutT>
void
launchVoxelPasses (TSDFCudaState* s, const TSDFCameraPOD& cam, const TSDFCellGridPOD& cells, std::size_t num_grids,
                   const TSDFParamsPOD& prm, OutT* out)
{
  const std::size_t vpg = static_cast<std::size_t> (prm.dims[0]) * prm.dims[1] * prm.dims[2];
  const std::size_t total = num_grids * vpg;
  const bool search = prm.encoding != kEncProjectiveDirectional;
  const std::uint8_t* rgb = prm.encoding == kEncDirectionalRGB && s->has_rgb ? s->rgb.as<std::uint8_t> () : nullptr;
  const TSDFGridPOD* g = s->grids.as<TSDFGridPOD> ();
  const float* dep = s->depth.as<float> ();
  const float* pts = s->points.as<float> ();
  const int* off = s->offsets.as<int> ();
  const TSDFPoint* srt = s->sorted.as<TSDFPoint> ();
  const int* sat = s->sat.as<int> ();
  const std::size_t chunk_max = total < kChunk ? total : kChunk;
  if (search)
    s->list.reserve (chunk_max * sizeof (unsigned), "cudaMalloc(voxel queue)");
  s->counters.reserve (2 * sizeof (unsigned), "cudaMalloc(queue counters)");
  unsigned* list = s->list.as<unsigned> ();
  unsigned* counters = s->counters.as<unsigned> ();
  if (s->sms == 0) {
    int dev = 0;
    check (cudaGetDevice (&dev), "cudaGetDevice");
    check (cudaDeviceGetAttribute (&s->sms, cudaDevAttrMultiProcessorCount, dev), "multiprocessor count");
  }
  // persistent blocks for the searches: enough to fill every multiprocessor (2048 threads each) twice over
  const unsigned persistent = static_cast<unsigned> (s->sms) * 16u;
  for (std::size_t t0 = 0; t0 < total; t0 += chunk_max) {
    const unsigned count = static_cast<unsigned> (total - t0 < chunk_max ? total - t0 : chunk_max);
    const unsigned blocks = blocksFor (count);
    if (search)
      check (cudaMemsetAsync (counters, 0, 2 * sizeof (unsigned), 0), "clear queue counters");
    classifyKernel<OutT><<<blocks, kBlock>>> (g, t0, count, prm, cam, cells, dep, pts, rgb, sat, out, list,
                                              counters);
    checkLaunch ("classifyKernel");
    if (!search)
      continue;
    const unsigned pb = blocks < persistent ? blocks : persistent;
    singleSearchKernel<OutT><<<pb, kBlock>>> (g, t0, prm, cam, cells, dep, pts, rgb, off, srt, out, list, counters);
    checkLaunch ("singleSearchKernel");
    const int G = prm.shared_lanes;
    const unsigned sb = static_cast<std::size_t> (blocks) * G < persistent ? blocks * G : persistent;
    switch (G) {
    case 1: launchShared<OutT, 1> (sb, g, t0, count, prm, cam, cells, dep, pts, rgb, off, srt, out, list, counters); break;
    case 2: launchShared<OutT, 2> (sb, g, t0, count, prm, cam, cells, dep, pts, rgb, off, srt, out, list, counters); break;
    case 4: launchShared<OutT, 4> (sb, g, t0, count, prm, cam, cells, dep, pts, rgb, off, srt, out, list, counters); break;
    case 8: launchShared<OutT, 8> (sb, g, t0, count, prm, cam, cells, dep, pts, rgb, off, srt, out, list, counters); break;
    case 16: launchShared<OutT, 16> (sb, g, t0, count, prm, cam, cells, dep, pts, rgb, off, srt, out, list, counters); break;
    case 32: launchShared<OutT, 32> (sb, g, t0, count, prm, cam, cells, dep, pts, rgb, off, srt, out, list, counters); break;
    default: throw Exception ("[pcl::dss::TSDFCudaContext::run] shared_search_lanes must be 1, 2, 4, 8, 16 or 32");
    }
    checkLaunch ("sharedSearchKernel");
  }
}

} // namespace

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
  s->depth.reserve (n * sizeof (float), "cudaMalloc(depth)");
  s->sorted.reserve (n * sizeof (TSDFPoint), "cudaMalloc(sorted points)");
  s->counts.reserve ((num_cells + 1) * sizeof (int), "cudaMalloc(cell counts)");
  s->offsets.reserve ((num_cells + 1) * sizeof (int), "cudaMalloc(cell offsets)");
  s->grids.reserve (num_grids * sizeof (TSDFGridPOD), "cudaMalloc(grids)");
  check (cudaMemcpyAsync (s->grids.ptr, grids, num_grids * sizeof (TSDFGridPOD), cudaMemcpyHostToDevice, 0),
         "upload grids");
  if (need_cells) {
    s->keys.reserve (n * sizeof (unsigned long long), "cudaMalloc(sort keys)");
    s->keys_sorted.reserve (n * sizeof (unsigned long long), "cudaMalloc(sorted keys)");
    s->vals.reserve (n * sizeof (int), "cudaMalloc(sort values)");
    s->vals_sorted.reserve (n * sizeof (int), "cudaMalloc(sorted values)");
    check (cudaMemsetAsync (s->counts.ptr, 0, (num_cells + 1) * sizeof (int), 0), "clear cell counts");
  }
  depthKeyKernel<<<blocksFor (n), kBlock>>> (s->points.as<float> (), n, cam, cells, need_cells,
                                             s->depth.as<float> (), s->keys.as<unsigned long long> (),
                                             s->vals.as<int> (), s->counts.as<int> ());
  checkLaunch ("depthKeyKernel");
  if (need_cells) {
    // offsets: exclusive scan of the counts (offsets[num_cells] = the number of points in the cell grid); order:
    // radix sort by (cell, z), then gather the points
    const int items = static_cast<int> (num_cells + 1);
    std::size_t scan_bytes = 0, sort_bytes = 0;
    check (cub::DeviceScan::ExclusiveSum (nullptr, scan_bytes, s->counts.as<int> (), s->offsets.as<int> (), items, 0),
           "cub scan (size query)");
    check (cub::DeviceRadixSort::SortPairs (nullptr, sort_bytes, s->keys.as<unsigned long long> (),
                                            s->keys_sorted.as<unsigned long long> (), s->vals.as<int> (),
                                            s->vals_sorted.as<int> (), static_cast<int> (n), 0, 64, 0),
           "cub radix sort (size query)");
    s->temp.reserve (scan_bytes > sort_bytes ? scan_bytes : sort_bytes, "cudaMalloc(scan/sort temp)");
    check (cub::DeviceScan::ExclusiveSum (s->temp.ptr, scan_bytes, s->counts.as<int> (), s->offsets.as<int> (), items,
                                          0),
           "cub scan");
    check (cub::DeviceRadixSort::SortPairs (s->temp.ptr, sort_bytes, s->keys.as<unsigned long long> (),
                                            s->keys_sorted.as<unsigned long long> (), s->vals.as<int> (),
                                            s->vals_sorted.as<int> (), static_cast<int> (n), 0, 64, 0),
           "cub radix sort");
    gatherKernel<<<blocksFor (n), kBlock>>> (s->points.as<float> (), s->vals_sorted.as<int> (),
                                             s->offsets.as<int> () + num_cells, n, s->sorted.as<TSDFPoint> ());
    checkLaunch ("gatherKernel");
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
  if (half)
    launchVoxelPasses (s, cam, cells, num_grids, prm, s->out.as<__half> ());
  else
    launchVoxelPasses (s, cam, cells, num_grids, prm, s->out.as<float> ());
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
