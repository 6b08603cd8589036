/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The PCL layer of 3D Selective Search: PCL's organised algorithms give the planar segmentation that the PCL-free
 * core (selective_search_core.cpp) starts from.
 */
#include <pcl/dss/segmentation/impl/selective_search_3d.hpp>
#include <pcl/dss/segmentation/selective_search_3d.h>

#include <pcl/dss/common/error.h>

#include <pcl/features/integral_image_normal.h>
#include <pcl/segmentation/euclidean_cluster_comparator.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace pcl {
namespace dss {

namespace {

constexpr float kDeg = 3.14159265358979323846f / 180.f;

using CloudXYZ = pcl::PointCloud<pcl::PointXYZ>;

/** The frame's points in the camera-like frame (x right, y down, z forward) of the organised PCL algorithms:
 * (x, -z, y). */
CloudXYZ::Ptr
cameraLikeCloud (const SelectiveSearchFrame& frame)
{
  auto cam = pcl::make_shared<CloudXYZ> ();
  cam->resize (frame.size ());
  cam->width = static_cast<std::uint32_t> (frame.width);
  cam->height = static_cast<std::uint32_t> (frame.height);
  cam->is_dense = false;
  for (std::size_t i = 0; i < frame.size (); ++i) {
    const float* p = frame.xyz + 3 * i;
    auto& q = (*cam)[i];
    q.x = p[0];
    q.y = -p[2];
    q.z = p[1];
  }
  return cam;
}

/** Integral-image normals of \a cloud, scaled to the image width. */
pcl::PointCloud<pcl::Normal>::Ptr
imageNormals (const CloudXYZ::ConstPtr& cloud, const SelectiveSearchParams& params)
{
  const int w = static_cast<int> (cloud->width);
  auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>> ();
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod (params.normal_covariance ? ne.COVARIANCE_MATRIX : ne.AVERAGE_3D_GRADIENT);
  // neighbouring depths differ more on coarser images (larger pixel angles): scale the factor with them
  ne.setMaxDepthChangeFactor (params.normal_max_depth_change * std::max (1.f, 640.f / static_cast<float> (w)));
  // PCL leaves every normal NaN for smoothing sizes <= 2: keep small images above that
  ne.setNormalSmoothingSize (std::max (4.f, params.normal_smoothing * static_cast<float> (w) / 640.f));
  ne.setInputCloud (cloud);
  ne.compute (*normals);
  return normals;
}

/** pcl::OrganizedMultiPlaneSegmentation: per pixel of \a cam with a point its plane (planar.plane_of,
 * planar.num_planes); the planes' coefficients (camera-like frame). */
std::vector<Eigen::Vector4f>
segmentPlanes (const CloudXYZ& cam, const CloudXYZ::ConstPtr& filled,
               const pcl::PointCloud<pcl::Normal>::ConstPtr& normals, const SelectiveSearchParams& params,
               PlanarSegmentation& planar)
{
  const std::size_t n = cam.size ();
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> plane_inliers;
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  const float area_scale = static_cast<float> (n) / (640.f * 480.f);
  mps.setMinInliers (
      static_cast<unsigned> (std::max (1, static_cast<int> (std::lround (params.plane_min_pixels * area_scale)))));
  mps.setAngularThreshold (params.plane_angular_deg * kDeg);
  mps.setDistanceThreshold (params.plane_distance);
  mps.setMaximumCurvature (params.plane_max_curvature);
  mps.setInputNormals (normals);
  mps.setInputCloud (filled);
  mps.segment (coefficients, plane_inliers);
  planar.num_planes = static_cast<int> (plane_inliers.size ());
  planar.plane_of.assign (n, -1);
  for (std::size_t k = 0; k < plane_inliers.size (); ++k)
    for (const int i : plane_inliers[k].indices)
      if (i >= 0 && static_cast<std::size_t> (i) < n && std::isfinite (cam[static_cast<std::size_t> (i)].x))
        planar.plane_of[static_cast<std::size_t> (i)] = static_cast<int> (k);
  std::vector<Eigen::Vector4f> planes;
  planes.reserve (coefficients.size ());
  for (const auto& c : coefficients)
    planes.emplace_back (c.values[0], c.values[1], c.values[2], c.values[3]);
  return planes;
}

/** The non-planar rest: organised Euclidean clusters (planar.cluster_of, planar.num_clusters). */
void
clusterRest (const CloudXYZ& cam, const SelectiveSearchParams& params, PlanarSegmentation& planar)
{
  const std::size_t n = cam.size ();
  auto rest = pcl::make_shared<CloudXYZ> (cam);
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  for (std::size_t i = 0; i < n; ++i)
    if (planar.plane_of[i] >= 0)
      (*rest)[i].x = (*rest)[i].y = (*rest)[i].z = nan;
  auto comparator = pcl::make_shared<pcl::EuclideanClusterComparator<pcl::PointXYZ, pcl::Label>> ();
  comparator->setInputCloud (rest);
  comparator->setDistanceThreshold (params.cluster_distance, params.cluster_depth_dependent);
  pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> occs (comparator);
  occs.setInputCloud (rest);
  pcl::PointCloud<pcl::Label> labels;
  std::vector<pcl::PointIndices> clusters;
  occs.segment (labels, clusters);
  planar.cluster_of.assign (n, -1);
  for (std::size_t c = 0; c < clusters.size (); ++c)
    for (const int i : clusters[c].indices)
      planar.cluster_of[static_cast<std::size_t> (i)] = static_cast<int> (c);
  planar.num_clusters = static_cast<int> (clusters.size ());
}

} // namespace

PlanarSegmentation
planarSegmentation (const SelectiveSearchFrame& frame, const SelectiveSearchParams& params)
{
  const CloudXYZ::Ptr cam = cameraLikeCloud (frame);
  // planes, on a copy with small holes filled
  CloudXYZ::Ptr filled = cam;
  if (params.hole_fill_radius > 0) {
    filled = pcl::make_shared<CloudXYZ> (*cam);
    // PointXYZ is 4 floats (x, y, z, padding): fill a packed copy and write the points back
    std::vector<float> xyz (3 * cam->size ()), out;
    for (std::size_t i = 0; i < cam->size (); ++i)
      Eigen::Map<Eigen::Vector3f> (xyz.data () + 3 * i) = (*cam)[i].getVector3fMap ();
    out = xyz;
    fillSmallHoles (xyz.data (), frame.width, frame.height, params.hole_fill_radius, out.data ());
    for (std::size_t i = 0; i < cam->size (); ++i)
      (*filled)[i].getVector3fMap () = Eigen::Map<const Eigen::Vector3f> (out.data () + 3 * i);
  }
  const auto normals = imageNormals (filled, params);
  PlanarSegmentation planar;
  for (std::size_t i = 0; i < cam->size (); ++i) {
    const auto& nm = (*normals)[i];
    planar.num_normals += std::isfinite ((*cam)[i].z) && std::isfinite (nm.normal_x) && std::isfinite (nm.normal_y)
                          && std::isfinite (nm.normal_z);
  }
  const std::vector<Eigen::Vector4f> planes = segmentPlanes (*cam, filled, normals, params, planar);
  // grow the planes into the pixels next to them that fit their model (depth edges and normal-less pixels)
  std::vector<float> cam_xyz (3 * cam->size ());
  for (std::size_t i = 0; i < cam->size (); ++i)
    Eigen::Map<Eigen::Vector3f> (cam_xyz.data () + 3 * i) = (*cam)[i].getVector3fMap ();
  growPlanes (cam_xyz.data (), frame.width, frame.height, planes, params.plane_grow_pixels, params.plane_grow_distance,
              planar.plane_of);
  clusterRest (*cam, params, planar);
  return planar;
}

std::vector<OrientedBox3D>
selectiveSearch3D (const pcl::PointCloud<pcl::PointXYZRGB>& upright, float room_yaw, float floor_height,
                   const SelectiveSearchParams& params, SelectiveSearchResult* result)
{
  static const char* where = "pcl::dss::selectiveSearch3D";
  const auto t0 = std::chrono::steady_clock::now ();
  validateSelectiveSearchParams (params, where);
  if (!std::isfinite (room_yaw) || !std::isfinite (floor_height))
    DSS_THROW (InvalidInput, where, "room yaw and floor height must be finite");
  const std::size_t n = upright.size ();
  if (n == 0)
    DSS_THROW (InvalidInput, where, "empty input cloud");
  if (upright.height < 2 || static_cast<std::size_t> (upright.width) * upright.height != n)
    DSS_THROW (InvalidInput, where, "the input cloud is not organised");
  std::vector<float> xyz (3 * n);
  std::vector<std::uint8_t> rgb (3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = upright[i];
    xyz[3 * i] = p.x;
    xyz[3 * i + 1] = p.y;
    xyz[3 * i + 2] = p.z;
    rgb[3 * i] = p.r;
    rgb[3 * i + 1] = p.g;
    rgb[3 * i + 2] = p.b;
  }
  SelectiveSearchFrame frame;
  frame.width = static_cast<int> (upright.width);
  frame.height = static_cast<int> (upright.height);
  frame.xyz = xyz.data ();
  frame.rgb = rgb.data ();
  validateSelectiveSearchInput (frame, room_yaw, floor_height, params, where);
  const PlanarSegmentation planar = planarSegmentation (frame, params);
  const double seconds_planar = std::chrono::duration<double> (std::chrono::steady_clock::now () - t0).count ();
  std::vector<OrientedBox3D> out = selectiveSearch3D (frame, planar, room_yaw, floor_height, params, result);
  if (result)
    result->seconds_segmentation += seconds_planar;
  return out;
}

} // namespace dss
} // namespace pcl

template class PCL_EXPORTS pcl::dss::SelectiveSearch3D<pcl::PointXYZ>;
template class PCL_EXPORTS pcl::dss::SelectiveSearch3D<pcl::PointXYZRGB>;
template class PCL_EXPORTS pcl::dss::SelectiveSearch3D<pcl::PointXYZRGBA>;
