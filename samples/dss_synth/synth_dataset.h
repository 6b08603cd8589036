/*
 * pcl_dss: dss_synth's dataset layer -- synthetic frames on disk (SUN RGB-D layout plus side information) and the
 * statistics of a set of frames. Private to samples/dss_synth and its tests.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/frame.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace synth_tool {

/** \brief Name of the side-information file in each synthetic frame folder. */
constexpr const char* kInfoFile = "synth_info.json";

/** \brief What \ref writeSyntheticFrame writes besides the SUN RGB-D layout. */
struct FrameWriteOptions
{
  bool color_png = true;  ///< image/<name>.png (lossless); false: .jpg as real SUN RGB-D frames
  bool instances = false; ///< also instances/<name>.png: uint16 instance id per pixel (synth_info.json "objects")
};

/** \brief Write one generated frame atomically into \a folder: the SUN RGB-D layout through saveSUNRGBDFrame
 * (depth/, image/, intrinsics.txt, extrinsics/, scene.txt, annotation3Dfinal/index.json) plus synth_info.json
 * (\ref formatSceneInfoJSON) and optionally instances/. An existing \a folder is replaced; on failure nothing is left
 * behind. \throws IOError, InvalidInput */
void
writeSyntheticFrame (const RGBDFrame& frame, const SyntheticSceneInfo& info, const std::string& folder,
                     const FrameWriteOptions& options = {});

/** \brief synth_info.json: the scene (index, sensor, room, camera, missing-depth share) and every entity with its
 * amodal box (upright frame: centroid, yaw, size), visible pixels / points, occlusion and truncation, and
 * box_index into annotation3Dfinal/index.json (-1 = not in the ground truth). Deterministic text. */
std::string
formatSceneInfoJSON (const RGBDFrame& frame, const SyntheticSceneInfo& info);

/** \brief One ground-truth object as the statistics see it. */
struct ObjectRecord
{
  int label = 0;
  Eigen::Vector3f size = Eigen::Vector3f::Zero (); ///< full sizes along the box axes (w, d, h)
  int visible_points = -1;                         ///< -1 = unknown (real frames)
  float occlusion = -1.f, truncation = -1.f;       ///< -1 = unknown
  bool occluded = false, truncated = false;
};

/** \brief One frame as the statistics see it. */
struct SceneRecord
{
  std::string name, scene_type, sensor;
  bool synthetic = true;
  float missing_depth = 0.f;         ///< share of depth pixels without a measurement
  std::vector<ObjectRecord> objects; ///< ground-truth objects (labels 1..19)
};

/** \brief The record of a frame in memory. */
SceneRecord
recordOf (const RGBDFrame& frame, const SyntheticSceneInfo& info);

/** \brief The record of a frame folder: the SUN RGB-D layout through loadSUNRGBDFrame; occlusion, truncation and
 * visible points from synth_info.json when present (synthetic frames), else unknown (real frames; only boxes of the
 * 19 classes count). \throws IOError naming the file and the problem. */
SceneRecord
readSceneRecord (const std::string& folder);

/** \brief Share of zero (missing) values in \a depth. */
float
missingShare (const std::vector<float>& depth);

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

} // namespace synth_tool
} // namespace dss
} // namespace pcl
