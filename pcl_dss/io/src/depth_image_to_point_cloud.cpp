/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/impl/depth_image_to_point_cloud.hpp>

#include <cmath>

namespace pcl {
namespace dss {

template class DepthImageToPointCloud<pcl::PointXYZ>;
template class DepthImageToPointCloud<pcl::PointXYZRGB>;
template class DepthImageToPointCloud<pcl::PointXYZRGBA>;

pcl::PointCloud<pcl::PointXYZRGB>::Ptr
frameToCloud (const RGBDFrame& frame, PointFrame point_frame)
{
  DepthImageToPointCloud<pcl::PointXYZRGB> d2c;
  d2c.setInputFrame (frame);
  d2c.setOutputFrame (point_frame);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  d2c.compute (*cloud);
  return cloud;
}

std::vector<Eigen::Vector3f>
frameToPoints (const RGBDFrame& frame, PointFrame point_frame, float max_depth)
{
  const std::size_t n = static_cast<std::size_t> (frame.camera.width) * frame.camera.height;
  if (frame.depth.size () != n || n == 0)
    throw InvalidInput ("[pcl::dss::frameToPoints] frame " + frame.name +
                        ": depth has not camera.width x camera.height values");
  if (!frame.camera.isValid ())
    throw InvalidInput ("[pcl::dss::frameToPoints] frame " + frame.name + ": invalid camera model");
  std::vector<float> xyz (3 * n);
  const std::size_t valid = depthToPoints (frame.depth.data (), frame.camera, point_frame, xyz.data (), max_depth);
  std::vector<Eigen::Vector3f> out;
  out.reserve (valid);
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite (xyz[3 * i]))
      out.emplace_back (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  return out;
}

} // namespace dss
} // namespace pcl
