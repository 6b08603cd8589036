/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/segmentation/hierarchical_grouping.h>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <utility>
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

/** \brief An organised frame in the upright frame, in plain arrays: the input of the PCL-free core of 3D Selective
 * Search. */
struct SelectiveSearchFrame
{
  int width = 0;                     ///< pixels per row
  int height = 0;                    ///< rows
  const float* xyz = nullptr;        ///< 3 floats per pixel (x right, y forward, z up), row-major; NaN = missing
  const std::uint8_t* rgb = nullptr; ///< 3 bytes per pixel (R, G, B)

  /** \brief Number of pixels. */
  std::size_t
  size () const
  {
    return static_cast<std::size_t> (width) * static_cast<std::size_t> (height);
  }
};

/** \brief The part of the initial segmentation that PCL's organised algorithms compute (\ref SelectiveSearch3D does):
 * per pixel its plane (after \ref growPlanes) and, for the rest, its Euclidean cluster. */
struct PlanarSegmentation
{
  std::vector<int> plane_of;   ///< per pixel: plane 0 .. num_planes-1, -1 for none
  int num_planes = 0;          ///< planes found
  std::vector<int> cluster_of; ///< per pixel: cluster 0 .. num_clusters-1 of the non-planar rest, -1 for none
  int num_clusters = 0;        ///< clusters
  int num_normals = 0;         ///< valid pixels with a finite surface normal (for the result)
};

/** \brief Check every field of \a params (ranges, non-empty strategies and weightings, known colour spaces);
 * \a where names the caller in the message. Called by selectiveSearch3D; tools call it when they read a parameter
 * file so that a bad value is reported with the file, before any frame is processed.
 * \throws InvalidInput naming the first bad field. */
void
validateSelectiveSearchParams (const SelectiveSearchParams& params, const char* where);

/** \brief Check the parameters, the room layout (finite) and the frame (organised, at least 2 rows, at least
 * params.min_valid_points finite points). \return the number of finite points. \throws InvalidInput */
std::size_t
validateSelectiveSearchInput (const SelectiveSearchFrame& frame, float room_yaw, float floor_height,
                              const SelectiveSearchParams& params, const char* where);

/** \brief Small holes filled for normal estimation and plane fitting: a missing pixel with at least a third of its
 * (2 \a radius + 1)^2 window valid gets the mean of the window's points whose depth (\a xyz[3 i + 2], the
 * camera-like frame's z) lies within 5 % of the window's median depth.
 * \param[in] xyz 3 floats per pixel, organised \a width x \a height, NaN = missing
 * \param[in,out] filled a copy of \a xyz (same size) whose holes get filled */
void
fillSmallHoles (const float* xyz, int width, int height, int radius, float* filled);

/** \brief Planes grown into the pixels next to them that fit their model (depth edges and normal-less pixels): up to
 * \a steps 4-neighbourhood rings, a pixel joining when its distance to the plane is at most \a distance times
 * max (1, depth^2).
 * \param[in] xyz 3 floats per pixel in the camera-like frame of \a planes (z = depth), NaN = missing
 * \param[in] planes (a, b, c, d) per plane
 * \param[in,out] plane_of per pixel: plane or -1 */
void
growPlanes (const float* xyz, int width, int height, const std::vector<Eigen::Vector4f>& planes, int steps,
            float distance, std::vector<int>& plane_of);

/** \brief The PCL-free core of 3D Selective Search, after the planar segmentation: per strategy the split of large
 * planes and clusters by a graph segmentation and the connected segments; per strategy and weighting the
 * hierarchical grouping; the regions' tight and floor-extended boxes, ranked, duplicates removed.
 * \param[in] frame the upright frame (\ref SelectiveSearchFrame)
 * \param[in] planar its planes and clusters (sizes frame.size ())
 * \return boxes in the upright frame, best first, label 0, score in (0, 1] descending
 * \throws InvalidInput (see \ref validateSelectiveSearchInput; planar of another size) */
std::vector<OrientedBox3D>
selectiveSearch3D (const SelectiveSearchFrame& frame, const PlanarSegmentation& planar, float room_yaw,
                   float floor_height, const SelectiveSearchParams& params, SelectiveSearchResult* result = nullptr);

} // namespace dss
} // namespace pcl
