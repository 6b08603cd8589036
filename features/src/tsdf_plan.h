/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Host-side set-up shared by the CPU core and the CUDA wrapper (private to the features libraries).
 */
#pragma once

#include "tsdf_kernel.h"

#include <pcl/dss/features/tsdf_core.h>

#include <vector>

namespace pcl {
namespace dss {
namespace detail {

/** \brief Validated, flattened inputs of one TSDF call. */
struct TSDFPlan
{
  std::vector<TSDFGridPOD> grids;
  TSDFCameraPOD camera;
  TSDFParamsPOD params;
  TSDFCellGridPOD cells;
  std::size_t num_cells = 0;
  std::size_t voxels_per_grid = 0;
};

/** \brief Validate (throws InvalidInput naming \a where) and flatten. The cell grid covers the union of the grids'
 * bounds grown by their truncation radius; its cell edge is opt.cell_fraction (0: kAutoCellFraction, or
 * kAutoCellFractionCudaBoxes for a \a cuda call with kAutoCellFractionGrids grids or more) x the median truncation
 * radius (grown if there would be more than 2^24 cells). Points outside it cannot be within the truncation radius of
 * any voxel. \a cuda also resolves TSDFCudaSearch::AUTO (params.zorder). */
TSDFPlan
makeTSDFPlan (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt,
              const char* where, bool scan_points = true, bool cuda = false);

/** \brief Summed-area table of the cell counts (satIndex layout) from the CSR offsets \a cell_start into \a sat
 * (resized), on \a threads OpenMP threads (0 = default). */
void
cellCountTable (const TSDFCellGridPOD& cg, const std::vector<int>& cell_start, int threads, std::vector<int>& sat);

/** \brief Throws InvalidInput unless the frame has at least one finite point. */
void
checkHasValidPoint (const TSDFFrame& frame, const char* where);

/** \brief validateTSDFInput without the scan of the points (for frames already on the device). */
void
validateTSDFInputNoScan (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                         const TSDFOptions& opt, const char* where);

/** \brief Fill the output's metadata and allocate its storage. */
void
prepareTSDFVolume (const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt,
                   TSDFVolume& out);

/** \brief Cell of a world point, or -1 when outside the cell grid or not finite. */
inline long long
pointCell (const float* p, const TSDFCellGridPOD& cg)
{
  if (!(std::isfinite (p[0]) && std::isfinite (p[1]) && std::isfinite (p[2])))
    return -1;
  int c[3];
  for (int a = 0; a < 3; ++a) {
    const float f = floorf ((p[a] - cg.lo[a]) * cg.inv);
    if (!(f >= 0.f && f < static_cast<float> (cg.n[a])))
      return -1;
    c[a] = static_cast<int> (f);
  }
  return (static_cast<long long> (c[0]) * cg.n[1] + c[1]) * cg.n[2] + c[2];
}

} // namespace detail
} // namespace dss
} // namespace pcl
