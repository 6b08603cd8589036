/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/segmentation/impl/selective_search_3d.hpp>
#include <pcl/dss/segmentation/selective_search_3d.h>

#include <pcl/dss/common/error.h>
#include <pcl/dss/common/strings.h>

#include <pcl/features/integral_image_normal.h>
#include <pcl/segmentation/euclidean_cluster_comparator.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

namespace pcl {
namespace dss {

namespace {

constexpr float kDeg = 3.14159265358979323846f / 180.f;

} // namespace

void
validateSelectiveSearchParams (const SelectiveSearchParams& p, const char* where)
{
  auto bad = [where] (const std::string& what) { DSS_THROW (InvalidInput, where, "parameter " + what); };
  if (!(p.normal_smoothing > 0.f))
    bad ("normal_smoothing must be > 0");
  if (!(p.plane_angular_deg > 0.f && p.plane_angular_deg < 90.f))
    bad ("plane_angular_deg must be in (0, 90)");
  if (!(p.plane_distance > 0.f) || !(p.cluster_distance > 0.f))
    bad ("plane_distance and cluster_distance must be > 0");
  if (!(p.graph_sigma >= 0.f) || !std::isfinite (p.graph_sigma))
    bad ("graph_sigma must be finite and >= 0");
  if (p.strategies.empty ())
    bad ("strategies must not be empty (give at least one initial segmentation)");
  for (std::size_t s = 0; s < p.strategies.size (); ++s) {
    const SegmentationStrategy& st = p.strategies[s];
    const std::string name = "strategies[" + std::to_string (s) + "].";
    if (!(st.graph_k > 0.f) || !std::isfinite (st.graph_k))
      bad (name + "graph_k must be finite and > 0 (is " + std::to_string (st.graph_k) + ")");
    if (!(st.split_fraction > 0.f) || !std::isfinite (st.split_fraction))
      bad (name + "split_fraction must be finite and > 0 (is " + std::to_string (st.split_fraction) + ")");
    if (!(st.cluster_split_fraction > 0.f) || !std::isfinite (st.cluster_split_fraction))
      bad (name + "cluster_split_fraction must be finite and > 0 (is " + std::to_string (st.cluster_split_fraction)
           + ")");
    if (st.color_space != SegmentationColorSpace::RGB && st.color_space != SegmentationColorSpace::HSV
        && st.color_space != SegmentationColorSpace::LAB)
      bad (name + "color_space must be rgb, hsv or lab");
  }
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

namespace {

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

/** The 8-bit, 3-channel colour image of the cloud in \a space (row-major, 3 bytes per pixel). */
std::vector<std::uint8_t>
colourImage (const pcl::PointCloud<pcl::PointXYZRGB>& upright, SegmentationColorSpace space)
{
  const int w = static_cast<int> (upright.width), h = static_cast<int> (upright.height);
  cv::Mat rgb (h, w, CV_8UC3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const auto& p = upright[static_cast<std::size_t> (v) * w + u];
      rgb.at<cv::Vec3b> (v, u) = cv::Vec3b (p.r, p.g, p.b);
    }
  cv::Mat out = rgb;
  if (space == SegmentationColorSpace::HSV)
    cv::cvtColor (rgb, out, cv::COLOR_RGB2HSV_FULL);
  else if (space == SegmentationColorSpace::LAB)
    cv::cvtColor (rgb, out, cv::COLOR_RGB2Lab);
  std::vector<std::uint8_t> bytes (3 * static_cast<std::size_t> (w) * h);
  for (int v = 0; v < h; ++v)
    std::copy (out.ptr<std::uint8_t> (v), out.ptr<std::uint8_t> (v) + 3 * w,
               bytes.begin () + 3 * static_cast<std::ptrdiff_t> (v) * w);
  return bytes;
}

} // namespace

const char*
colorSpaceName (SegmentationColorSpace space)
{
  switch (space) {
  case SegmentationColorSpace::RGB:
    return "rgb";
  case SegmentationColorSpace::HSV:
    return "hsv";
  case SegmentationColorSpace::LAB:
    return "lab";
  }
  return "?";
}

SegmentationColorSpace
colorSpaceFromName (const std::string& name)
{
  const std::string l = toLowerAscii (name);
  if (l == "rgb")
    return SegmentationColorSpace::RGB;
  if (l == "hsv")
    return SegmentationColorSpace::HSV;
  if (l == "lab")
    return SegmentationColorSpace::LAB;
  DSS_THROW (InvalidInput, "pcl::dss::colorSpaceFromName",
             "unknown colour space \"" + name + "\" (expected rgb, hsv or lab)");
}

std::vector<SegmentationStrategy>
defaultSegmentationStrategies ()
{
  using CS = SegmentationColorSpace;
  return {
      {CS::RGB, 300.f, 0.1f, 1.f},       // the single strategy of before: planes over 10% of the image split
      {CS::RGB, 300.f, 0.02f, 0.02f},    // planes and clusters over 2% split (doors in walls, pictures, boards)
      {CS::RGB, 300.f, 0.005f, 0.005f},  // ... over 0.5%
      {CS::RGB, 300.f, 0.001f, 0.001f},  // ... over 0.1% (one graph segmentation serves these four)
      {CS::RGB, 1000.f, 0.005f, 0.005f}, // larger graph segments (a second graph segmentation)
  };
}

std::vector<OrientedBox3D>
selectiveSearch3D (const pcl::PointCloud<pcl::PointXYZRGB>& upright, float room_yaw, float floor_height,
                   const SelectiveSearchParams& params, SelectiveSearchResult* result)
{
  static const char* where = "pcl::dss::selectiveSearch3D";
  validateSelectiveSearchParams (params, where);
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

  // ---- the non-planar rest: organised Euclidean clusters
  std::vector<int> cluster_of (n, -1);
  std::vector<std::size_t> cluster_size;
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
    cluster_size.resize (clusters.size ());
    for (std::size_t c = 0; c < clusters.size (); ++c)
      cluster_size[c] = clusters[c].indices.size ();
  }

  // ---- per strategy: split planes by a graph-based colour + depth segmentation; segments are the connected
  // pieces of (plane [, graph segment]) or cluster
  std::map<SegmentationColorSpace, std::vector<std::uint8_t>> colours; // 8-bit images per colour space
  auto colourOf = [&] (SegmentationColorSpace space) -> const std::vector<std::uint8_t>& {
    auto it = colours.find (space);
    if (it == colours.end ())
      it = colours.emplace (space, colourImage (upright, space)).first;
    return it->second;
  };
  std::map<std::pair<SegmentationColorSpace, float>, cv::Mat> graphs; // graph labels per (colour space, k)
  const long long stride = static_cast<long long> (n) + 1;
  const long long num_planes = static_cast<long long> (plane_inliers.size ());
  std::vector<long long> key (n, -1);
  std::vector<long long> comp_key;
  const std::size_t num_strategies = params.strategies.size ();
  res.strategy_segments.resize (num_strategies);
  res.strategy_segment_source.resize (num_strategies);
  for (std::size_t s = 0; s < num_strategies; ++s) {
    const SegmentationStrategy& st = params.strategies[s];
    std::vector<char> split (plane_inliers.size (), 0), split_cluster (cluster_size.size (), 0);
    int num_split = 0, num_split_clusters = 0;
    for (std::size_t k = 0; k < plane_inliers.size (); ++k) {
      split[k] = static_cast<float> (plane_size[k]) > st.split_fraction * static_cast<float> (n);
      num_split += split[k];
    }
    for (std::size_t c = 0; c < cluster_size.size (); ++c) {
      split_cluster[c] = static_cast<float> (cluster_size[c]) > st.cluster_split_fraction * static_cast<float> (n);
      num_split_clusters += split_cluster[c];
    }
    if (s == 0)
      res.num_large_planes = num_split;
    const cv::Mat* graph_labels = nullptr;
    if (num_split + num_split_clusters > 0) {
      const auto gk = std::make_pair (st.color_space, st.graph_k);
      auto it = graphs.find (gk);
      if (it == graphs.end ()) {
        const std::vector<std::uint8_t>& col = colourOf (st.color_space);
        cv::Mat img (h, w, CV_32FC4);
        for (int v = 0; v < h; ++v)
          for (int u = 0; u < w; ++u) {
            const std::size_t i = static_cast<std::size_t> (v) * w + u;
            const auto& p = upright[i];
            const float d = std::isfinite (p.y) ? p.y * params.graph_depth_scale : 0.f;
            img.at<cv::Vec4f> (v, u) = cv::Vec4f (col[3 * i], col[3 * i + 1], col[3 * i + 2], d);
          }
        auto gs = cv::ximgproc::segmentation::createGraphSegmentation (params.graph_sigma, st.graph_k,
                                                                       scaled (params.graph_min_pixels));
        cv::Mat labels;
        gs->processImage (img, labels);
        it = graphs.emplace (gk, labels).first;
      }
      graph_labels = &it->second;
    }
    std::fill (key.begin (), key.end (), -1);
    for (std::size_t i = 0; i < n; ++i) {
      const int pl = plane_of[i];
      if (pl >= 0) {
        long long sub = 0;
        if (split[static_cast<std::size_t> (pl)])
          sub = 1 + graph_labels->at<int> (static_cast<int> (i) / w, static_cast<int> (i) % w);
        key[i] = pl * stride + sub;
      } else if (cluster_of[i] >= 0) {
        long long sub = 0;
        if (split_cluster[static_cast<std::size_t> (cluster_of[i])])
          sub = 1 + graph_labels->at<int> (static_cast<int> (i) / w, static_cast<int> (i) % w);
        key[i] = (num_planes + cluster_of[i]) * stride + sub;
      }
    }
    LabelImage& seg = res.strategy_segments[s];
    seg.width = w;
    seg.height = h;
    seg.num_labels = connectedComponents (key, w, h, scaled (params.min_segment_pixels), seg.labels, &comp_key);
    std::vector<int>& source = res.strategy_segment_source[s];
    source.resize (comp_key.size ());
    for (std::size_t c = 0; c < comp_key.size (); ++c) {
      const long long pl = comp_key[c] / stride;
      source[c] = pl >= num_planes ? (comp_key[c] % stride != 0 ? 3 : 2) : (comp_key[c] % stride != 0 ? 1 : 0);
    }
  }
  res.segments = res.strategy_segments.front ();
  res.segment_source = res.strategy_segment_source.front ();
  res.seconds_segmentation = secondsSince (t0);

  // ---- grouping: one hierarchy per strategy and weighting, unless it repeats an earlier one exactly
  const auto t1 = std::chrono::steady_clock::now ();
  std::vector<float> room_xyz (3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f r = uprightToRoom (upright[i].getVector3fMap (), room_yaw);
    room_xyz[3 * i] = r.x ();
    room_xyz[3 * i + 1] = r.y ();
    room_xyz[3 * i + 2] = r.z ();
  }
  for (std::size_t s = 0; s < num_strategies; ++s) {
    const SegmentationStrategy& st = params.strategies[s];
    const LabelImage& seg = res.strategy_segments[s];
    // an earlier strategy with the same segmentation: weightings it already grouped are repeats
    std::vector<std::size_t> same;
    for (std::size_t e = 0; e < s; ++e)
      if (res.strategy_segments[e].labels == seg.labels)
        same.push_back (e);
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < params.weightings.size (); ++k) {
      const bool colour = params.weightings[k].color != 0.f;
      bool repeat = false;
      for (const std::size_t e : same)
        repeat = repeat || !colour || params.strategies[e].color_space == st.color_space;
      if (!repeat)
        todo.push_back (k);
    }
    if (todo.empty ())
      continue;
    const std::vector<GroupingRegion> initial
        = computeInitialRegions (seg, room_xyz.data (), colourOf (st.color_space).data (), params.color_bins);
    const std::vector<std::pair<int, int>> adjacency = regionAdjacency (seg, params.adjacency_radius);
    const GroupingScene scene = groupingScene (initial);
    for (const std::size_t k : todo) {
      res.hierarchies.push_back (groupRegions (initial, adjacency, params.weightings[k], scene));
      res.hierarchy_strategy.push_back (static_cast<int> (s));
      res.hierarchy_weighting.push_back (static_cast<int> (k));
    }
  }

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
  res.num_boxes_before_duplicates = static_cast<int> (boxes.size ());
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
