/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "surface_normals.h"

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/search.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <iterator>

namespace pcl {
namespace dss {
namespace detail {

namespace {
/** A search that finds nothing. IntegralImageNormalEstimation searches no neighbours, but without a search method
 * pcl::Feature::initCompute builds a pcl::search::OrganizedNeighbor, which fits a projection matrix to the cloud
 * (wasted time) and complains on stderr about block-sampled clouds that no pinhole projects exactly. */
class NoSearch : public pcl::search::Search<pcl::PointXYZ>
{
public:
  NoSearch () : pcl::search::Search<pcl::PointXYZ> ("NoSearch", false) {}
  using pcl::search::Search<pcl::PointXYZ>::nearestKSearch;
  using pcl::search::Search<pcl::PointXYZ>::radiusSearch;
  int
  nearestKSearch (const pcl::PointXYZ&, int, pcl::Indices&, std::vector<float>&) const override
  {
    return 0;
  }
  int
  radiusSearch (const pcl::PointXYZ&, double, pcl::Indices&, std::vector<float>&, unsigned int) const override
  {
    return 0;
  }
};

/** RANSAC of plane \a model (least-squares refined) around \a axis: \a eps_angle (radians), inlier \a distance. */
void
setUpAxisRansac (pcl::SACSegmentation<pcl::PointXYZ>& seg, int model, const Eigen::Vector3f& axis, float eps_angle,
                 float distance, int iterations)
{
  seg.setOptimizeCoefficients (true);
  seg.setModelType (model);
  seg.setMethodType (pcl::SAC_RANSAC);
  seg.setAxis (axis.normalized ());
  seg.setEpsAngle (eps_angle);
  seg.setDistanceThreshold (distance);
  seg.setMaxIterations (iterations);
}
} // namespace

void
computeSampleNormals (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const NormalSampleParams& params,
                      const Eigen::Matrix3f& R, pcl::PointCloud<pcl::PointXYZ>& points,
                      pcl::PointCloud<pcl::Normal>& normals)
{
  points.clear ();
  normals.clear ();
  if (!cloud || cloud->empty ())
    return;
  pcl::PointCloud<pcl::Normal> n;
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr src = cloud;
  const bool organised = cloud->height >= 8 && cloud->width >= 8
                         && static_cast<std::size_t> (cloud->width) * cloud->height == cloud->size ();
  if (organised) {
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod (ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor (params.max_depth_change);
    ne.setNormalSmoothingSize (params.smoothing);
    ne.setDepthDependentSmoothing (false);
    ne.setBorderPolicy (ne.BORDER_POLICY_IGNORE);
    ne.setSearchMethod (pcl::make_shared<NoSearch> ());
    ne.setInputCloud (cloud);
    ne.compute (n);
  } else {
    auto down = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    vg.setLeafSize (params.voxel_leaf, params.voxel_leaf, params.voxel_leaf);
    vg.setInputCloud (cloud);
    vg.filter (*down);
    src = down;
    if (down->size () < 3)
      return;
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne (static_cast<unsigned> (std::max (1, params.threads)));
    ne.setRadiusSearch (params.normal_radius);
    ne.setViewPoint (0.f, 0.f, 0.f);
    ne.setInputCloud (down);
    ne.compute (n);
  }
  points.reserve (src->size ());
  normals.reserve (src->size ());
  for (std::size_t i = 0; i < src->size () && i < n.size (); ++i) {
    const auto& p = (*src)[i];
    const auto& m = n[i];
    if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z) || !std::isfinite (m.normal_x)
        || !std::isfinite (m.normal_y) || !std::isfinite (m.normal_z))
      continue;
    Eigen::Vector3f nv (m.normal_x, m.normal_y, m.normal_z);
    const float len = nv.norm ();
    if (!(len > 0.5f))
      continue;
    // face the viewpoint at the origin
    const Eigen::Vector3f pv = p.getVector3fMap ();
    if (nv.dot (pv) > 0.f)
      nv = -nv;
    const Eigen::Vector3f pr = R * pv;
    const Eigen::Vector3f nr = R * (nv / len);
    points.push_back (pcl::PointXYZ (pr.x (), pr.y (), pr.z ()));
    pcl::Normal out;
    out.normal_x = nr.x ();
    out.normal_y = nr.y ();
    out.normal_z = nr.z ();
    out.curvature = m.curvature;
    normals.push_back (out);
  }
}

int
fitPlaneAlongAxis (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points,
                   const pcl::PointCloud<pcl::Normal>::ConstPtr& normals, const std::vector<int>& candidates,
                   const Eigen::Vector3f& axis, float eps_angle, float distance, Eigen::Vector4f& plane)
{
  if (!points || !normals || candidates.size () < 3)
    return 0;
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
  setUpAxisRansac (seg, pcl::SACMODEL_NORMAL_PARALLEL_PLANE, axis, eps_angle, distance, 200);
  seg.setNormalDistanceWeight (0.05);
  seg.setInputCloud (points);
  seg.setInputNormals (normals);
  auto idx = pcl::make_shared<pcl::Indices> (candidates.begin (), candidates.end ());
  seg.setIndices (idx);
  pcl::PointIndices inl;
  pcl::ModelCoefficients coeffs;
  seg.segment (inl, coeffs);
  if (inl.indices.empty () || coeffs.values.size () != 4)
    return 0;
  Eigen::Vector4f c (coeffs.values[0], coeffs.values[1], coeffs.values[2], coeffs.values[3]);
  const float len = c.head<3> ().norm ();
  if (!c.allFinite () || !(len > 1e-6f))
    return 0;
  c /= len;
  if (c.head<3> ().dot (axis) < 0.f)
    c = -c;
  plane = c;
  return static_cast<int> (inl.indices.size ());
}

std::vector<PlaneFit>
extractVerticalPlanes (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points, const std::vector<int>& candidates,
                       const Eigen::Vector3f& axis, float eps_angle, float distance, int max_planes, int min_inliers,
                       int max_candidates)
{
  std::vector<PlaneFit> out;
  if (!points || candidates.size () < 3)
    return out;
  std::vector<int> rest;
  const std::size_t cap = static_cast<std::size_t> (std::max (3, max_candidates));
  const double step = candidates.size () > cap ? static_cast<double> (candidates.size ()) / cap : 1.0;
  for (double k = 0.0; k < static_cast<double> (candidates.size ()); k += step)
    rest.push_back (candidates[static_cast<std::size_t> (k)]);
  const int min_in = std::max (3, static_cast<int> (min_inliers / step));
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  setUpAxisRansac (seg, pcl::SACMODEL_PARALLEL_PLANE, axis, eps_angle, distance, 100);
  seg.setInputCloud (points);
  for (int p = 0; p < max_planes && static_cast<int> (rest.size ()) >= min_in; ++p) {
    seg.setIndices (pcl::make_shared<pcl::Indices> (rest.begin (), rest.end ()));
    pcl::PointIndices inl;
    pcl::ModelCoefficients coeffs;
    seg.segment (inl, coeffs);
    if (static_cast<int> (inl.indices.size ()) < min_in || coeffs.values.size () != 4)
      break;
    Eigen::Vector4f c (coeffs.values[0], coeffs.values[1], coeffs.values[2], coeffs.values[3]);
    const float len = c.head<3> ().norm ();
    if (!c.allFinite () || !(len > 1e-6f))
      break;
    PlaneFit f;
    f.plane = c / len;
    f.inliers = static_cast<int> (inl.indices.size () * step);
    out.push_back (f);
    // remove the inliers (both lists are sorted by index)
    std::vector<int> sorted (inl.indices.begin (), inl.indices.end ());
    std::sort (sorted.begin (), sorted.end ());
    std::vector<int> keep;
    keep.reserve (rest.size ());
    std::vector<int> rs = rest;
    std::sort (rs.begin (), rs.end ());
    std::set_difference (rs.begin (), rs.end (), sorted.begin (), sorted.end (), std::back_inserter (keep));
    rest.swap (keep);
  }
  return out;
}

std::vector<Eigen::Vector3f>
toEigen (const pcl::PointCloud<pcl::Normal>& normals)
{
  std::vector<Eigen::Vector3f> out;
  out.reserve (normals.size ());
  for (const auto& n : normals) {
    const Eigen::Vector3f v (n.normal_x, n.normal_y, n.normal_z);
    if (v.allFinite ())
      out.push_back (v);
  }
  return out;
}

std::vector<Eigen::Vector3f>
toEigen (const pcl::PointCloud<pcl::PointXYZ>& points)
{
  std::vector<Eigen::Vector3f> out (points.size ());
  std::transform (points.begin (), points.end (), out.begin (),
                  [] (const pcl::PointXYZ& p) { return Eigen::Vector3f (p.getVector3fMap ()); });
  return out;
}

} // namespace detail
} // namespace dss
} // namespace pcl
