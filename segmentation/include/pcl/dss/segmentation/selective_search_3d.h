/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/filters/room_orientation.h>
#include <pcl/dss/segmentation/hierarchical_grouping.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Colour space of an initial segmentation strategy: the graph segmentation of planes and the colour
 * histograms of the grouping use it (8-bit channels, OpenCV's cv::cvtColor conventions; HSV with the hue over
 * 0..255, i.e. COLOR_RGB2HSV_FULL). */
enum class SegmentationColorSpace
{
  RGB, ///< the camera's R, G, B
  HSV, ///< hue, saturation, value (less sensitive to shading)
  LAB  ///< CIE L*a*b* (perceptually more uniform)
};

/** \brief Name of a colour space: "rgb", "hsv" or "lab". */
const char*
colorSpaceName (SegmentationColorSpace space);

/** \brief The colour space named \a name ("rgb", "hsv", "lab", any case). \throws InvalidInput for another name. */
SegmentationColorSpace
colorSpaceFromName (const std::string& name);

/** \brief One initial segmentation of 3D Selective Search (a diversification strategy in the sense of Uijlings et
 * al. 2013): which planes and which Euclidean clusters are split by the graph-based colour + depth segmentation, in
 * which colour space and with which Felzenszwalb k. Every strategy gives its own segmentation (planes, clusters and
 * normals are shared) and one hierarchy per weighting of \ref SelectiveSearchParams::weightings; all hierarchies' boxes
 * are pooled, ranked and deduplicated together. */
struct SegmentationStrategy
{
  SegmentationColorSpace color_space = SegmentationColorSpace::RGB; ///< of the graph segmentation and histograms
  float graph_k = 300.f;                                            ///< Felzenszwalb's k (larger: larger segments); > 0
  float split_fraction = 0.1f; ///< planes covering more than this share of the image are split; > 0 (>= 1: none)
  /// Euclidean clusters (the non-planar rest) covering more than this share are split likewise; > 0 (>= 1: none).
  /// On noisy far walls the planes often fail and wall and door end up in one cluster.
  float cluster_split_fraction = 1.f;
};

/** \brief The default strategies (the best setting measured on 60 held-out synthetic scenes that stays under
 * 2 s per frame; docs/selective_search.md gives the numbers). */
std::vector<SegmentationStrategy>
defaultSegmentationStrategies ();

/** \brief Parameters of 3D Selective Search (\ref SelectiveSearch3D). Pixel counts are for a 640 x 480 image
 * and scale with the image area. */
struct SelectiveSearchParams
{
  // --- initial segmentation: planes (pcl::OrganizedMultiPlaneSegmentation on integral-image normals)
  int hole_fill_radius = 2;              ///< missing pixels with enough valid neighbours within this window get their
                                         ///< mean point for normal estimation and plane fitting only (0: off);
                                         ///< scattered dropouts otherwise leave most pixels without a normal
  bool normal_covariance = false;        ///< integral-image COVARIANCE_MATRIX normals instead of AVERAGE_3D_GRADIENT
  float normal_smoothing = 10.f;         ///< integral-image normal smoothing size (pixels at 640 wide)
  float normal_max_depth_change = 0.02f; ///< integral-image max depth change factor
  int plane_min_pixels = 800;            ///< a plane needs this many inliers
  float plane_angular_deg = 4.f;         ///< neighbouring normals within this angle join a plane
  float plane_distance = 0.03f;          ///< ... and plane offsets within this (m)
  float plane_max_curvature = 0.02f;     ///< points with higher curvature are not planar
  int plane_grow_pixels = 6;             ///< planes grow this many pixels into unassigned neighbours ...
  float plane_grow_distance = 0.015f;    ///< ... that lie within this (m, times depth^2 beyond 1 m) of the plane
  // --- graph-based colour + depth segmentation of large planes (Felzenszwalb; cv::ximgproc
  // GraphSegmentation); which planes are split, in which colour space and with which k: \a strategies
  float graph_sigma = 0.8f;        ///< Gaussian smoothing before the graph
  int graph_min_pixels = 400;      ///< minimum graph segment size (pixels at 640 x 480)
  float graph_depth_scale = 100.f; ///< depth channel = metres x this, next to the colour channels in 0..255
  /// the initial segmentations (at least one); each gives one hierarchy per weighting, all boxes pooled
  std::vector<SegmentationStrategy> strategies = defaultSegmentationStrategies ();
  // --- the non-planar rest: organised Euclidean clustering (pcl::OrganizedConnectedComponentSegmentation)
  float cluster_distance = 0.01f;      ///< neighbouring pixels closer than this (m) join a cluster ...
  bool cluster_depth_dependent = true; ///< ... times depth^2 (m^-1: 1 cm at 1 m, 9 cm at 3 m; depth quantisation)
  int min_segment_pixels = 60;         ///< segments smaller than this are dropped (pixels at 640 x 480)
  // --- grouping
  int adjacency_radius = 2; ///< segments within this many pixels are adjacent (bridges missing depth)
  int color_bins = 25;      ///< histogram bins per colour channel
  std::vector<SimilarityWeights> weightings = defaultWeightings (); ///< one hierarchy per weighting and strategy
  // --- boxes
  float min_box_size = 0.02f; ///< thinner box extents are grown to this (m)
  float duplicate_iou = 0.9f; ///< boxes above this 3D IoU with a better one are dropped
  int max_proposals = 2000;   ///< at most this many proposals (< 0: all)
  std::uint64_t seed = 1;     ///< the random factor of the ranking
  int min_valid_points = 100; ///< fewer finite points: compute() throws InvalidInput
};

