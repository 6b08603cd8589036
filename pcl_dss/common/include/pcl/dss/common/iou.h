/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>

#include <Eigen/Core>

#include <vector>

namespace pcl {
namespace dss {

/** \brief Area of the intersection of two convex polygons (counter-clockwise vertices), by Sutherland-Hodgman
 * clipping in double precision. */
double
convexIntersectionArea (const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

/** \brief Exact 3D IoU of two gravity-aligned boxes: intersection area of the rotated footprints times the overlap
 * in z, over v1 + v2 - intersection. Symmetric, in [0, 1]; 0 when the union is empty (two degenerate boxes). */
float
iou3d (const OrientedBox3D& a, const OrientedBox3D& b);

/** \brief Intersection volume of two gravity-aligned boxes (m^3). */
double
intersectionVolume (const OrientedBox3D& a, const OrientedBox3D& b);

/** \brief IoU of every box in \a a with every box in \a b: a.size() x b.size(), row-major.
 * Uses bounding-circle rejection and an axis-aligned fast path; \a threads <= 0 uses all cores (OpenMP). */
Eigen::MatrixXf
iou3dMatrix (const std::vector<OrientedBox3D>& a, const std::vector<OrientedBox3D>& b, int threads = 0);

} // namespace dss
} // namespace pcl
