/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/segmentation/impl/selective_search_3d.hpp>
#include <pcl/dss/segmentation/selective_search_3d.h>

#include <pcl/dss/common/error.h>

#include <pcl/features/integral_image_normal.h>
#include <pcl/segmentation/euclidean_cluster_comparator.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>

#include <opencv2/core.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace pcl {
namespace dss {

namespace {

constexpr float kDeg = 3.14159265358979323846f / 180.f;

void
checkParams (const SelectiveSearchParams& p, const char* where)
{
  auto bad = [where] (const std::string& what) { DSS_THROW (InvalidInput, where, "parameter " + what); };
  if (!(p.normal_smoothing > 0.f))
    bad ("normal_smoothing must be > 0");
  if (!(p.plane_angular_deg > 0.f && p.plane_angular_deg < 90.f))
    bad ("plane_angular_deg must be in (0, 90)");
  if (!(p.plane_distance > 0.f) || !(p.cluster_distance > 0.f))
    bad ("plane_distance and cluster_distance must be > 0");
  if (!(p.large_plane_fraction > 0.f))
    bad ("large_plane_fraction must be > 0");
  if (!(p.graph_k > 0.f) || !(p.graph_sigma >= 0.f))
    bad ("graph_k must be > 0 and graph_sigma >= 0");
  if (p.adjacency_radius < 1)
    bad ("adjacency_radius must be >= 1");
  if (p.color_bins < 1 || p.color_bins > 256)
    bad ("color_bins must be in 1..256");
  if (p.weightings.empty ())
    bad ("weightings must not be empty");
  if (!(p.duplicate_iou > 0.f && p.duplicate_iou <= 1.f))
    bad ("duplicate_iou must be in (0, 1]");
  if (!(p.min_box_size >= 0.f))
    bad ("min_box_size must be >= 0");
}

/** Connected components (4-neighbourhood) of pixels with equal non-negative keys; components under min_pixels
 * get -1. Returns the number of components kept; labels are 0..n-1 in scan order of their first pixel. */
int
connectedComponents (const std::vector<long long>& key, int w, int h, int min_pixels, std::vector<int>& out,
                     std::vector<long long>* component_key)
{
  out.assign (key.size (), -1);
  std::vector<int> comp (key.size (), -1);
  std::vector<int> stack;
  std::vector<std::vector<int>> members;
  for (int start = 0; start < w * h; ++start) {
    if (key[static_cast<std::size_t> (start)] < 0 || comp[static_cast<std::size_t> (start)] >= 0)
      continue;
    const int id = static_cast<int> (members.size ());
    const long long k = key[static_cast<std::size_t> (start)];
    members.emplace_back ();
    stack.assign (1, start);
    comp[static_cast<std::size_t> (start)] = id;
    while (!stack.empty ()) {
      const int i = stack.back ();
      stack.pop_back ();
      members.back ().push_back (i);
      const int u = i % w, v = i / w;
      const int nb[4][2] = {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[0] >= w || q[1] < 0 || q[1] >= h)
          continue;
        const int j = q[1] * w + q[0];
        if (comp[static_cast<std::size_t> (j)] < 0 && key[static_cast<std::size_t> (j)] == k) {
          comp[static_cast<std::size_t> (j)] = id;
          stack.push_back (j);
        }
      }
    }
  }
  int n = 0;
  if (component_key)
    component_key->clear ();
  for (const auto& m : members) {
    if (static_cast<int> (m.size ()) < min_pixels)
      continue;
    for (const int i : m)
      out[static_cast<std::size_t> (i)] = n;
    if (component_key)
      component_key->push_back (key[static_cast<std::size_t> (m.front ())]);
    ++n;
  }
  return n;
}

double
secondsSince (std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now () - t0).count ();
}

} // namespace