/** \brief What one run produced besides the boxes (for pictures, tests and tuning). */
struct SelectiveSearchResult
{
  LabelImage segments;             ///< initial segmentation of the first strategy (labels per pixel)
  std::vector<int> segment_source; ///< per segment of \a segments: 0 plane, 1 split plane, 2 cluster, 3 split cluster
  std::vector<LabelImage> strategy_segments;             ///< per strategy: its initial segmentation
  std::vector<std::vector<int>> strategy_segment_source; ///< per strategy: per segment, as \a segment_source
  int num_valid_points = 0;                              ///< finite input points
  int num_normals = 0;                                   ///< of those, with a finite normal
  int num_planes = 0;                                    ///< planes found
  int num_large_planes = 0;                              ///< of those, split by the first strategy
  std::vector<std::vector<GroupingRegion>> hierarchies;  ///< per strategy, one per weighting (see hierarchy_*)
  std::vector<int> hierarchy_strategy;                   ///< per hierarchy: its strategy (index into strategy_segments)
  std::vector<int> hierarchy_weighting;                  ///< per hierarchy: its weighting (index into the weightings)
  int num_boxes_before_duplicates = 0; ///< boxes of all hierarchies (tight + floor) before duplicate removal
  std::vector<std::pair<int, int>> proposal_region; ///< per proposal: (hierarchy, region)
  std::vector<char> proposal_floor;                 ///< per proposal: 1 = the floor-extended box
  float room_yaw = 0.f;                             ///< used
  float floor_height = 0.f;                         ///< used
  double seconds_segmentation = 0.0;                ///< wall time of the initial segmentation
  double seconds_grouping = 0.0;                    ///< wall time of grouping, boxes and duplicates
};

/** \brief Check every field of \a params (ranges, non-empty strategies and weightings, known colour spaces);
 * \a where names the caller in the message. Called by selectiveSearch3D; tools call it when they read a parameter
 * file so that a bad value is reported with the file, before any frame is processed.
 * \throws InvalidInput naming the first bad field. */
void
validateSelectiveSearchParams (const SelectiveSearchParams& params, const char* where);

/** \brief The PCL-free body of \ref SelectiveSearch3D on an organised XYZRGB cloud in the upright frame.
 * \throws InvalidInput (not organised, too few valid points, bad parameters). */
std::vector<OrientedBox3D>
selectiveSearch3D (const pcl::PointCloud<pcl::PointXYZRGB>& upright, float room_yaw, float floor_height,
                   const SelectiveSearchParams& params, SelectiveSearchResult* result = nullptr);

