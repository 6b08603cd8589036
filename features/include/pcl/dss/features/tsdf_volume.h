/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/half.h>
#include <pcl/dss/common/frame.h>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief How a voxel is encoded (DESIGN.md, "Directional TSDF"; docs/tsdf.md). */
enum class TSDFEncoding
{
  DIRECTIONAL = 0,            ///< [dx, dy, dz] to the nearest observed point (the paper's best): 3 channels
  PROJECTIVE_DIRECTIONAL = 1, ///< [dx, dy, dz] to the observed point on the voxel's own pixel ray: 3 channels
  SINGLE = 2,                 ///< Euclidean distance to the nearest observed point: 1 channel
  DIRECTIONAL_RGB = 3         ///< [dx, dy, dz, r, g, b], colour of the nearest point in [0, 1]: 6 channels
};

/** \brief Number of channels of \a e (3, 3, 1 or 6). */
int
numChannels (TSDFEncoding e);

/** \brief Name of an encoding: "directional", "projective", "single", "directional_rgb". */
std::string
encodingName (TSDFEncoding e);

/** \brief Parse an encoding name (as written by \ref encodingName); throws InvalidInput on an unknown one. */
TSDFEncoding
parseEncoding (const std::string& name);

/** \brief Where the TSDF is computed. */
enum class TSDFDevice
{
  CPU,
  CUDA
};

/** \brief One oriented voxel grid of a TSDF volume: voxel (i, j, k) has its centre at
 * origin + axes^T * ((i, j, k) + 0.5) .* voxel_size, in the frame of the points (the upright frame).
 */
struct TSDFGrid
{
  Eigen::Vector3f origin = Eigen::Vector3f::Zero ();       ///< minimum corner (m)
  Eigen::Matrix3f axes = Eigen::Matrix3f::Identity ();     ///< rows: unit axes of the grid in the upright frame
  Eigen::Vector3f voxel_size = Eigen::Vector3f::Constant (0.025f); ///< voxel edge along each axis (m)

  /** \brief An axis-aligned scene grid, optionally turned by the room yaw: the grid's x axis points at angle
   * \a room_yaw (radians, about +z) in the upright frame, and \a g's origin is given in that room frame. */
  static TSDFGrid
  fromVoxelGrid (const VoxelGrid& g, float room_yaw = 0.f);

  /** \brief The grid over \a box padded by \a padding (1.25 in the paper), \a dims voxels along its basis rows. */
  static TSDFGrid
  fromBox (const OrientedBox3D& box, float padding, const Eigen::Vector3i& dims);

