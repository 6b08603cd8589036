/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/frame.h>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief What \ref loadSUNRGBDFrame reads. */
struct SUNRGBDReadOptions
{
  float max_depth = 8.f;        ///< depths beyond this (m) become missing (DESIGN.md: ignore > 8 m)
  bool clamp_far_depth = false; ///< true: depths beyond max_depth become max_depth instead (toolbox read3dPoints)
  bool load_color = true;       ///< read image/*.jpg|png (a frame without image/ is accepted; rgb stays empty)
  bool load_boxes = true;       ///< read annotation3Dfinal/index.json when present
  bool require_boxes = false;   ///< throw IOError if annotation3Dfinal/index.json is absent
};

/** \brief Load one SUN RGB-D frame folder (depth/, image/, intrinsics.txt, extrinsics/, scene.txt,
 * annotation3Dfinal/index.json); see docs/io.md.
 *
 * camera: K from intrinsics.txt, width/height of the depth image, Rtilt from the newest extrinsics file
 * (identity if extrinsics/ is absent), pixel_offset = 1 (toolbox convention). Colour of another size than the depth
 * is kept as it is (DepthImageToPointCloud registers it by scaling pixel coordinates). Boxes are amodal, in the
 * upright frame, computed as the SUN RGB-D toolbox does; names map to labels with classLabel() (other objects keep
 * label 0 and their name). \a frame.name is the folder's last component.
 * \throws IOError naming the file and the problem (missing, unreadable, malformed).
 */
RGBDFrame
loadSUNRGBDFrame (const std::string& folder, const SUNRGBDReadOptions& options = {});

/** \brief How \ref saveSUNRGBDFrame writes colour. */
struct SUNRGBDWriteOptions
{
  bool color_png = true; ///< true: image/<name>.png (lossless); false: image/<name>.jpg like real SUN frames
  int jpeg_quality = 95; ///< JPEG quality when color_png is false
};

/** \brief Write \a frame in the SUN RGB-D layout, atomically (a temporary sibling folder, then rename; an existing
 * \a folder is replaced; missing parent folders are created). Files: depth/<name>.png (mm, 3-bit rotation),
 * image/<name>.png|jpg (when rgb is present), intrinsics.txt, extrinsics/00000000000000.txt (E = inverse of the
 * Rtilt formula, translation 0), scene.txt (when scene_type is set), annotation3Dfinal/index.json (the boxes as
 * toolbox polygons; always written, possibly with no objects). Numbers are written so that floats read back exactly.
 * \throws InvalidInput for an inconsistent frame (sizes, invalid camera, non-finite box), IOError if writing fails.
 */
void
saveSUNRGBDFrame (const RGBDFrame& frame, const std::string& folder, const SUNRGBDWriteOptions& options = {});

/** \brief Frame folders below \a dataset_root (recursively: every folder holding intrinsics.txt and depth/), sorted.
 * \throws IOError if \a dataset_root is not a folder. */
std::vector<std::string>
listSUNRGBDFrames (const std::string& dataset_root);

/** \brief Check that the intrinsics of \a camera fit its image size (camera.width x camera.height): focal lengths
 * between 0.1 and 10 times the larger side (a field of view of about 6 to 160 degrees), fx / fy within [0.5, 2], the
 * principal point in the central half of the image (|cx - w/2| <= w/4, the same for cy). Intrinsics of another
 * image size (a depth image downsampled with full-size K) or a typo fail here instead of giving a wrong cloud.
 * \throws InvalidInput naming \a source, the values and the rule. */
void
checkIntrinsicsForImage (const CameraModel& camera, const std::string& source);

/** \brief Check that a colour image of \a color_width x \a color_height can be registered to a depth image of
 * \a depth_width x \a depth_height: the same size, or another resolution of the same aspect ratio (within a pixel),
 * which DepthImageToPointCloud registers by scaling pixel coordinates. \throws IOError naming \a color_source. */
void
checkColorRegistration (int color_width, int color_height, int depth_width, int depth_height,
                        const std::string& color_source, const std::string& depth_source);

// ----------------------------------------------------------------------------------------------------------------
// Buffer-level parsers (used by the loader; fuzzed). \a source names the file in error messages.

/** \brief Parse intrinsics.txt: 9 numbers, K row-major as written. \throws IOError (non-numeric, count != 9,
 * non-finite, fx/fy <= 0, a skew K(0,1) != 0: the cameras and the back-projection here have none). */
Eigen::Matrix3f
parseSUNRGBDIntrinsics (const std::string& text, const std::string& source = "intrinsics.txt");

/** \brief Parse an extrinsics file: 12 numbers, a 3x4 matrix [E | t] row-major; returns the 3x3 block E.
 * \throws IOError (non-numeric, count != 12, non-finite, E not a rotation within 1e-2). */
Eigen::Matrix3f
parseSUNRGBDExtrinsics (const std::string& text, const std::string& source = "extrinsics.txt");

/** \brief Parse annotation3Dfinal/index.json into upright-frame boxes, as the toolbox's readframeSUNRGBD.m: null
 * objects and objects without a polygon are skipped, and so are "wall", "floor" and "ceiling"; a name "class:detail"
 * keeps the class part. Polygons with more than 4 corners use the first 4.
 * \throws IOError (empty file, malformed JSON, no "objects" array, polygon with fewer than 4 X/Z or without
 * Ymin/Ymax, non-numeric values, degenerate box, more than 10000 objects). */
OrientedBox3DVector
parseSUNRGBDAnnotation (const std::string& json_text, const std::string& source = "index.json");

/** \brief The toolbox's box from one polygon (readframeSUNRGBD.m): floor corners (X[i], Z[i]) and height range
 * [Ymin, Ymax] in the tilt-corrected camera-like frame (y down) -> upright box: basis rows = unit edges 1->2 and
 * 2->3 (as they come, no handedness fix, like the toolbox), half sizes = half edge lengths and (Ymax - Ymin) / 2,
 * centre = middle of the diagonal 1-3, z in [-Ymax, -Ymin]. A polygon whose edges are not perpendicular (within
 * 1e-3) gets its second axis made perpendicular to the first (Gram-Schmidt).
 * \throws InvalidInput for a degenerate polygon (zero-length edge, non-finite value). */
OrientedBox3D
boxFromSUNRGBDPolygon (const float X[4], const float Z[4], float ymin, float ymax);

/** \brief The inverse of \ref boxFromSUNRGBDPolygon (what the writer stores): \a X, \a Z get the floor corners
 * c - a - b, c + a - b, c + a + b, c - a + b (a, b = basis rows 0, 1 times the half sizes), so that reading them back
 * gives the same basis. */
void
sunrgbdPolygonFromBox (const OrientedBox3D& box, double X[4], double Z[4], double& ymin, double& ymax);

/** \brief Serialise boxes as an annotation3Dfinal/index.json document (what saveSUNRGBDFrame writes). */
std::string
formatSUNRGBDAnnotation (const OrientedBox3DVector& boxes, const std::string& frame_name);

} // namespace dss
} // namespace pcl
