/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/frame.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
/** \brief The synthetic dataset on disk (dss_synth's output): frames in the SUN RGB-D layout plus side information,
 * the split index, the description that allows resuming, and the records the statistics read. PCL-free. */
namespace dataset {

/** \brief Name of the side-information file in each synthetic frame folder. */
constexpr const char* kInfoFile = "synth_info.json";

/** \brief What \ref writeSyntheticFrame writes besides the SUN RGB-D layout. */
struct FrameWriteOptions
{
  bool color_png = true;  ///< image/<name>.png (lossless); false: .jpg as real SUN RGB-D frames
  bool instances = false; ///< also instances/<name>.png: uint16 instance id per pixel (synth_info.json "objects")
};

/** \brief The image and frame-layout coding the dataset needs, supplied by the caller (pcl_dss_synthetic has no
 * image codecs): pcl::dss::sunrgbdDatasetCodec () in <pcl/dss/io/synthetic_dataset_codec.h> gives the SUN RGB-D
 * layout of pcl_dss_io. */
struct DatasetCodec
{
  /** Write \a frame in the SUN RGB-D layout into \a folder (replaced if it exists). */
  std::function<void (const RGBDFrame& frame, const std::string& folder, bool color_png)> write_frame;
  /** Read the frame folder \a folder (depth, camera, boxes, scene type; colour not needed). */
  std::function<RGBDFrame (const std::string& folder)> read_frame;
  /** Write a uint16 image of \a width x \a height (row-major) as a 16-bit PNG at \a path. */
  std::function<void (const std::string& path, int width, int height, const std::uint16_t* data)> write_uint16_png;
};

/** \brief Write one generated frame atomically into \a folder: the SUN RGB-D layout through \a codec
 * (depth/, image/, intrinsics.txt, extrinsics/, scene.txt, annotation3Dfinal/index.json) plus synth_info.json
 * (\ref formatSceneInfoJSON) and optionally instances/. An existing \a folder is replaced; on failure nothing is left
 * behind. \throws IOError, InvalidInput */
void
writeSyntheticFrame (const RGBDFrame& frame, const SyntheticSceneInfo& info, const std::string& folder,
                     const DatasetCodec& codec, const FrameWriteOptions& options = {});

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

/** \brief The record of a frame folder: the SUN RGB-D layout through \a codec; occlusion, truncation and
 * visible points from synth_info.json when present (synthetic frames), else unknown (real frames; only boxes of the
 * 19 classes count). \throws IOError naming the file and the problem. */
SceneRecord
readSceneRecord (const std::string& folder, const DatasetCodec& codec);

/** \brief Share of zero (missing) values in \a depth. */
float
missingShare (const std::vector<float>& depth);

// ---- the dataset's bookkeeping: its index (train.txt / test.txt) and its description (dataset.json)

/** \brief Names listed in a split file, one a line (empty lines skipped); none if the file does not exist.
 * \throws IOError if it exists but cannot be read. */
std::vector<std::string>
readSplitFile (const std::string& path);

/** \brief Add scenes [start, start + count) of \a generator to \a root/train.txt and \a root/test.txt (the split is
 * SyntheticSceneGenerator::isTestScene (index, test_share)), merged with the names already there and sorted, so a
 * dataset can be written in several runs. Atomic writes. \return the numbers of train and test frames listed. */
std::pair<std::size_t, std::size_t>
updateSplitFiles (const std::string& root, const SyntheticSceneGenerator& generator, std::uint64_t start,
                  std::size_t count, double test_share);

/** \brief Write \a root/train.txt and \a root/test.txt listing every frame folder of \a generator found in \a root
 * (a folder named generator.frameName (i) holding intrinsics.txt: frame folders are written atomically, so one that
 * exists is complete), split by SyntheticSceneGenerator::isTestScene (i, test_share), sorted. The index so covers the
 * whole dataset, also frames of an earlier run that was killed before it wrote its index. Atomic writes.
 * \return the numbers of train and test frames listed. \throws IOError if \a root cannot be listed or written. */
std::pair<std::size_t, std::size_t>
rebuildSplitFiles (const std::string& root, const SyntheticSceneGenerator& generator, double test_share);

/** \brief What dataset.json records: every parameter that changes the frames. */
struct DatasetDescription
{
  SyntheticSceneGenerator::Params params;
  std::string sensor = "mixed"; ///< the sensor choice as given (mixed, kv1, kv2, xtion, realsense)
  double test_share = 0.5;
  bool jpg = false;
  bool instances = false;
};

/** \brief Refuse to add frames of other parameters to \a root: if \a root/dataset.json exists and describes other
 * parameters than \a description (seed, sensor, class mix, scale, effects, split, format), throw InvalidInput naming it and each
 * mismatch ("seed: 8 given, 7 in dataset.json"); a malformed one is an IOError. Without dataset.json, \a root must be
 * empty (hidden entries aside): a folder holding files but no description is refused (InvalidInput), since the
 * parameters of its frames are unknown. dss_synth writes dataset.json before its first frame. */
void
checkDatasetDescription (const std::string& root, const DatasetDescription& description);

/** \brief Write \a root/dataset.json (atomically): \a description and the frame counts. */
void
writeDatasetDescription (const std::string& root, const DatasetDescription& description, std::size_t train,
                         std::size_t test);

} // namespace dataset
} // namespace dss
} // namespace pcl
