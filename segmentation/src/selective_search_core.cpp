/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/segmentation/selective_search_core.h>

#include <pcl/dss/common/error.h>
#include <pcl/dss/common/strings.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string>

namespace pcl {
namespace dss {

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
colourImage (const SelectiveSearchFrame& frame, SegmentationColorSpace space)
{
  const int w = frame.width, h = frame.height;
  cv::Mat rgb (h, w, CV_8UC3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::uint8_t* p = frame.rgb + 3 * (static_cast<std::size_t> (v) * w + u);
      rgb.at<cv::Vec3b> (v, u) = cv::Vec3b (p[0], p[1], p[2]);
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

/** The colour images of the frame, made once per colour space. */
class ColourImages
{
public:
  explicit ColourImages (const SelectiveSearchFrame& frame) : frame_ (frame) {}

  /** 8-bit, 3-channel image in \a space (row-major, 3 bytes per pixel). */
  const std::vector<std::uint8_t>&
  get (SegmentationColorSpace space)
  {
    auto it = images_.find (space);
    if (it == images_.end ())
      it = images_.emplace (space, colourImage (frame_, space)).first;
    return it->second;
  }

private:
  const SelectiveSearchFrame& frame_;
  std::map<SegmentationColorSpace, std::vector<std::uint8_t>> images_;
};

/** Pixels (at 640 x 480) scaled with the image area, at least 1. */
int
scaledPixels (int pixels, std::size_t n)
{
  const float area_scale = static_cast<float> (n) / (640.f * 480.f);
  return std::max (1, static_cast<int> (std::lround (pixels * area_scale)));
}

/** The graph-based colour + depth segmentation (Felzenszwalb) of the frame in colour space \a space with k
 * \a graph_k: labels per pixel (CV_32S). */
cv::Mat
graphSegmentation (const SelectiveSearchFrame& frame, const std::vector<std::uint8_t>& col, float graph_k,
                   const SelectiveSearchParams& params)
{
  const int w = frame.width, h = frame.height;
  cv::Mat img (h, w, CV_32FC4);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t> (v) * w + u;
      const float y = frame.xyz[3 * i + 1];
      const float d = std::isfinite (y) ? y * params.graph_depth_scale : 0.f;
      img.at<cv::Vec4f> (v, u) = cv::Vec4f (col[3 * i], col[3 * i + 1], col[3 * i + 2], d);
    }
  auto gs = cv::ximgproc::segmentation::createGraphSegmentation (params.graph_sigma, graph_k,
                                                                 scaledPixels (params.graph_min_pixels, frame.size ()));
  cv::Mat labels;
  gs->processImage (img, labels);
  return labels;
}

/** Each strategy's initial segmentation (res.strategy_segments, res.strategy_segment_source, res.num_large_planes):
 * planes and clusters above the strategy's shares are split by the graph segmentation; segments are the connected
 * pieces of (plane [, graph segment]) or (cluster [, graph segment]). */
void
strategySegmentations (const SelectiveSearchFrame& frame, const PlanarSegmentation& planar,
                       const SelectiveSearchParams& params, ColourImages& colours, SelectiveSearchResult& res)
{
  const int w = frame.width, h = frame.height;
  const std::size_t n = frame.size ();
  std::vector<std::size_t> plane_size (static_cast<std::size_t> (planar.num_planes), 0);
  std::vector<std::size_t> cluster_size (static_cast<std::size_t> (planar.num_clusters), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (planar.plane_of[i] >= 0)
      ++plane_size[static_cast<std::size_t> (planar.plane_of[i])];
    if (planar.cluster_of[i] >= 0)
      ++cluster_size[static_cast<std::size_t> (planar.cluster_of[i])];
  }
  std::map<std::pair<SegmentationColorSpace, float>, cv::Mat> graphs; // graph labels per (colour space, k)
  const long long stride = static_cast<long long> (n) + 1;
  const long long num_planes = planar.num_planes;
  std::vector<long long> key (n, -1);
  std::vector<long long> comp_key;
  const std::size_t num_strategies = params.strategies.size ();
  res.strategy_segments.resize (num_strategies);
  res.strategy_segment_source.resize (num_strategies);
  for (std::size_t s = 0; s < num_strategies; ++s) {
    const SegmentationStrategy& st = params.strategies[s];
    std::vector<char> split (plane_size.size (), 0), split_cluster (cluster_size.size (), 0);
    int num_split = 0, num_split_clusters = 0;
    for (std::size_t k = 0; k < plane_size.size (); ++k) {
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
      if (it == graphs.end ())
        it = graphs.emplace (gk, graphSegmentation (frame, colours.get (st.color_space), st.graph_k, params)).first;
      graph_labels = &it->second;
    }
    std::fill (key.begin (), key.end (), -1);
    for (std::size_t i = 0; i < n; ++i) {
      const int pl = planar.plane_of[i];
      const int cl = planar.cluster_of[i];
      if (pl >= 0) {
        long long sub = 0;
        if (split[static_cast<std::size_t> (pl)])
          sub = 1 + graph_labels->at<int> (static_cast<int> (i) / w, static_cast<int> (i) % w);
        key[i] = pl * stride + sub;
      } else if (cl >= 0) {
        long long sub = 0;
        if (split_cluster[static_cast<std::size_t> (cl)])
          sub = 1 + graph_labels->at<int> (static_cast<int> (i) / w, static_cast<int> (i) % w);
        key[i] = (num_planes + cl) * stride + sub;
      }
    }
    LabelImage& seg = res.strategy_segments[s];
    seg.width = w;
    seg.height = h;
    seg.num_labels
        = connectedComponents (key, w, h, scaledPixels (params.min_segment_pixels, n), seg.labels, &comp_key);
    std::vector<int>& source = res.strategy_segment_source[s];
    source.resize (comp_key.size ());
    for (std::size_t c = 0; c < comp_key.size (); ++c) {
      const long long pl = comp_key[c] / stride;
      source[c] = pl >= num_planes ? (comp_key[c] % stride != 0 ? 3 : 2) : (comp_key[c] % stride != 0 ? 1 : 0);
    }
  }
}

/** One hierarchy per strategy and weighting (res.hierarchies, hierarchy_strategy, hierarchy_weighting), unless it
 * repeats an earlier one exactly. */
void
groupStrategies (const SelectiveSearchFrame& frame, float room_yaw, const SelectiveSearchParams& params,
                 ColourImages& colours, SelectiveSearchResult& res)
{
  const std::size_t n = frame.size ();
  std::vector<float> room_xyz (3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f r = uprightToRoom (Eigen::Map<const Eigen::Vector3f> (frame.xyz + 3 * i), room_yaw);
    room_xyz[3 * i] = r.x ();
    room_xyz[3 * i + 1] = r.y ();
    room_xyz[3 * i + 2] = r.z ();
  }
  for (std::size_t s = 0; s < params.strategies.size (); ++s) {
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
        = computeInitialRegions (seg, room_xyz.data (), colours.get (st.color_space).data (), params.color_bins);
    const std::vector<std::pair<int, int>> adjacency = regionAdjacency (seg, params.adjacency_radius);
    const GroupingScene scene = groupingScene (initial);
    for (const std::size_t k : todo) {
      res.hierarchies.push_back (groupRegions (initial, adjacency, params.weightings[k], scene));
      res.hierarchy_strategy.push_back (static_cast<int> (s));
      res.hierarchy_weighting.push_back (static_cast<int> (k));
    }
  }
}

/** The regions' boxes in rank order (tight, then floor-extended), duplicates out, scored by rank
 * (res.num_boxes_before_duplicates, proposal_region, proposal_floor). */
std::vector<OrientedBox3D>
rankedProposals (float room_yaw, float floor_height, const SelectiveSearchParams& params, SelectiveSearchResult& res)
{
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
  return out;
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

std::size_t
validateSelectiveSearchInput (const SelectiveSearchFrame& frame, float room_yaw, float floor_height,
                              const SelectiveSearchParams& params, const char* where)
{
  validateSelectiveSearchParams (params, where);
  if (!std::isfinite (room_yaw) || !std::isfinite (floor_height))
    DSS_THROW (InvalidInput, where, "room yaw and floor height must be finite");
  const std::size_t n = frame.size ();
  if (n == 0 || frame.width <= 0 || frame.height <= 0)
    DSS_THROW (InvalidInput, where, "empty input cloud");
  if (frame.height < 2)
    DSS_THROW (InvalidInput, where, "the input cloud is not organised");
  if (!frame.xyz || !frame.rgb)
    DSS_THROW (InvalidInput, where, "null point or colour array");
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i)
    valid += std::isfinite (frame.xyz[3 * i]) && std::isfinite (frame.xyz[3 * i + 1])
             && std::isfinite (frame.xyz[3 * i + 2]);
  if (valid < static_cast<std::size_t> (std::max (1, params.min_valid_points)))
    DSS_THROW (InvalidInput, where,
               "only " + std::to_string (valid) + " finite points (need "
                   + std::to_string (std::max (1, params.min_valid_points)) + ")");
  return valid;
}

void
fillSmallHoles (const float* xyz, int w, int h, int r, float* filled)
{
  const int need = ((2 * r + 1) * (2 * r + 1)) / 3;
  std::vector<float> depths;
  std::vector<int> nb;
  auto point = [xyz] (std::size_t i) { return Eigen::Map<const Eigen::Vector3f> (xyz + 3 * i); };
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (std::isfinite (xyz[3 * (static_cast<std::size_t> (v) * w + u) + 2]))
        continue;
      depths.clear ();
      nb.clear ();
      for (int dv = -r; dv <= r; ++dv)
        for (int du = -r; du <= r; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || uu >= w || vv < 0 || vv >= h)
            continue;
          const int j = vv * w + uu;
          const float z = xyz[3 * static_cast<std::size_t> (j) + 2];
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
          sum += point (static_cast<std::size_t> (nb[k]));
          ++cnt;
        }
      Eigen::Map<Eigen::Vector3f> (filled + 3 * (static_cast<std::size_t> (v) * w + u))
          = sum / static_cast<float> (cnt);
    }
}

void
growPlanes (const float* xyz, int w, int h, const std::vector<Eigen::Vector4f>& planes, int steps, float distance,
            std::vector<int>& plane_of)
{
  const std::size_t n = static_cast<std::size_t> (w) * h;
  if (steps <= 0 || planes.empty ())
    return;
  std::vector<int> frontier, next;
  for (std::size_t i = 0; i < n; ++i)
    if (plane_of[i] >= 0)
      frontier.push_back (static_cast<int> (i));
  for (int step = 0; step < steps && !frontier.empty (); ++step) {
    next.clear ();
    for (const int i : frontier) {
      const int pl = plane_of[static_cast<std::size_t> (i)];
      const Eigen::Vector4f& m = planes[static_cast<std::size_t> (pl)];
      const int u = i % w, v = i / w;
      const int nb[4][2] = {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[0] >= w || q[1] < 0 || q[1] >= h)
          continue;
        const std::size_t j = static_cast<std::size_t> (q[1]) * w + q[0];
        const float px = xyz[3 * j], py = xyz[3 * j + 1], pz = xyz[3 * j + 2];
        if (plane_of[j] >= 0 || !std::isfinite (pz))
          continue;
        const float dist = std::abs (m[0] * px + m[1] * py + m[2] * pz + m[3]);
        if (dist <= distance * std::max (1.f, pz * pz)) {
          plane_of[j] = pl;
          next.push_back (static_cast<int> (j));
        }
      }
    }
    frontier.swap (next);
  }
}

