/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Private to pcl_dss_common: the per-box data the IoU kernels share (iou.cpp, nms.cpp). Not installed.
 */
#pragma once

#include <pcl/dss/common/box.h>

#include <string>

namespace pcl {
namespace dss {
namespace detail {

/** \brief A gravity-aligned box prepared for IoU: footprint in double, bounds, bounding circle, volume. */
struct BoxGeometry
{
  double fp[8];                 ///< footprint x0 y0 x1 y1 ... counter-clockwise
  double xmin, xmax, ymin, ymax; ///< footprint bounds
  double zmin, zmax;            ///< vertical extent
  double cx, cy, radius;        ///< bounding circle of the footprint
  double ux, uy, vx, vy;        ///< the two horizontal unit axes (exactly x and y when axis_aligned)
  double hx, hy;                ///< half extents along them
  double area;                  ///< footprint area (shoelace of fp)
  double volume;                ///< area * (zmax - zmin)
  bool axis_aligned;            ///< footprint == its bounds (yaw a multiple of 90 degrees)
};

/** \brief Checks that \a b is usable for IoU (finite, half sizes >= 0, gravity-aligned within 1e-3); throws
 * InvalidInput naming \a where and \a index otherwise. */
void
checkBoxForIoU (const OrientedBox3D& b, const char* where, long index);

/** \brief Prepares \a b (no checks). */
BoxGeometry
makeGeometry (const OrientedBox3D& b);

/** \brief Intersection volume of two prepared boxes: rejection tests, axis-aligned fast path, else clipping.
 * The argument order does not change the result (bit for bit). */
double
intersectionVolume (const BoxGeometry& a, const BoxGeometry& b);

/** \brief IoU of two prepared boxes, in [0, 1]; 0 if the union is empty. Symmetric bit for bit. */
double
iou (const BoxGeometry& a, const BoxGeometry& b);

} // namespace detail
} // namespace dss
} // namespace pcl
