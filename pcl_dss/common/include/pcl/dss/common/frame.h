/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief One RGB-D frame in plain arrays: what the synthetic generator renders, the SUN RGB-D reader returns and
 * the GPU trainers consume (no PCL, no OpenCV).
 */
struct RGBDFrame
{
  std::string name;                  ///< frame name (folder name for SUN RGB-D layout)
  CameraModel camera;                ///< intrinsics of the depth image, Rtilt; camera.width/height = depth size
  std::vector<float> depth;          ///< metres, row-major camera.width x camera.height; 0 = missing
  int color_width = 0, color_height = 0;
  std::vector<std::uint8_t> rgb;     ///< 8-bit RGB, interleaved, color_width x color_height (may be empty)
  OrientedBox3DVector boxes;         ///< amodal ground truth in the upright frame (may be empty)
  std::string scene_type;            ///< e.g. "office" (scene.txt), may be empty

  /** \brief Depth at pixel (u, v) (no bounds check). */
  float
  depthAt (int u, int v) const
  {
    return depth[static_cast<std::size_t> (v) * camera.width + u];
  }

  /** \brief True if colour is present and has the depth image's size. */
  bool
  colorRegistered () const
  {
    return !rgb.empty () && color_width == camera.width && color_height == camera.height;
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief A regular voxel grid in the upright (or room) frame: voxel (i, j, k) has its centre at
 * origin + (i + 0.5, j + 0.5, k + 0.5) * voxel_size. Storage: see \ref index.
 */
struct VoxelGrid
{
  Eigen::Vector3f origin = Eigen::Vector3f::Zero (); ///< minimum corner (m)
  float voxel_size = 0.025f;                          ///< edge length (m)
  Eigen::Vector3i dims = Eigen::Vector3i::Zero ();    ///< voxels along x, y, z

  /** \brief The paper's scene volume: x in [-2.6, 2.6], y in [0.4, 5.6], z in [-1.5, 1.0] at 2.5 cm: 208x208x100. */
  static VoxelGrid
  sceneDefault ()
  {
    VoxelGrid g;
    g.origin = Eigen::Vector3f (-2.6f, 0.4f, -1.5f);
    g.voxel_size = 0.025f;
    g.dims = Eigen::Vector3i (208, 208, 100);
    return g;
  }

  std::size_t
  numVoxels () const
  {
    return static_cast<std::size_t> (dims.x ()) * dims.y () * dims.z ();
  }

  /** \brief Centre of voxel (i, j, k). */
  Eigen::Vector3f
  center (int i, int j, int k) const
  {
    return origin + voxel_size * Eigen::Vector3f (i + 0.5f, j + 0.5f, k + 0.5f);
  }

  /** \brief Linear index of voxel (i, j, k), layout [x][y][z] with z fastest (the nets' D x H x W = X x Y x Z). */
  std::size_t
  index (int i, int j, int k) const
  {
    return (static_cast<std::size_t> (i) * dims.y () + j) * dims.z () + k;
  }

  bool
  isValid () const
  {
    return origin.allFinite () && voxel_size > 0.f && (dims.array () > 0).all ();
  }
};

} // namespace dss
} // namespace pcl
