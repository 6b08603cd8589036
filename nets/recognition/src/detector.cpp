/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/recognition/detector.h>
#include <pcl/dss/recognition/impl/detector.hpp>
#include <pcl/point_types.h>

PCL_INSTANTIATE_Detector (pcl::PointXYZRGB) PCL_INSTANTIATE_Detector (pcl::PointXYZRGBA)
