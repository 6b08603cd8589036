/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The per-voxel TSDF arithmetic, shared verbatim by the CPU core (g++) and the CUDA kernels (nvcc, built with
 * -fmad=false) so that both give the same floats. Plain POD structs and raw pointers only: no Eigen, PCL or OpenCV.
 */
#pragma once

#include <cmath>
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
  int shared_points; ///< CUDA: voxels with more points than this in their search box share the search
  int shared_lanes;  ///< CUDA: threads per shared search (power of two, <= 32)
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
  return sat[satIndex (cg, x1, y1, z1)] - sat[satIndex (cg, x0, y1, z1)] - sat[satIndex (cg, x1, y0, z1)] -
         sat[satIndex (cg, x1, y1, z0)] + sat[satIndex (cg, x0, y0, z1)] + sat[satIndex (cg, x0, y1, z0)] +
         sat[satIndex (cg, x1, y0, z0)] - sat[satIndex (cg, x0, y0, z0)];
}

/** \brief The search box of a voxel at \a v with truncation radius \a mu: the cells [lo, hi] (clamped to the grid)
 * that can hold a point within mu, and the voxel's own cell \a c0 (clamped into the box). False when the box misses
 * the grid. */
DSS_HD bool
searchBox (const float* v, float mu, const TSDFCellGridPOD& cg, int* lo, int* hi, int* c0)
{
  for (int a = 0; a < 3; ++a) {
    lo[a] = cellCoord (v[a] - mu, cg.lo[a], cg.inv);
    hi[a] = cellCoord (v[a] + mu, cg.lo[a], cg.inv);
    lo[a] = lo[a] < 0 ? 0 : lo[a];
    hi[a] = hi[a] >= cg.n[a] ? cg.n[a] - 1 : hi[a];
    if (lo[a] > hi[a])
      return false;
    c0[a] = cellCoord (v[a], cg.lo[a], cg.inv);
    c0[a] = c0[a] < lo[a] ? lo[a] : c0[a] > hi[a] ? hi[a] : c0[a];
  }
  return true;
}

/** \brief Visit the rows of cells of a search box that can still hold a point nearer than \a best_d2: calls
 * \a row (s, m, e) with the range sorted[s .. e) of each such row's points, sorted[m] being the first point of the
 * voxel's own z cell (m = s or e when that cell is outside the range); \a row tests them and lowers \a best_d2.
 *
 * \a offsets has num_cells + 1 entries (CSR: the points of cell c are sorted[offsets[c] .. offsets[c+1]), each
 * cell's points in ascending z), so the cells of one row along the cell grid's z are one contiguous range, sorted by
 * z. Rows (x, y cell columns) are visited in rings
 * of growing Chebyshev distance around the voxel's column; a row is skipped when its xy distance exceeds the best
 * distance so far, its z range is cut to the best distance, and the rings stop once the next ring is further than
 * the best point. The pruning is conservative (strict comparisons and a small margin) and only ever uses an upper
 * bound of the nearest distance, so the nearest point is found whatever the cell size, the visiting order or how
 * late \a row lowers \a best_d2. */
template <typename RowFn>
DSS_HD void
walkRows (const float* v, const TSDFCellGridPOD& cg, const int* offsets, const int* lo, const int* hi,
          const int* c0, float& best_d2, RowFn&& row)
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
        const float rz = sqrtf (best_d2 - dxy2) * 1.0001f + 1e-6f;
        int z0 = cellCoord (v[2] - rz, cg.lo[2], cg.inv), z1 = cellCoord (v[2] + rz, cg.lo[2], cg.inv);
        z0 = z0 < lo[2] ? lo[2] : z0;
        z1 = z1 > hi[2] ? hi[2] : z1;
        if (z0 > z1)
          continue;
        const int base = (cx * cg.n[1] + cy) * cg.n[2];
        const int s = offsets[base + z0], e = offsets[base + z1 + 1];
        if (s < e) {
          // first point of the voxel's own z cell (or the end the voxel lies beyond): the row's points before it
          // lie below the voxel
          const int cz = c0[2] < z0 ? z0 : c0[2] > z1 ? z1 + 1 : c0[2];
          row (s, offsets[base + cz], e);
        }
      }
    }
  }
}

