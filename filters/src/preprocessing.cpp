/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/impl/preprocessing.hpp>
#include <pcl/dss/filters/preprocessing.h>

#include <pcl/point_types.h>

PCL_INSTANTIATE_Preprocessing (pcl::PointXYZ) PCL_INSTANTIATE_Preprocessing (pcl::PointXYZRGB)
    PCL_INSTANTIATE_Preprocessing (pcl::PointXYZRGBA)
