/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Weights of the four similarities of 3D Selective Search, in the order of ../shared/DESIGN.md:
 * colour-histogram intersection, size in pixels, size in 3D volume, fill. */
struct SimilarityWeights
{
  float color = 1.f;  ///< colour-histogram intersection
  float size = 1.f;   ///< 1 - (pixels_a + pixels_b) / pixels of the image's regions
  float volume = 1.f; ///< 1 - (V_a + V_b) / V_scene (V: volume of a region's box in the room frame)
  float fill = 1.f;   ///< 1 - (V_ab - V_a - V_b) / V_scene, clamped to [0, 1] (V_ab: box of the union)
};

/** \brief The paper's five weightings: [1,0,0,0] [0,1,0,0] [0,0,1,0] [0,0,0,1] [1,1,1,1]. */
std::vector<SimilarityWeights>
defaultWeightings ();

/** \brief An image of segment labels: labels[v * width + u] in 0 .. num_labels-1, or -1 for no segment. */
struct LabelImage
{
  int width = 0;
  int height = 0;
  int num_labels = 0;
  std::vector<int> labels;

  /** \brief Label at pixel (u, v) (no bounds check). */
  int
  at (int u, int v) const
  {
    return labels[static_cast<std::size_t> (v) * width + u];
  }
};

/** \brief One region of the hierarchy: an initial segment or the union of two regions. */
struct GroupingRegion
{
  int pixels = 0;               ///< pixels (= points) of the region
  std::vector<float> histogram; ///< colour counts: 3 channels x bins (each channel sums to \a pixels)
  Eigen::Vector3f min_pt = Eigen::Vector3f::Constant (std::numeric_limits<float>::max ());  ///< room frame
  Eigen::Vector3f max_pt = Eigen::Vector3f::Constant (-std::numeric_limits<float>::max ()); ///< room frame
  int child_a = -1;          ///< index of the first merged region, -1 for an initial segment
  int child_b = -1;          ///< index of the second merged region
  std::vector<int> segments; ///< the initial segments (labels) it is made of, sorted

  /** \brief Volume of the region's box (its extent in the room frame), m^3; 0 for an empty region. */
  double
  volume () const;

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Scene constants of the similarities. */
struct GroupingScene
{
  long long pixels = 0; ///< pixels of all initial segments
  double volume = 0.0;  ///< volume of the box around all initial segments (room frame)
};

/** \brief Adjacent label pairs (a < b, sorted, unique): two segments are adjacent when some pixel of one lies
 * within \a radius pixels of a pixel of the other in both image directions (Chebyshev distance <= radius;
 * radius 1 is the 8-neighbourhood, larger radii bridge small holes of missing depth). \throws InvalidInput
 * for a malformed image. */
std::vector<std::pair<int, int>>
regionAdjacency (const LabelImage& labels, int radius = 1);

/** \brief The initial regions of \a labels: pixel counts, colour histograms (\a bins per channel over 0..255)
 * and extents of the room-frame points \a room_xyz (3 floats per pixel, row-major, same size as the image).
 * \a rgb (3 bytes per pixel) may be null: every pixel then counts as mid-grey.
 * \throws InvalidInput for a malformed image, a labelled pixel with a non-finite point, or bins < 1. */
std::vector<GroupingRegion>
computeInitialRegions (const LabelImage& labels, const float* room_xyz, const std::uint8_t* rgb, int bins = 25);

/** \brief Pixels and volume of the scene made of \a initial. */
GroupingScene
groupingScene (const std::vector<GroupingRegion>& initial);

/** \brief The weighted similarity of two regions (the sum of the weighted similarities, each in [0, 1]). */
double
regionSimilarity (const GroupingRegion& a, const GroupingRegion& b, const SimilarityWeights& w,
                  const GroupingScene& scene);

/** \brief The union of two regions (counts added, extents joined, segments merged). */
GroupingRegion
mergeRegions (const GroupingRegion& a, const GroupingRegion& b);

/** \brief Greedy hierarchical grouping (Uijlings et al. 2013): repeatedly merge the most similar adjacent
 * pair until no adjacent pair is left. Ties go to the pair (a, b), a < b, that is smallest lexicographically;
 * a merged region gets the next index. \return all regions: the initial ones first (in label order), then one
 * per merge in merge order \throws InvalidInput for an adjacency pair outside the regions. */
std::vector<GroupingRegion>
groupRegions (const std::vector<GroupingRegion>& initial, const std::vector<std::pair<int, int>>& adjacency,
              const SimilarityWeights& weights, const GroupingScene& scene);

/** \brief The two boxes of a region, oriented by the room: the tight box of its extent in the room frame
 * (rotated by \a room_yaw about z into the upright frame) and the same box extended down to \a floor_height
 * (unchanged when the region already reaches below the floor). Extents thinner than \a min_size (m) are grown
 * symmetrically to it. */
std::pair<OrientedBox3D, OrientedBox3D>
regionBoxes (const GroupingRegion& region, float room_yaw, float floor_height, float min_size = 0.02f);

/** \brief Points of the upright frame expressed in the room frame (rotation by -room_yaw about z). */
Eigen::Vector3f
uprightToRoom (const Eigen::Vector3f& p, float room_yaw);

/** \brief Selective Search's ranking: in each hierarchy, region i of M gets position M - i (the last merge is
 * 1), multiplied by a uniform random number in (0, 1] drawn from \a seed; regions are listed by increasing
 * value (ties: hierarchy, then region index). \return (hierarchy, region) pairs in rank order. */
std::vector<std::pair<int, int>>
rankRegions (const std::vector<std::vector<GroupingRegion>>& hierarchies, std::uint64_t seed);

/** \brief Greedy removal of near duplicates: the boxes in the order given, a box dropped when its 3D IoU with
 * an already kept box exceeds \a iou_threshold; stops after \a max_boxes kept (< 0: no limit). All boxes must
 * share one yaw modulo 90 degrees (\a room_yaw): NMS then runs in the room frame on its axis-aligned fast
 * path. \return indices of the kept boxes, in order. */
std::vector<int>
removeDuplicateBoxes (const std::vector<OrientedBox3D>& boxes, float room_yaw, float iou_threshold = 0.9f,
                      int max_boxes = -1);

} // namespace dss
} // namespace pcl