/** \brief The first candidate of a voxel's search: the observed point of the pixel the voxel projects onto (\a pixel
 * from voxelSign, -1 for none), if it lies within \a mu (squared: \a mu2). Near a surface it is close to the nearest
 * point, so the search starts with a tight bound. Sets \a best_d2 and \a best_idx (pixel index; 0x7fffffff for
 * none: then a point at exactly mu with any pixel index still counts, as in the search). Any observed point is a
 * valid candidate, so the result stays the exact nearest point (ties: lowest pixel index). */
DSS_HD void
seedCandidate (const float* v, float mu2, const float* points, const float* depth, int pixel, float& best_d2,
               int& best_idx)
{
  best_d2 = mu2;
  best_idx = 0x7fffffff;
  if (pixel < 0 || !(depth[pixel] > 0.f))
    return;
  const float* p = points + 3 * static_cast<std::size_t> (pixel);
  const float d2 = dist2 (p[0] - v[0], p[1] - v[1], p[2] - v[2]);
  if (d2 <= mu2) {
    best_d2 = d2;
    best_idx = pixel;
  }
}

/** \brief Test one point against the best so far (squared distance, then the lowest pixel index). Returns
 * dz * dz, the point's squared height difference to \a v, a lower bound of its squared distance. */
DSS_HD float
testPoint (const float* v, const TSDFPoint& q, float& best_d2, int& best_idx)
{
  const float dz = q.z - v[2];
  const float d2 = dist2 (q.x - v[0], q.y - v[1], dz);
  if (d2 < best_d2 || (d2 == best_d2 && q.idx < best_idx)) {
    best_d2 = d2;
    best_idx = q.idx;
  }
  return dz * dz;
}

/** \brief The points sorted[s .. e) of one row (ascending z; sorted[m] the first of the voxel's own cell), one
 * thread: upwards from m until a point above the voxel is further in z alone than the best distance, then downwards
 * from m - 1 (all below the voxel) likewise. A point whose height difference alone exceeds the best distance cannot
 * win or tie (a float sum of squares is not below any of its terms), nor can any point beyond it. */
DSS_HD void
testRow (const float* v, const TSDFPoint* pts, int s, int m, int e, float& best_d2, int& best_idx)
{
  for (int p = m; p < e; ++p) {
    const TSDFPoint q = pts[p];
    const float dz2 = testPoint (v, q, best_d2, best_idx);
    if (dz2 > best_d2 && q.z > v[2])
      break;
  }
  for (int p = m - 1; p >= s; --p) {
    const float dz2 = testPoint (v, pts[p], best_d2, best_idx);
    if (dz2 > best_d2)
      break;
  }
}

/** \brief Nearest observed point to \a v within \a mu (ties: lowest pixel index), one thread: the seed candidate
 * (seedCandidate: \a points is the organised cloud, \a pixel the voxel's pixel or -1), then searchBox; with the
 * summed-area table \a sat of the cell counts (may be null) a voxel whose whole search box of cells is empty stops
 * there; then walkRows testing every point of a row in turn. Returns the pixel index of the nearest point or -1;
 * \a best_d2 is its squared distance. */
DSS_HD int
nearestPoint (const float* v, float mu, const TSDFCellGridPOD& cg, const int* offsets, const TSDFPoint* pts,
              const int* sat, const float* points, const float* depth, int pixel, float& best_d2)
{
  int lo[3], hi[3], c0[3];
  int best_idx;
  seedCandidate (v, mu * mu, points, depth, pixel, best_d2, best_idx);
  // no point in any cell the search could visit (most voxels of a scene or box grid): done in 8 loads
  if (!searchBox (v, mu, cg, lo, hi, c0) || (sat && pointsInCells (cg, sat, lo, hi) == 0))
    return best_idx == 0x7fffffff ? -1 : best_idx;
  walkRows (v, cg, offsets, lo, hi, c0, best_d2,
            [&] (int s, int m, int e) { testRow (v, pts, s, m, e, best_d2, best_idx); });
  return best_idx == 0x7fffffff ? -1 : best_idx;
}

/** \brief Write the channels of one voxel. \a found: a surface point \a q (world) within the truncation radius,
 * with colour \a rgb (3 bytes, may be null). out(c) = out[c * stride]. */
template <typename Store>
DSS_HD void
writeVoxel (const TSDFGridPOD& g, const TSDFParamsPOD& prm, const float* v, float sign, bool found,
            const float* q, const std::uint8_t* rgb, Store store)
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