std::vector<OrientedBox3D>
selectiveSearch3D (const pcl::PointCloud<pcl::PointXYZRGB>& upright, float room_yaw, float floor_height,
                   const SelectiveSearchParams& params, SelectiveSearchResult* result)
{
  static const char* where = "pcl::dss::selectiveSearch3D";
  checkParams (params, where);
  if (!std::isfinite (room_yaw) || !std::isfinite (floor_height))
    DSS_THROW (InvalidInput, where, "room yaw and floor height must be finite");
  const int w = static_cast<int> (upright.width), h = static_cast<int> (upright.height);
  const std::size_t n = upright.size ();
  if (n == 0)
    DSS_THROW (InvalidInput, where, "empty input cloud");
  if (h < 2 || static_cast<std::size_t> (w) * h != n)
    DSS_THROW (InvalidInput, where, "the input cloud is not organised");
  SelectiveSearchResult local;
  SelectiveSearchResult& res = result ? *result : local;
  res = SelectiveSearchResult ();
  res.room_yaw = room_yaw;
  res.floor_height = floor_height;
  const auto t0 = std::chrono::steady_clock::now ();
  const float area_scale = static_cast<float> (n) / (640.f * 480.f);
  auto scaled
      = [area_scale] (int pixels) { return std::max (1, static_cast<int> (std::lround (pixels * area_scale))); };

  // camera-like frame (x right, y down, z forward) for the organised PCL algorithms: (x, -z, y)
  auto cam = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  cam->resize (n);
  cam->width = upright.width;
  cam->height = upright.height;
  cam->is_dense = false;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = upright[i];
    auto& q = (*cam)[i];
    q.x = p.x;
    q.y = -p.z;
    q.z = p.y;
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      ++valid;
  }
  if (valid < static_cast<std::size_t> (std::max (1, params.min_valid_points)))
    DSS_THROW (InvalidInput, where,
               "only " + std::to_string (valid) + " finite points (need "
                   + std::to_string (std::max (1, params.min_valid_points)) + ")");

  // ---- planes, on a copy with small holes filled
  auto filled = cam;
  if (params.hole_fill_radius > 0) {
    filled = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (*cam);
    const int r = params.hole_fill_radius;
    const int need = ((2 * r + 1) * (2 * r + 1)) / 3;
    std::vector<float> depths;
    std::vector<int> nb;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        if (std::isfinite ((*cam)[static_cast<std::size_t> (v) * w + u].z))
          continue;
        depths.clear ();
        nb.clear ();
        for (int dv = -r; dv <= r; ++dv)
          for (int du = -r; du <= r; ++du) {
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || uu >= w || vv < 0 || vv >= h)
              continue;
            const int j = vv * w + uu;
            const float z = (*cam)[static_cast<std::size_t> (j)].z;
            if (std::isfinite (z)) {
              depths.push_back (z);
              nb.push_back (j);
            }
          }
        if (static_cast<int> (depths.size ()) < need)
          continue;
        std::vector<float> sorted (depths);
        std::nth_element (sorted.begin (), sorted.begin () + sorted.size () / 2, sorted.end ());
        const float med = sorted[sorted.size () / 2];
        Eigen::Vector3f sum = Eigen::Vector3f::Zero ();
        int cnt = 0;
        for (std::size_t k = 0; k < nb.size (); ++k)
          if (std::abs (depths[k] - med) <= 0.05f * med) {
            sum += (*cam)[static_cast<std::size_t> (nb[k])].getVector3fMap ();
            ++cnt;
          }
        (*filled)[static_cast<std::size_t> (v) * w + u].getVector3fMap () = sum / static_cast<float> (cnt);
      }
  }
  auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>> ();
  {
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod (params.normal_covariance ? ne.COVARIANCE_MATRIX : ne.AVERAGE_3D_GRADIENT);
    // neighbouring depths differ more on coarser images (larger pixel angles): scale the factor with them
    ne.setMaxDepthChangeFactor (params.normal_max_depth_change * std::max (1.f, 640.f / static_cast<float> (w)));
    // PCL leaves every normal NaN for smoothing sizes <= 2: keep small images above that
    ne.setNormalSmoothingSize (std::max (4.f, params.normal_smoothing * static_cast<float> (w) / 640.f));
    ne.setInputCloud (filled);
    ne.compute (*normals);
  }
  res.num_valid_points = static_cast<int> (valid);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& nm = (*normals)[i];
    res.num_normals += std::isfinite ((*cam)[i].z) && std::isfinite (nm.normal_x) && std::isfinite (nm.normal_y)
                       && std::isfinite (nm.normal_z);
  }
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> plane_inliers;
  {
    pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
    mps.setMinInliers (static_cast<unsigned> (scaled (params.plane_min_pixels)));
    mps.setAngularThreshold (params.plane_angular_deg * kDeg);
    mps.setDistanceThreshold (params.plane_distance);
    mps.setMaximumCurvature (params.plane_max_curvature);
    mps.setInputNormals (normals);
    mps.setInputCloud (filled);
    mps.segment (coefficients, plane_inliers);
  }
  res.num_planes = static_cast<int> (plane_inliers.size ());
  std::vector<int> plane_of (n, -1);
  std::vector<char> large (plane_inliers.size (), 0);
  for (std::size_t k = 0; k < plane_inliers.size (); ++k) {
    for (const int i : plane_inliers[k].indices)
      if (i >= 0 && static_cast<std::size_t> (i) < n && std::isfinite ((*cam)[static_cast<std::size_t> (i)].x))
        plane_of[static_cast<std::size_t> (i)] = static_cast<int> (k);
  }

  // ---- grow the planes into the pixels next to them that fit their model (depth edges and normal-less pixels)
  if (params.plane_grow_pixels > 0 && !plane_inliers.empty ()) {
    std::vector<int> frontier, next;
    for (std::size_t i = 0; i < n; ++i)
      if (plane_of[i] >= 0)
        frontier.push_back (static_cast<int> (i));
    for (int step = 0; step < params.plane_grow_pixels && !frontier.empty (); ++step) {
      next.clear ();
      for (const int i : frontier) {
        const int pl = plane_of[static_cast<std::size_t> (i)];
        const auto& m = coefficients[static_cast<std::size_t> (pl)].values;
        const int u = i % w, v = i / w;
        const int nb[4][2] = {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}};
        for (const auto& q : nb) {
          if (q[0] < 0 || q[0] >= w || q[1] < 0 || q[1] >= h)
            continue;
          const std::size_t j = static_cast<std::size_t> (q[1]) * w + q[0];
          const auto& pt = (*cam)[j];
          if (plane_of[j] >= 0 || !std::isfinite (pt.z))
            continue;
          const float dist = std::abs (m[0] * pt.x + m[1] * pt.y + m[2] * pt.z + m[3]);
          if (dist <= params.plane_grow_distance * std::max (1.f, pt.z * pt.z)) {
            plane_of[j] = pl;
            next.push_back (static_cast<int> (j));
          }
        }
      }
      frontier.swap (next);
    }
  }

  std::vector<std::size_t> plane_size (plane_inliers.size (), 0);
  for (std::size_t i = 0; i < n; ++i)
    if (plane_of[i] >= 0)
      ++plane_size[static_cast<std::size_t> (plane_of[i])];
  for (std::size_t k = 0; k < plane_inliers.size (); ++k) {
    large[k] = plane_size[k] > params.large_plane_fraction * static_cast<float> (n);
    res.num_large_planes += large[k];
  }

  // ---- graph-based colour + depth segmentation of the large planes
  cv::Mat graph_labels;
  if (res.num_large_planes > 0) {
    cv::Mat img (h, w, CV_32FC4);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const auto& p = upright[static_cast<std::size_t> (v) * w + u];
        const float d = std::isfinite (p.y) ? p.y * params.graph_depth_scale : 0.f;
        img.at<cv::Vec4f> (v, u) = cv::Vec4f (p.r, p.g, p.b, d);
      }
    auto gs = cv::ximgproc::segmentation::createGraphSegmentation (params.graph_sigma, params.graph_k,
                                                                   scaled (params.graph_min_pixels));
    gs->processImage (img, graph_labels);
  }

  // ---- the non-planar rest: organised Euclidean clusters
  std::vector<int> cluster_of (n, -1);
  {
    auto rest = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (*cam);
    const float nan = std::numeric_limits<float>::quiet_NaN ();
    for (std::size_t i = 0; i < n; ++i)
      if (plane_of[i] >= 0)
        (*rest)[i].x = (*rest)[i].y = (*rest)[i].z = nan;
    auto comparator = pcl::make_shared<pcl::EuclideanClusterComparator<pcl::PointXYZ, pcl::Label>> ();
    comparator->setInputCloud (rest);
    comparator->setDistanceThreshold (params.cluster_distance, params.cluster_depth_dependent);
    pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> occs (comparator);
    occs.setInputCloud (rest);
    pcl::PointCloud<pcl::Label> labels;
    std::vector<pcl::PointIndices> clusters;
    occs.segment (labels, clusters);
    for (std::size_t c = 0; c < clusters.size (); ++c)
      for (const int i : clusters[c].indices)
        cluster_of[static_cast<std::size_t> (i)] = static_cast<int> (c);
  }

  // ---- segments: connected pieces of (plane [, graph segment]) or cluster
  const long long stride = static_cast<long long> (n) + 1;
  const long long num_planes = static_cast<long long> (plane_inliers.size ());
  std::vector<long long> key (n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int pl = plane_of[i];
    if (pl >= 0) {
      long long sub = 0;
      if (large[static_cast<std::size_t> (pl)])
        sub = 1 + graph_labels.at<int> (static_cast<int> (i) / w, static_cast<int> (i) % w);
      key[i] = pl * stride + sub;
    } else if (cluster_of[i] >= 0)
      key[i] = (num_planes + cluster_of[i]) * stride;
  }
  std::vector<long long> comp_key;
  res.segments.width = w;
  res.segments.height = h;
  res.segments.num_labels
      = connectedComponents (key, w, h, scaled (params.min_segment_pixels), res.segments.labels, &comp_key);
  res.segment_source.resize (comp_key.size ());
  for (std::size_t s = 0; s < comp_key.size (); ++s) {
    const long long pl = comp_key[s] / stride;
    res.segment_source[s] = pl >= num_planes ? 2 : (comp_key[s] % stride != 0 ? 1 : 0);
  }
  res.seconds_segmentation = secondsSince (t0);

  // ---- grouping
  const auto t1 = std::chrono::steady_clock::now ();
  std::vector<float> room_xyz (3 * n);
  std::vector<std::uint8_t> rgb (3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = upright[i];
    const Eigen::Vector3f r = uprightToRoom (p.getVector3fMap (), room_yaw);
    room_xyz[3 * i] = r.x ();
    room_xyz[3 * i + 1] = r.y ();
    room_xyz[3 * i + 2] = r.z ();
    rgb[3 * i] = p.r;
    rgb[3 * i + 1] = p.g;
    rgb[3 * i + 2] = p.b;
  }
  const std::vector<GroupingRegion> initial
      = computeInitialRegions (res.segments, room_xyz.data (), rgb.data (), params.color_bins);
  const std::vector<std::pair<int, int>> adjacency = regionAdjacency (res.segments, params.adjacency_radius);
  const GroupingScene scene = groupingScene (initial);
  for (const SimilarityWeights& wt : params.weightings)
    res.hierarchies.push_back (groupRegions (initial, adjacency, wt, scene));

  // ---- boxes in rank order, then duplicates out
  const std::vector<std::pair<int, int>> order = rankRegions (res.hierarchies, params.seed);
  std::vector<OrientedBox3D> boxes;
  std::vector<std::pair<int, int>> box_region;
  std::vector<char> box_floor;
  boxes.reserve (2 * order.size ());
  for (const auto& [hi, ri] : order) {
    const GroupingRegion& r = res.hierarchies[static_cast<std::size_t> (hi)][static_cast<std::size_t> (ri)];
    if (r.pixels <= 0)
      continue;
    const auto [tight, floor] = regionBoxes (r, room_yaw, floor_height, params.min_box_size);
    boxes.push_back (tight);
    box_region.emplace_back (hi, ri);
    box_floor.push_back (0);
    boxes.push_back (floor);
    box_region.emplace_back (hi, ri);
    box_floor.push_back (1);
  }
  const std::vector<int> keep = removeDuplicateBoxes (boxes, room_yaw, params.duplicate_iou, params.max_proposals);
  std::vector<OrientedBox3D> out;
  out.reserve (keep.size ());
  for (std::size_t k = 0; k < keep.size (); ++k) {
    OrientedBox3D b = boxes[static_cast<std::size_t> (keep[k])];
    b.label = 0;
    b.score = static_cast<float> (keep.size () - k) / static_cast<float> (keep.size ());
    out.push_back (b);
    res.proposal_region.push_back (box_region[static_cast<std::size_t> (keep[k])]);
    res.proposal_floor.push_back (box_floor[static_cast<std::size_t> (keep[k])]);
  }
  res.seconds_grouping = secondsSince (t1);
  return out;
}

} // namespace dss
} // namespace pcl

PCL_INSTANTIATE_SelectiveSearch3D (pcl::PointXYZ) PCL_INSTANTIATE_SelectiveSearch3D (pcl::PointXYZRGB)
    PCL_INSTANTIATE_SelectiveSearch3D (pcl::PointXYZRGBA)
