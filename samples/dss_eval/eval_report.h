/*
 * pcl_dss: dss_eval's evaluation and report -- methods' detections against ground truth, the per-class AP tables
 * in the 19- and 10-class layouts at 3D IoU 0.25 and 0.5, as text and JSON (docs/evaluation.md).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/class_layout.h>
#include <pcl/dss/common/evaluation.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace eval {

/** \brief The IoU thresholds of every table: 0.25 (the paper's) and 0.5. */
constexpr std::array<float, 2> kIouThresholds = {0.25f, 0.5f};

/** \brief A --method argument: the row's name and the folder of its detections (FOLDER/<frame>.json). */
struct MethodSpec
{
  std::string name;
  std::string folder;
};

/** \brief Parse "NAME=FOLDER" (the first '=' splits; both parts non-empty).
 * \throws InvalidInput "--method ARG: expected NAME=FOLDER" otherwise. */
MethodSpec
parseMethodSpec (const std::string& arg);

/** \brief What the ground truth holds: boxes per class, and those of classes outside the 19 ("other"). */
struct GroundTruthSummary
{
  std::array<int, kNumClasses + 1> per_class{}; ///< boxes of labels 1..19 (index 0 unused)
  int total = 0;                                ///< boxes of the 19 classes
  int other = 0;                                ///< boxes of any other class (label 0): not evaluated
  std::map<std::string, int> other_names;       ///< their annotated names and counts
};

/** \brief Counts the boxes of \a ground_truth. */
GroundTruthSummary
summarizeGroundTruth (const BoxesPerImage& ground_truth);

/** \brief One method's detections and results. */
struct MethodResult
{
  MethodSpec spec;
  BoxesPerImage detections;              ///< per frame, as read
  std::size_t num_detections = 0;        ///< boxes of the 19 classes over all frames
  std::size_t other_detections = 0;      ///< boxes of label 0: not evaluated
  std::vector<std::string> missing;      ///< frames without a detections file (counted as none)
  std::vector<std::vector<APResult>> ap; ///< [threshold of kIouThresholds][label 0..19]
};

/** \brief Computes \a m.ap (averagePrecision of labels 1..19 at every threshold) on \a threads threads. */
void
evaluateMethods (std::vector<MethodResult>& methods, const BoxesPerImage& ground_truth, int threads);

/** \brief AP per label (20 values, NaN where a class has no ground truth) of threshold index \a t. */
std::vector<float>
apPerLabel (const MethodResult& m, std::size_t t);

/** \brief The text report: a header (frames, ground truth), then one table per layout and threshold (one row per
 * method), then the ground truth per class. */
std::string
formatReport (const std::string& input, std::size_t num_frames, const GroundTruthSummary& gt,
              const std::vector<MethodResult>& methods);

/** \brief The JSON report (schema "pcl_dss.evaluation", version 1; docs/evaluation.md). */
nlohmann::ordered_json
reportJson (const std::string& input, const std::vector<std::string>& frames, const GroundTruthSummary& gt,
            const std::vector<MethodResult>& methods);

} // namespace eval
} // namespace dss
} // namespace pcl