/** \brief 3D Selective Search (the Deep Sliding Shapes paper's proposal baseline).
 *
 * Input: an organised cloud in the upright frame (x right, y forward, z up; e.g. DepthImageToPointCloud with
 * PointFrame::UPRIGHT). Initial segmentations: planes by pcl::OrganizedMultiPlaneSegmentation on
 * integral-image normals; the non-planar rest by organised Euclidean clustering; then, per \ref
 * SegmentationStrategy (colour space, k, shares of the image above which a plane or a cluster is split), planes and
 * clusters are split by a graph-based colour + depth segmentation (Felzenszwalb's, standing in for the paper's RGB-D
 * UCM). Hierarchical grouping of adjacent segments of each strategy's segmentation under each of the five weightings of
 * the four similarities (colour in the strategy's colour space, size in pixels, size in 3D, fill) gives regions; each
 * region gives a tight box and a box extended to the floor, oriented with the room. All hierarchies' boxes are
 * ranked together as in Selective Search, near duplicates (3D IoU > 0.9) removed, at most 2000 kept. A
 * hierarchy that would repeat an earlier one exactly (same segmentation, same weighting, and the same colour
 * space or no colour weight) is not computed again. Room yaw and floor height come from \ref
 * setRoomYaw / \ref setFloorHeight or \ref setRoomLayout; otherwise compute() estimates them with \ref
 * RoomOrientation.
 *
 * \code
 * pcl::dss::SelectiveSearch3D<pcl::PointXYZRGB> ss;
 * ss.setInputCloud (upright_cloud);
 * std::vector<pcl::dss::OrientedBox3D> proposals;
 * ss.compute (proposals);   // best first, score descending
 * \endcode
 */
template <typename PointT> class SelectiveSearch3D : public pcl::PCLBase<PointT>
{
protected:
  using pcl::PCLBase<PointT>::input_;

public:
  using PointCloud = pcl::PointCloud<PointT>;
  using Ptr = pcl::shared_ptr<SelectiveSearch3D<PointT>>;
  using ConstPtr = pcl::shared_ptr<const SelectiveSearch3D<PointT>>;

  SelectiveSearch3D () = default;

  /** \brief Parameters. */
  void
  setParams (const SelectiveSearchParams& params)
  {
    params_ = params;
  }
  /** \brief Parameters. */
  const SelectiveSearchParams&
  getParams () const
  {
    return params_;
  }

  /** \brief Yaw of the room's axes about z (radians); boxes are oriented by it. */
  void
  setRoomYaw (float yaw)
  {
    room_yaw_ = yaw;
    has_yaw_ = true;
  }
  /** \brief Height of the floor (z, m) that floor-extended boxes reach down to. */
  void
  setFloorHeight (float z)
  {
    floor_height_ = z;
    has_floor_ = true;
  }
  /** \brief Room yaw and floor height from a \ref RoomOrientation result. */
  void
  setRoomLayout (const RoomLayout& layout)
  {
    setRoomYaw (layout.yaw);
    setFloorHeight (layout.floor_height);
  }
  /** \brief Forget a given yaw / floor height: compute() estimates them again. */
  void
  resetRoomLayout ()
  {
    has_yaw_ = has_floor_ = false;
  }

  /** \brief Maximum number of proposals (default 2000; < 0: all). */
  void
  setMaxProposals (int n)
  {
    params_.max_proposals = n;
  }

  /** \brief Run 3D Selective Search. \a proposals: boxes in the upright frame, best first, label 0, score in
   * (0, 1] descending. \throws InvalidInput for no, empty, unorganised or all-NaN input (fewer than
   * min_valid_points finite points). */
  void
  compute (std::vector<OrientedBox3D>& proposals);

  /** \brief Details of the last compute(). */
  const SelectiveSearchResult&
  getResult () const
  {
    return result_;
  }

protected:
  SelectiveSearchParams params_;
  float room_yaw_ = 0.f;
  float floor_height_ = 0.f;
  bool has_yaw_ = false;
  bool has_floor_ = false;
  SelectiveSearchResult result_;
};

} // namespace dss
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl/dss/segmentation/impl/selective_search_3d.hpp>
#endif