std::vector<OrientedBox3D>
selectiveSearch3D (const SelectiveSearchFrame& frame, const PlanarSegmentation& planar, float room_yaw,
                   float floor_height, const SelectiveSearchParams& params, SelectiveSearchResult* result)
{
  static const char* where = "pcl::dss::selectiveSearch3D";
  const std::size_t valid = validateSelectiveSearchInput (frame, room_yaw, floor_height, params, where);
  if (planar.plane_of.size () != frame.size () || planar.cluster_of.size () != frame.size ())
    DSS_THROW (InvalidInput, where,
               "the planar segmentation has " + std::to_string (planar.plane_of.size ()) + " plane and "
                   + std::to_string (planar.cluster_of.size ()) + " cluster labels for "
                   + std::to_string (frame.size ()) + " pixels");
  SelectiveSearchResult local;
  SelectiveSearchResult& res = result ? *result : local;
  res = SelectiveSearchResult ();
  res.room_yaw = room_yaw;
  res.floor_height = floor_height;
  res.num_valid_points = static_cast<int> (valid);
  res.num_normals = planar.num_normals;
  res.num_planes = planar.num_planes;
  const auto t0 = std::chrono::steady_clock::now ();
  ColourImages colours (frame);
  strategySegmentations (frame, planar, params, colours, res);
  res.segments = res.strategy_segments.front ();
  res.segment_source = res.strategy_segment_source.front ();
  res.seconds_segmentation = secondsSince (t0);

  const auto t1 = std::chrono::steady_clock::now ();
  groupStrategies (frame, room_yaw, params, colours, res);
  std::vector<OrientedBox3D> out = rankedProposals (room_yaw, floor_height, params, res);
  res.seconds_grouping = secondsSince (t1);
  return out;
}

} // namespace dss
} // namespace pcl
