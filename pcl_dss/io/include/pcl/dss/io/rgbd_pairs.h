/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/frame.h>
#include <pcl/dss/io/image.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief NYU Depth v2 depth-camera intrinsics (the NYU toolbox's camera_params.m), 640 x 480, pixel_offset 0. */
CameraModel
nyuDepthCamera ();

/** \brief TUM RGB-D default intrinsics (fx = fy = 525, cx = 319.5, cy = 239.5), 640 x 480, pixel_offset 0. */
CameraModel
tumDefaultCamera ();

/** \brief Parse a binary PGM (P5, maxval < 65536) holding NYU raw Kinect disparity. 16-bit samples are read
 * little-endian (as NYU's files are, despite the PGM spec); depth m = 351.3 / (1092.5 - d); d >= 2047 (invalid)
 * or d >= 1092.5 -> 0 (missing). 8-bit PGMs are rejected. \throws IOError naming \a source and the problem. */
DepthImage
parseNYUDepthPGM (const std::string& buffer, const std::string& source = "depth.pgm");

/** \brief Load a NYU raw depth PGM from a file (see \ref parseNYUDepthPGM). */
DepthImage
loadNYUDepthPGM (const std::string& path);

/** \brief Load a NYU raw pair: depth PGM + colour (PPM/PNG/JPEG) of the same size.
 * camera = \a camera if it has intrinsics (fx, fy > 0; its size is set from the depth), else nyuDepthCamera() (then
 * the depth must be 640 x 480). The raw colour is not
 * registered to the depth in NYU's raw dumps; it is stored as is. \throws IOError (missing/malformed file,
 * depth and colour of different sizes). */
RGBDFrame
loadNYUFrame (const std::string& depth_path, const std::string& color_path,
              const CameraModel& camera = CameraModel ());

/** \brief Load a TUM RGB-D pair: depth PNG (uint16 / 5000 = m) + colour PNG of the same size, with \a camera
 * (tumDefaultCamera() when \a camera has no intrinsics, i.e. fx or fy <= 0; the size is set from the depth image).
 * \throws IOError (missing/malformed file, different sizes). */
RGBDFrame
loadTUMFrame (const std::string& depth_path, const std::string& color_path,
              const CameraModel& camera = CameraModel ());

/** \brief What \ref parsePCDHeader found in a PCD header. */
struct PCDHeaderInfo
{
  std::vector<std::string> fields; ///< field names
  std::vector<int> sizes;          ///< bytes per element of each field
  std::vector<char> types;         ///< 'I', 'U' or 'F'
  std::vector<int> counts;         ///< elements per field
  std::size_t width = 0, height = 1, points = 0;
  std::string data;                ///< "ascii", "binary" or "binary_compressed"
  std::size_t header_bytes = 0;    ///< offset of the data section
  std::size_t point_bytes = 0;     ///< bytes per point (sum of size x count)
};

/** \brief Validate a PCD file held in \a buffer before PCL reads it (PCL 1.13's reader crashes on some malformed
 * files): header keys and their consistency (FIELDS/SIZE/TYPE/COUNT lengths, WIDTH x HEIGHT = POINTS), and that the
 * binary / binary_compressed data is as long as the header says. \throws IOError naming \a source and the problem. */
PCDHeaderInfo
parsePCDHeader (const std::string& buffer, const std::string& source = "cloud.pcd");

/** \brief Load a PCD file (any PCL encoding: ascii, binary, binary_compressed; organised or not) as XYZRGB. Fields
 * without rgb/rgba get white. \throws IOError (missing file, malformed header/data, no x/y/z fields). */
pcl::PointCloud<pcl::PointXYZRGB>::Ptr
loadPCD (const std::string& path);

} // namespace dss
} // namespace pcl
