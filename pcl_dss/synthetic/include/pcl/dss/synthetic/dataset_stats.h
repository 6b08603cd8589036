/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/synthetic/dataset.h>

#include <Eigen/Core>

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace dataset {

/** \brief Summary statistics of a set of frames (see \ref formatStats). */
struct DatasetStats
{
  struct Summary
  {
    int n = 0;
    double mean = 0, min = 0, p10 = 0, median = 0, p90 = 0, max = 0;
  };
  struct ClassStats
  {
    int count = 0;
    Eigen::Vector3f mean_size = Eigen::Vector3f::Zero (); ///< footprint long side, short side, height (m)
    Eigen::Vector3f p10_size = Eigen::Vector3f::Zero (), p90_size = Eigen::Vector3f::Zero ();
    int best_anchor = -1;              ///< anchor type (paperAnchorTypes) best matching most boxes of the class
    float mean_anchor_iou = 0;         ///< mean over the boxes of the best centred, aligned IoU with any anchor
    float anchor_match = 0;            ///< share of boxes whose best anchor IoU reaches 0.35 (RPN positive threshold)
    float occluded = 0, truncated = 0; ///< shares among the boxes with known values
    int median_points = 0;             ///< median visible points (-1 unknown)
  };
  int frames = 0, boxes = 0;
  Summary objects_per_frame, missing_depth;
  float share_5_to_15 = 0;              ///< frames with 5 to 15 labelled objects
  float occluded = 0, truncated = 0;    ///< over all boxes with known values (-1: none known)
  int known_visibility = 0;             ///< boxes with occlusion / truncation known
  std::array<ClassStats, 20> classes{}; ///< by label (0 unused)
  std::vector<std::pair<std::string, int>> scene_types, sensors;
  float anchor_match = 0, mean_anchor_iou = 0;
};

/** \brief Statistics of \a records. */
DatasetStats
computeStats (const std::vector<SceneRecord>& records);

/** \brief Best centred, axis-aligned IoU of a box of full sizes \a size with any of the 19 anchors, trying both
 * footprint orientations. \return the IoU; \a type gets the anchor index. */
float
bestAnchorIoU (const Eigen::Vector3f& size, int& type);

/** \brief Human-readable report of \a synth; \a real (may be empty) adds the real frames' missing-depth shares and
 * their class counts for comparison. */
std::string
formatStats (const DatasetStats& synth, const std::string& synth_title, const std::vector<SceneRecord>& real);

/** \brief The statistics as a JSON document (same content as \ref formatStats). */
std::string
statsJSON (const DatasetStats& synth, const std::vector<SceneRecord>& real);

} // namespace dataset
} // namespace dss
} // namespace pcl
