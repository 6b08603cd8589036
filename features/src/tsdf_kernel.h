/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The per-voxel TSDF arithmetic, shared verbatim by the CPU core (g++) and the CUDA kernels (nvcc, built with
 * -fmad=false) so that both give the same floats. Plain POD structs and raw pointers only: no Eigen, PCL or OpenCV.
 */
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#if defined(__CUDACC__)
#define DSS_HD __host__ __device__ __forceinline__
#else
#define DSS_HD inline
#endif

namespace pcl {
namespace dss {
namespace detail {

/** \brief Encodings as integers (same order as pcl::dss::TSDFEncoding). */
enum : int
{
  kEncDirectional = 0,
  kEncProjectiveDirectional = 1,
  kEncSingle = 2,
  kEncDirectionalRGB = 3
};

/** \brief One oriented voxel grid: voxel (i, j, k) has its centre at origin + axes^T * ((i, j, k) + 0.5) * voxel. */
struct TSDFGridPOD
{
  float origin[3]; ///< world position of the grid's minimum corner (m)
  float axes[9];   ///< row-major 3x3, rows = the grid's unit axes in the world frame
  float voxel[3];  ///< voxel edge along each grid axis (m)
};

/** \brief Pinhole camera with the world-to-camera rigid transform; u = fx * x / z + cx (0-based pixel centres). */
struct TSDFCameraPOD
{
  float fx, fy, cx, cy; ///< cx, cy already include the pixel offset (cx - pixel_offset)
  int width, height;
  float R[9]; ///< row-major world -> camera rotation
  float t[3]; ///< world -> camera translation
};

/** \brief The uniform cell grid that buckets the points (cells of edge \a cell, origin \a lo). A position's cell
 * is floor((p - lo) * inv) on both CPU and GPU (a multiply, not a division: same float, monotonic in p). */
struct TSDFCellGridPOD
{
  float lo[3];
  float cell;
  float inv; ///< 1 / cell
  int n[3];
};

/** \brief Everything a voxel needs besides the point arrays. */
struct TSDFParamsPOD
{
  int encoding;
  int channels;
  int dims[3];
  float truncation; ///< in voxels (the paper: 2)
  int zorder;       ///< CUDA: nearestPointZ on rows sorted by z (1) or nearestPoint (0); the CPU ignores it
};

/** \brief A point as stored in the sorted cell arrays: x, y, z and the original (pixel) index. */
struct alignas (16) TSDFPoint
{
  float x, y, z;
  int idx;
};

/** \brief Number of channels of an encoding (0 for an unknown one). */
DSS_HD int
encodingChannels (int enc)
{
  return enc == kEncDirectional || enc == kEncProjectiveDirectional ? 3
         : enc == kEncSingle                                        ? 1
         : enc == kEncDirectionalRGB                                ? 6
                                                                    : 0;
}

DSS_HD float
maxVoxel (const TSDFGridPOD& g)
{
  return fmaxf (g.voxel[0], fmaxf (g.voxel[1], g.voxel[2]));
}

/** \brief World centre of voxel (i, j, k) of grid \a g. */
DSS_HD void
voxelCenter (const TSDFGridPOD& g, int i, int j, int k, float* v)
{
  const float l0 = (static_cast<float> (i) + 0.5f) * g.voxel[0];
  const float l1 = (static_cast<float> (j) + 0.5f) * g.voxel[1];
  const float l2 = (static_cast<float> (k) + 0.5f) * g.voxel[2];
  for (int a = 0; a < 3; ++a)
    v[a] = g.origin[a] + g.axes[0 + a] * l0 + g.axes[3 + a] * l1 + g.axes[6 + a] * l2;
}

/** \brief Cell coordinate of a position along one axis (may be outside [0, n)). */
DSS_HD int
cellCoord (float p, float lo, float inv)
{
  return static_cast<int> (floorf ((p - lo) * inv));
}

/** \brief Sign of a voxel: -1 if it projects onto a pixel with an observed depth smaller than its own, else +1
 * (in front of the surface, outside the image, behind the camera or missing depth: free/unknown). Also returns the
 * pixel index (or -1) for the projective encoding. */
DSS_HD float
voxelSign (const float* v, const TSDFCameraPOD& cam, const float* depth, int& pixel)
{
  pixel = -1;
  const float xc = cam.R[0] * v[0] + cam.R[1] * v[1] + cam.R[2] * v[2] + cam.t[0];
  const float yc = cam.R[3] * v[0] + cam.R[4] * v[1] + cam.R[5] * v[2] + cam.t[1];
  const float zc = cam.R[6] * v[0] + cam.R[7] * v[1] + cam.R[8] * v[2] + cam.t[2];
  if (!(zc > 1e-6f))
    return 1.f;
  const float u = floorf (cam.fx * xc / zc + cam.cx + 0.5f);
  const float w = floorf (cam.fy * yc / zc + cam.cy + 0.5f);
  if (!(u >= 0.f && u < static_cast<float> (cam.width) && w >= 0.f && w < static_cast<float> (cam.height)))
    return 1.f;
  const int pix = static_cast<int> (w) * cam.width + static_cast<int> (u);
  pixel = pix;
  const float d = depth[pix];
  return d > 0.f && zc > d ? -1.f : 1.f;
}

/** \brief Squared distance without fused multiply-add (the same float on CPU and GPU). */
DSS_HD float
dist2 (float dx, float dy, float dz)
{
#if defined(__CUDA_ARCH__)
  return __fadd_rn (__fadd_rn (__fmul_rn (dx, dx), __fmul_rn (dy, dy)), __fmul_rn (dz, dz));
#else
  return dx * dx + dy * dy + dz * dz;
#endif
}

/** \brief Index into the summed-area table of the cell counts: (n0 + 1) x (n1 + 1) x (n2 + 1) ints, entry (x, y, z)
 * = number of points in the cells [0, x) x [0, y) x [0, z). */
DSS_HD int
satIndex (const TSDFCellGridPOD& cg, int x, int y, int z)
{
  return (x * (cg.n[1] + 1) + y) * (cg.n[2] + 1) + z;
}

/** \brief Number of points in the cells [lo, hi] (inclusive) from the summed-area table \a sat. */
DSS_HD int
pointsInCells (const TSDFCellGridPOD& cg, const int* sat, const int* lo, const int* hi)
{
  const int x0 = lo[0], y0 = lo[1], z0 = lo[2], x1 = hi[0] + 1, y1 = hi[1] + 1, z1 = hi[2] + 1;
  return sat[satIndex (cg, x1, y1, z1)] - sat[satIndex (cg, x0, y1, z1)] - sat[satIndex (cg, x1, y0, z1)]
         - sat[satIndex (cg, x1, y1, z0)] + sat[satIndex (cg, x0, y0, z1)] + sat[satIndex (cg, x0, y1, z0)]
         + sat[satIndex (cg, x1, y0, z0)] - sat[satIndex (cg, x0, y0, z0)];
}

/** \brief The cells [lo, hi] within \a mu of the box [a, b] (per-axis lower and upper corners; a = b for one voxel),
 * clamped to the cell grid. False when that range is empty (the box is further than mu outside the grid). */
DSS_HD bool
searchBox (const float* a, const float* b, float mu, const TSDFCellGridPOD& cg, int* lo, int* hi)
{
  for (int d = 0; d < 3; ++d) {
    lo[d] = cellCoord (a[d] - mu, cg.lo[d], cg.inv);
    hi[d] = cellCoord (b[d] + mu, cg.lo[d], cg.inv);
    lo[d] = lo[d] < 0 ? 0 : lo[d];
    hi[d] = hi[d] >= cg.n[d] ? cg.n[d] - 1 : hi[d];
    if (lo[d] > hi[d])
      return false;
  }
  return true;
}

/** \brief The cell of \a v clamped into [lo, hi]. */
DSS_HD void
clampedCell (const float* v, const TSDFCellGridPOD& cg, const int* lo, const int* hi, int* c)
{
  for (int d = 0; d < 3; ++d) {
    c[d] = cellCoord (v[d], cg.lo[d], cg.inv);
    c[d] = c[d] < lo[d] ? lo[d] : c[d] > hi[d] ? hi[d] : c[d];
  }
}

/** \brief The start of every search: best_d2 = mu^2, the search box [lo, hi] of \a v and its clamped own cell \a c0.
 * False when no point can be found: an empty box, or, with the summed-area table \a sat of the cell counts (may be
 * null), no point in its cells (most voxels of a scene or box grid: done in 8 loads). */
DSS_HD bool
startSearch (const float* v, float mu, const TSDFCellGridPOD& cg, const int* sat, int* lo, int* hi, int* c0,
             float& best_d2)
{
  best_d2 = mu * mu;
  if (!searchBox (v, v, mu, cg, lo, hi))
    return false;
  clampedCell (v, cg, lo, hi, c0);
  return !(sat && pointsInCells (cg, sat, lo, hi) == 0);
}

/** \brief The row walk of nearestPoint and nearestPointZ: the rows ((x, y) cell columns) of [lo, hi] in rings of
 * growing Chebyshev distance around the column of \a c0; a row whose xy distance from \a v exceeds \a best_d2 is
 * skipped, the others go to row (base, z0, z1, dxy2): the row's first cell index, its cells along z (\a CutZ: those
 * within best_d2 of v, a row without any skipped; else lo[2] .. hi[2]), and its xy distance (less the margin); the
 * rings stop once the next one is further than best_d2. \a best_d2 is read again before every row (row lowers it). */
template <bool CutZ = true, typename Row>
DSS_HD void
forEachRow (const float* v, const TSDFCellGridPOD& cg, const int* lo, const int* hi, const int* c0,
            const float& best_d2, Row&& row)
{
  const float C = cg.cell;
  int kmax = c0[0] - lo[0];
  kmax = hi[0] - c0[0] > kmax ? hi[0] - c0[0] : kmax;
  kmax = c0[1] - lo[1] > kmax ? c0[1] - lo[1] : kmax;
  kmax = hi[1] - c0[1] > kmax ? hi[1] - c0[1] : kmax;
  for (int k = 0; k <= kmax; ++k) {
    // everything outside rings 0 .. k-1 is at least (k - 1) * C + (distance to the own column's faces) away (less a
    // margin for the rounding of the cell assignment)
    const float ring = static_cast<float> (k - 1) * C * 0.9999f;
    if (k >= 2 && ring * ring > best_d2)
      break;
    const int x0 = c0[0] - k < lo[0] ? lo[0] : c0[0] - k, x1 = c0[0] + k > hi[0] ? hi[0] : c0[0] + k;
    const int y0 = c0[1] - k < lo[1] ? lo[1] : c0[1] - k, y1 = c0[1] + k > hi[1] ? hi[1] : c0[1] + k;
    for (int cx = x0; cx <= x1; ++cx) {
      const bool xedge = cx == c0[0] - k || cx == c0[0] + k;
      const float ax = cg.lo[0] + static_cast<float> (cx) * C;
      float dx = ax - v[0];
      const float dx2 = v[0] - (ax + C);
      dx = dx > dx2 ? dx : dx2;
      dx = dx > 0.f ? dx : 0.f;
      // on the ring's x edges every row of [y0, y1]; between them only the rows c0 - k and c0 + k (the inside was
      // done in earlier rings)
      const int ystep = xedge ? 1 : 2 * k;
      for (int cy = xedge ? y0 : c0[1] - k; cy <= y1; cy += ystep) {
        if (cy < y0)
          continue;
        const float ay = cg.lo[1] + static_cast<float> (cy) * C;
        float dy = ay - v[1];
        const float dy2 = v[1] - (ay + C);
        dy = dy > dy2 ? dy : dy2;
        dy = dy > 0.f ? dy : 0.f;
        const float dxy2 = dist2 (dx, dy, 0.f) * 0.9998f; // margin as above
        if (dxy2 > best_d2)
          continue;
        if (!CutZ) { // the row's cells of the search box (the caller stops on the points themselves)
          row ((cx * cg.n[1] + cy) * cg.n[2], lo[2], hi[2], dxy2);
          continue;
        }
        const float rz = sqrtf (best_d2 - dxy2) * 1.0001f + 1e-6f;
        int z0 = cellCoord (v[2] - rz, cg.lo[2], cg.inv), z1 = cellCoord (v[2] + rz, cg.lo[2], cg.inv);
        z0 = z0 < lo[2] ? lo[2] : z0;
        z1 = z1 > hi[2] ? hi[2] : z1;
        if (z0 > z1)
          continue;
        row ((cx * cg.n[1] + cy) * cg.n[2], z0, z1, dxy2);
      }
    }
  }
}

/** \brief Nearest point to \a v within \a mu among the bucketed points (ties: lowest index).
 *
 * \a offsets has num_cells + 1 entries (CSR: the points of cell c are sorted[offsets[c] .. offsets[c+1])), so the
 * cells of one row along the cell grid's z are one contiguous range. Rows (x, y cell columns) are visited in rings
 * of growing Chebyshev distance around the voxel's column; a row is skipped when its xy distance exceeds the best
 * distance so far, its z range is cut to the best distance, and the rings stop once the next ring is further than
 * the best point. With the summed-area table \a sat of the cell counts (may be null), a voxel whose whole search box
 * of cells is empty returns at once. The pruning is conservative (strict comparisons and a small margin), so the
 * result is the exact nearest point, whatever the cell size or the visiting order. Returns the index in the sorted
 * array or -1. */
DSS_HD int
nearestPoint (const float* v, float mu, const TSDFCellGridPOD& cg, const int* offsets, const TSDFPoint* pts,
              const int* sat, float& best_d2)
{
  int lo[3], hi[3], c0[3];
  if (!startSearch (v, mu, cg, sat, lo, hi, c0, best_d2))
    return -1;
  int best = -1, best_idx = 0x7fffffff;
  forEachRow (v, cg, lo, hi, c0, best_d2, [&] (int base, int z0, int z1, float) {
    const int s = offsets[base + z0], e = offsets[base + z1 + 1];
    for (int p = s; p < e; ++p) {
      const TSDFPoint q = pts[p];
      const float d2 = dist2 (q.x - v[0], q.y - v[1], q.z - v[2]);
      if (d2 < best_d2 || (d2 == best_d2 && q.idx < best_idx)) {
        best_d2 = d2;
        best = p;
        best_idx = q.idx;
      }
    }
  });
  return best;
}

/** \brief Whether cell coordinates \a c lie in [lo, hi] on every axis. */
DSS_HD bool
cellInBox (const int* c, const int* lo, const int* hi)
{
  return c[0] >= lo[0] && c[0] <= hi[0] && c[1] >= lo[1] && c[1] <= hi[1] && c[2] >= lo[2] && c[2] <= hi[2];
}

/** \brief nearestPoint for points bucketed with every row sorted by z (each cell's points in increasing z; the
 * cells of a row follow each other in z, so the whole row is sorted), returning the nearest point's original index
 * (pixel) instead of its bucketed position (-1 if none). Three changes, the same result:
 * - \a seed (a pixel index or -1) is tried first: the voxel's own pixel's point (\a xyz: the original points), taken
 *   as the first candidate when it lies in the search box's cells and within \a mu, so the rows start pruned;
 * - a row is scanned outwards from the voxel's height (up from the first point of the voxel's own z cell, then
 *   down), and each direction stops at the first point whose z distance alone, with the row's xy distance, puts it
 *   further than the best point so far (every later point in that direction is further still);
 * - so a row's z range is not cut to the best distance first (forEachRow<false>): the row's cells of the search box
 *   bound the scans, the stops do the cutting (on the GPU the cut's square root and cell arithmetic cost more
 *   instructions than the at most one more point loaded per direction: docs/tsdf.md).
 * Ties still go to the lowest pixel index: the stops are strict, so an equally near point is always tested. */
DSS_HD int
nearestPointZ (const float* v, float mu, const TSDFCellGridPOD& cg, const int* offsets, const TSDFPoint* pts,
               const int* sat, const float* xyz, int seed, float& best_d2)
{
  int lo[3], hi[3], c0[3];
  if (!startSearch (v, mu, cg, sat, lo, hi, c0, best_d2))
    return -1;
  int best_idx = 0x7fffffff;
  if (seed >= 0) {
    const float* p = xyz + 3 * static_cast<std::size_t> (seed);
    int c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = cellCoord (p[a], cg.lo[a], cg.inv);
    const float d2 = dist2 (p[0] - v[0], p[1] - v[1], p[2] - v[2]);
    if (cellInBox (c, lo, hi) && d2 < best_d2) {
      best_d2 = d2;
      best_idx = seed;
    }
  }
  auto test = [&] (const TSDFPoint& q, float dz) {
    const float d2 = dist2 (q.x - v[0], q.y - v[1], dz);
    if (d2 < best_d2 || (d2 == best_d2 && q.idx < best_idx)) {
      best_d2 = d2;
      best_idx = q.idx;
    }
  };
  // the scans start at the voxel's own z cell (unclamped, the row's points below it are below v), clamped to the
  // search box's cells
  int mz = cellCoord (v[2], cg.lo[2], cg.inv);
  mz = mz < lo[2] ? lo[2] : mz > hi[2] + 1 ? hi[2] + 1 : mz;
  forEachRow<false> (v, cg, lo, hi, c0, best_d2, [&] (int base, int z0, int z1, float dxy2) {
    const int s = offsets[base + z0], e = offsets[base + z1 + 1];
    const int m = offsets[base + mz];
    // up from the voxel's own cell: stop at the first point at or above v that is too far
    for (int p = m; p < e; ++p) {
      const TSDFPoint q = pts[p];
      const float dz = q.z - v[2];
      if (dz >= 0.f && (dxy2 + dz * dz) * 0.9999f > best_d2)
        break;
      test (q, dz);
    }
    // then down
    for (int p = m - 1; p >= s; --p) {
      const TSDFPoint q = pts[p];
      const float dz = q.z - v[2];
      if (dz <= 0.f && (dxy2 + dz * dz) * 0.9999f > best_d2)
        break;
      test (q, dz);
    }
  });
  return best_idx == 0x7fffffff ? -1 : best_idx;
}

/** \brief Write the channels of one voxel. \a found: a surface point \a q (world) within the truncation radius,
 * with colour \a rgb (3 bytes, may be null). out(c) = out[c * stride]. */
template <typename Store>
DSS_HD void
writeVoxel (const TSDFGridPOD& g, const TSDFParamsPOD& prm, const float* v, float sign, bool found, const float* q,
            const std::uint8_t* rgb, Store store)
{
  const float T = prm.truncation;
  if (prm.encoding == kEncSingle) {
    float val = T;
    if (found) {
      const float d = sqrtf (dist2 (q[0] - v[0], q[1] - v[1], q[2] - v[2])) / maxVoxel (g);
      val = d < T ? d : T;
    }
    store (0, sign * val);
    return;
  }
  float dw[3] = {0.f, 0.f, 0.f};
  if (found)
    for (int a = 0; a < 3; ++a)
      dw[a] = q[a] - v[a];
  for (int a = 0; a < 3; ++a) {
    float val = T;
    if (found) {
      const float dl = g.axes[3 * a + 0] * dw[0] + g.axes[3 * a + 1] * dw[1] + g.axes[3 * a + 2] * dw[2];
      const float d = fabsf (dl) / g.voxel[a];
      val = d < T ? d : T;
    }
    store (a, sign * val);
  }
  if (prm.encoding == kEncDirectionalRGB)
    for (int c = 0; c < 3; ++c)
      store (3 + c, found && rgb ? static_cast<float> (rgb[c]) / 255.f : 0.f);
}

} // namespace detail
} // namespace dss
} // namespace pcl
