/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/frame.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace pcl {
namespace dss {

// ----------------------------------------------------------------------------------------------------------------
// Detections / proposals as JSON (schema: docs/io.md). All writers are atomic (temp file + rename).

/** \brief The content of a detections JSON file. */
struct DetectionsFile
{
  std::string frame;               ///< frame name
  std::string kind = "detections"; ///< "detections", "proposals" or "ground_truth"
  OrientedBox3DVector boxes;       ///< boxes in the upright frame
};

/** \brief Write \a boxes of frame \a frame_name as JSON to \a path (atomic). \a kind: "detections",
 * "proposals" or "ground_truth". \throws InvalidInput for a non-finite box, IOError if writing fails. */
void
writeDetectionsJSON (const std::string& path, const std::string& frame_name, const OrientedBox3DVector& boxes,
                     const std::string& kind = "detections");

/** \brief The JSON text \ref writeDetectionsJSON writes. */
std::string
formatDetectionsJSON (const std::string& frame_name, const OrientedBox3DVector& boxes,
                      const std::string& kind = "detections");

/** \brief Read a detections JSON file. \throws IOError (missing file, malformed JSON, schema violation). */
DetectionsFile
readDetectionsJSON (const std::string& path);

/** \brief Parse a detections JSON document from a buffer; \a source names it in error messages. The basis is
 * taken as written when present (rows re-orthonormalised check: must be orthonormal within 1e-3), else built
 * from yaw. \throws IOError. */
DetectionsFile
parseDetectionsJSON (const std::string& text, const std::string& source = "detections.json");

// ----------------------------------------------------------------------------------------------------------------
// Clouds

/** \brief Write a cloud as binary PCD (atomic). \throws IOError. */
void
writeCloudPCD (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud);
/** \brief Write a cloud as binary PCD (atomic). \throws IOError. */
void
writeCloudPCD (const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud);
/** \brief Write a cloud as binary PCD (atomic). \throws IOError. */
void
writeCloudPCD (const std::string& path, const pcl::PointCloud<pcl::PointXYZRGBA>& cloud);

/** \brief Write the finite points of a cloud as binary little-endian PLY with per-vertex colour (atomic). */
void
writeCloudPLY (const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud);
/** \brief Write the finite points of a cloud as binary little-endian PLY (white vertices; atomic). */
void
writeCloudPLY (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud);

// ----------------------------------------------------------------------------------------------------------------
// Pictures

/** \brief A distinct RGB colour per class label (0 = grey), the same in every picture. */
std::array<std::uint8_t, 3>
classColor (int label);

/** \brief Write boxes as an ASCII PLY wireframe: 8 vertices + 12 edges per box, vertices and edges coloured by
 * classColor(label) (atomic). Corner order as OrientedBox3D::corners(). */
void
writeBoxesPLY (const std::string& path, const OrientedBox3DVector& boxes);

/** \brief Options of the pictures. */
struct RenderOptions
{
  int thickness = 2;        ///< line width in pixels
  bool draw_labels = true;  ///< class name (+ score) next to each box
  float min_score = -1e30f; ///< boxes below this score are not drawn
  // bird's-eye only
  float pixels_per_metre = 100.f;                         ///< scale of the bird's-eye view
  Eigen::Vector2f xy_min = Eigen::Vector2f (-2.6f, 0.4f); ///< upright-frame window (m), DSS scene volume
  Eigen::Vector2f xy_max = Eigen::Vector2f (2.6f, 5.6f);
};

/** \brief The colour image of \a frame (grey depth if it has none) with \a boxes (upright frame) projected through
 * its camera, coloured by class; \a ground_truth (optional) drawn in thin white. Returns a BGR cv::Mat. */
cv::Mat
renderOverlay (const RGBDFrame& frame, const OrientedBox3DVector& boxes,
               const OrientedBox3DVector* ground_truth = nullptr, const RenderOptions& options = {});

/** \brief renderOverlay() written as PNG (atomic). \throws IOError. */
void
writeOverlayPNG (const std::string& path, const RGBDFrame& frame, const OrientedBox3DVector& boxes,
                 const OrientedBox3DVector* ground_truth = nullptr, const RenderOptions& options = {});

/** \brief Bird's-eye view (looking down -z) of the upright-frame \a points (grey dots, brighter = higher) with
 * box footprints coloured by class, ground truth in white. Image x = upright x, image up = upright +y.
 * Returns a BGR cv::Mat of (xy_max - xy_min) * pixels_per_metre pixels. */
cv::Mat
renderBirdsEye (const pcl::PointCloud<pcl::PointXYZRGB>& points, const OrientedBox3DVector& boxes,
                const OrientedBox3DVector* ground_truth = nullptr, const RenderOptions& options = {});

/** \brief renderBirdsEye() written as PNG (atomic). \throws IOError. */
void
writeBirdsEyePNG (const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& points,
                  const OrientedBox3DVector& boxes, const OrientedBox3DVector* ground_truth = nullptr,
                  const RenderOptions& options = {});

/** \brief Write any BGR/grey cv::Mat as PNG (atomic). \throws IOError. */
void
writePNG (const std::string& path, const cv::Mat& image);

} // namespace dss
} // namespace pcl