  /** \brief World centre of voxel (i, j, k). */
  Eigen::Vector3f
  center (int i, int j, int k) const
  {
    return origin + axes.transpose () * Eigen::Vector3f ((i + 0.5f) * voxel_size.x (), (j + 0.5f) * voxel_size.y (),
                                                         (k + 0.5f) * voxel_size.z ());
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

using TSDFGridVector = std::vector<TSDFGrid, Eigen::aligned_allocator<TSDFGrid>>;

/** \brief A batch of TSDF volumes of equal size, laid out for the nets.
 *
 * Layout: [grid][channel][x][y][z], z fastest (VoxelGrid::index per channel). Values of the distance channels are
 * in voxel units of their own axis (metres / voxel_size along the channel's grid axis; the single-distance channel
 * uses the largest voxel edge), truncated at +-\a truncation (2 in the paper) and negative behind the observed
 * surface. Colour channels are in [0, 1]. Storage is float (\a data) or IEEE half (\a half_data, raw bits).
 */
struct TSDFVolume
{
  using Ptr = std::shared_ptr<TSDFVolume>;
  using ConstPtr = std::shared_ptr<const TSDFVolume>;

  TSDFEncoding encoding = TSDFEncoding::DIRECTIONAL; ///< what the channels mean
  int channels = 3;                                  ///< numChannels(encoding)
  Eigen::Vector3i dims = Eigen::Vector3i::Zero ();   ///< voxels along the grid axes (the same for every grid)
  float truncation = 2.f;                            ///< truncation (voxel units)
  bool half = false;                                 ///< storage in \a half_data instead of \a data
  TSDFGridVector grids;                              ///< one per volume of the batch
  std::vector<float> data;                           ///< float storage (when !half)
  std::vector<std::uint16_t> half_data;              ///< IEEE binary16 storage (when half)

  /** \brief Number of volumes. */
  std::size_t
  numGrids () const
  {
    return grids.size ();
  }

  /** \brief Voxels per volume. */
  std::size_t
  voxelsPerGrid () const
  {
    return static_cast<std::size_t> (dims.x ()) * dims.y () * dims.z ();
  }

  /** \brief Total number of values (grids x channels x voxels). */
  std::size_t
  size () const
  {
    return numGrids () * channels * voxelsPerGrid ();
  }

  /** \brief Linear index of (grid, channel, i, j, k). */
  std::size_t
  index (std::size_t grid, int channel, int i, int j, int k) const
  {
    return ((grid * channels + channel) * dims.x () + i) * static_cast<std::size_t> (dims.y ()) * dims.z () +
           static_cast<std::size_t> (j) * dims.z () + k;
  }

  /** \brief Value at a linear index as float (converted from half if needed). */
  float
  at (std::size_t linear) const;

  /** \brief Value of (grid, channel, i, j, k) as float. */
  float
  value (std::size_t grid, int channel, int i, int j, int k) const
  {
    return at (index (grid, channel, i, j, k));
  }

  /** \brief Metres per unit of \a channel of \a grid: the voxel edge along the channel's axis for the directional
   * channels, the largest voxel edge for the single distance, 1 for colour. value * unit = metres. */
  float
  metresPerUnit (std::size_t grid, int channel) const;

  /** \brief Allocate storage for \a n grids (sets the sizes; contents unspecified). */
  void
  resize (std::size_t n);

  /** \brief All values as float (a copy when half). */
  std::vector<float>
  toFloat () const;
};

/** \brief A voxel of a TSDF volume near the observed surface (see \ref nearSurfaceVoxels). */
struct TSDFSurfaceVoxel
{
  Eigen::Vector3f center = Eigen::Vector3f::Zero (); ///< world centre of the voxel (TSDFGrid::center)
  float magnitude = 0.f; ///< largest |value| over the distance channels (voxel units)
  bool behind = false;   ///< the last distance channel is negative: the voxel lies behind the observed surface

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

using TSDFSurfaceVoxelVector = std::vector<TSDFSurfaceVoxel, Eigen::aligned_allocator<TSDFSurfaceVoxel>>;

/** \brief The voxels of volume \a grid of \a vol with at least one distance channel (the first one for SINGLE, the
 * first three otherwise; colour channels are ignored) below \a threshold in absolute value (pass vol.truncation for
 * "a surface point within the truncation distance"), in index order (x slowest, z fastest). NaN values count as not
 * near. Throws InvalidInput if \a grid is out of range. */
TSDFSurfaceVoxelVector
nearSurfaceVoxels (const TSDFVolume& vol, std::size_t grid, float threshold);

/** \brief Write \a vol to \a path in the .tsdf format (docs/tsdf.md), atomically (temporary name, then rename).
 * Throws IOError. */
void
saveTSDFVolume (const std::string& path, const TSDFVolume& vol);

/** \brief Read a .tsdf file written by \ref saveTSDFVolume. Throws IOError on a malformed or truncated file. */
TSDFVolume
loadTSDFVolume (const std::string& path);

/** \brief Parse .tsdf content from memory (what \ref loadTSDFVolume does after reading the file); \a name is used in
 * error messages. Throws IOError. */
TSDFVolume
parseTSDFVolume (const std::uint8_t* bytes, std::size_t size, const std::string& name = "<memory>");

/** \brief Write one volume of \a vol as a NumPy .npy array (float32, shape channels x X x Y x Z), atomically. */
void
saveTSDFNpy (const std::string& path, const TSDFVolume& vol, std::size_t grid = 0);

} // namespace dss
} // namespace pcl
