/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/frame.h>
#include <pcl/dss/features/tsdf_volume.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace pcl {
namespace dss {

/** \brief The observed frame the TSDF is computed from, in plain arrays (no PCL).
 *
 * \a points is organised: one xyz triple per depth pixel (row-major, camera.width x camera.height), in the frame
 * the grids are given in (the upright frame), NaN where depth is missing. The observed depth of a pixel is the
 * camera-frame z of its point. \a world_to_camera maps those points into the camera frame of \a camera (x right,
 * y down, z forward): for upright points it is camera.cameraToUpright()^T with zero translation.
 */
struct TSDFFrame
{
  const float* points = nullptr;     ///< 3 floats per pixel, organised, NaN = missing
  const std::uint8_t* rgb = nullptr; ///< optional 3 bytes per pixel (needed by DIRECTIONAL_RGB)
  CameraModel camera;                ///< intrinsics and image size (pixel_offset honoured)
  Eigen::Matrix3f world_to_camera = Eigen::Matrix3f::Identity (); ///< rotation points -> camera frame
  Eigen::Vector3f world_to_camera_t = Eigen::Vector3f::Zero ();   ///< translation points -> camera frame

  /** \brief Number of pixels (= points). */
  std::size_t
  numPixels () const
  {
    return static_cast<std::size_t> (camera.width) * camera.height;
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Nearest-point search of the CUDA TSDF (TSDFOptions::cuda_search).
 *
 * ROWS: the CPU's row-wise search. Z_ORDER: the points of every cell sorted by z (one radix sort), each row scanned
 * outwards from the voxel's height and the voxel's own pixel's point tried first (nearestPointZ): fewer point tests,
 * a sort more to build the cells. AUTO: Z_ORDER for batches of boxes (kAutoCellFractionGrids grids or more), ROWS
 * for a scene grid: the faster one for each (docs/tsdf.md). */
enum class TSDFCudaSearch
{
  AUTO,
  ROWS,
  Z_ORDER
};

/** \brief Options of a TSDF computation. */
struct TSDFOptions
{
  TSDFEncoding encoding = TSDFEncoding::DIRECTIONAL; ///< channels to compute
  float truncation = 2.f;                            ///< truncation in voxels (the paper: 2 x voxel size)
  bool half = false;                                 ///< store IEEE half instead of float
  int threads = 0;                                   ///< CPU threads (0 = OpenMP default)
  /** Edge of the cells that bucket the points, as a fraction of the median truncation radius of the grids (a
   * speed knob in [0.05, 4]: the result is the exact nearest point whatever its value; see docs/tsdf.md). 0, the
   * default, picks it: kAutoCellFraction, except kAutoCellFractionCudaBoxes for a CUDA call with
   * kAutoCellFractionGrids grids or more (proposal boxes: their sizes spread widely and finer cells suit the small
   * ones on the GPU; the CPU is faster with the coarser cells). */
  float cell_fraction = 0.f;
  /** CUDA only (the CPU always searches row-wise). Same result whichever is used. */
  TSDFCudaSearch cuda_search = TSDFCudaSearch::AUTO;
};

/** \brief TSDFOptions::cell_fraction = 0: the fraction of the CPU, and of the GPU for a few grids (the CPU is faster
 * with these coarser cells than with kAutoCellFractionCudaBoxes, even on boxes: docs/tsdf.md). */
constexpr float kAutoCellFraction = 0.5f;
/** \brief TSDFOptions::cell_fraction = 0: the fraction of the GPU from kAutoCellFractionGrids grids on (faster there
 * than kAutoCellFraction: docs/tsdf.md). */
constexpr float kAutoCellFractionCudaBoxes = 0.25f;
/** \brief The number of grids from which a CUDA call counts as a batch of boxes (TSDFOptions::cell_fraction and
 * TSDFCudaSearch::AUTO). */
constexpr std::size_t kAutoCellFractionGrids = 64;

/** \brief Largest number of grids in one call (the RPN gives 2000 proposals). */
constexpr std::size_t kMaxTSDFGrids = 100000;
/** \brief Largest number of voxels along one grid axis. */
constexpr int kMaxTSDFDim = 2048;

/** \brief Check a frame, grids and options; throws InvalidInput naming the problem (empty or all-NaN cloud,
 * bad camera, grid with a non-positive or non-finite voxel size, non-orthonormal axes, dims out of range, too
 * many values, bad truncation, DIRECTIONAL_RGB without colour). \a where names the caller in the message. */
void
validateTSDFInput (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                   const TSDFOptions& opt, const char* where);

/** \brief Grids for oriented boxes: each box padded by \a padding, \a dims voxels along its basis rows. Throws
 * InvalidInput (with the box's index) for a box with a NaN/inf value, a non-positive half size, a basis that is not
 * orthonormal, or a non-positive/non-finite padding. */
TSDFGridVector
gridsFromBoxes (const OrientedBox3DVector& boxes, float padding, const Eigen::Vector3i& dims);

/** \brief Scratch memory of the TSDF, kept between calls: the CPU's (each pixel's depth and cell, the bucketed
 * points, the cell offsets and their summed-area table: tens of MB for the scene grid) and, once a CUDA overload has
 * used it, a TSDFCudaContext (the device buffers).
 *
 * A loop over frames that passes the same workspace to computeTSDF does not allocate that memory and fault it in
 * again on every call (a large share of a scene grid's time on a small machine: docs/tsdf.md); computeTSDFCuda with a
 * workspace does not create a CUDA context and its device buffers on every call. Not shared between threads: one
 * workspace per thread. Copies start empty (the buffers are scratch, not state), so an object that holds one (such as
 * TSDFEstimation) stays copyable. */
class TSDFWorkspace
{
public:
  TSDFWorkspace ();
  ~TSDFWorkspace ();
  TSDFWorkspace (const TSDFWorkspace&);
  TSDFWorkspace&
  operator= (const TSDFWorkspace&);
  TSDFWorkspace (TSDFWorkspace&&) noexcept;
  TSDFWorkspace&
  operator= (TSDFWorkspace&&) noexcept;

  /** \brief Bytes of host scratch memory held (capacity; the device buffers are not counted). */
  std::size_t
  capacityBytes () const;

  /** \brief Free the scratch memory, the device context's included (the next call allocates it again). */
  void
  release ();

  /** \brief The buffers (defined by the library only). */
  struct Buffers;
  Buffers&
  buffers ();

  /** \brief The device context of the CUDA overloads (a TSDFCudaContext, type-erased so that this CPU library does not
   * depend on the CUDA one; null until first used). Copies start without one. */
  std::shared_ptr<void>&
  deviceContext ()
  {
    return device_;
  }

private:
  std::unique_ptr<Buffers> buf_;
  std::shared_ptr<void> device_;
};

/** \brief The CPU TSDF (exact nearest point through a uniform cell grid, OpenMP over voxels).
 *
 * Per voxel: the nearest observed point within the truncation radius mu = truncation x largest voxel edge (ties:
 * lowest pixel index); channels as documented in TSDFVolume; sign -1 where the voxel centre projects onto a pixel
 * whose observed depth is smaller than the voxel's camera depth, +1 otherwise (in front, outside the image or
 * missing depth). No point within mu: all distance channels +-truncation, colour 0.
 * \throws InvalidInput (see validateTSDFInput)
 */
void
computeTSDF (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt,
             TSDFVolume& out);

/** \brief computeTSDF with the scratch memory of \a workspace (reused from the previous call; same result). */
void
computeTSDF (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt,
             TSDFVolume& out, TSDFWorkspace& workspace);

/** \brief Fit pinhole intrinsics to an organised cloud in the camera frame (least squares on u = fx x/z + cx and
 * v = fy y/z + cy over the valid points, pixel_offset 0), for clouds that come without a camera (PCD). Throws
 * InvalidInput if fewer than 16 valid points or a degenerate fit. */
CameraModel
estimateCameraFromOrganized (const float* xyz, int width, int height);

} // namespace dss
} // namespace pcl
