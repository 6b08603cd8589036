/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/classes.h>

#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Boxes of one image: detections / proposals (with scores) or ground truth. Index = image id. */
using BoxesPerImage = std::vector<OrientedBox3DVector>;

/** \brief A precision-recall curve and its average precision for one class. */
struct APResult
{
  int label = 0;
  int num_gt = 0;               ///< ground-truth boxes of this class over all images
  int num_det = 0;              ///< detections of this class over all images
  std::vector<float> precision; ///< after each detection, by descending score
  std::vector<float> recall;
  float ap = 0.f; ///< NaN when the class has no ground truth (excluded from mAP)
};

/** \brief VOC-style average precision of \a label over a dataset.
 *
 * Detections of that label from all images are sorted by descending score (stable: ties keep image order, then
 * in-image order); each is matched to the ground truth of the same image and label with the highest IoU, whether or
 * not an earlier detection took it (the VOC devkit's and the SUN RGB-D toolbox's rule, also VoteNet's eval_det): a
 * true positive if that IoU >= \a iou_threshold and the ground truth is not taken yet (it is then taken), else a
 * false positive (duplicates, and a detection whose best match is taken even when another ground truth overlaps it
 * enough). A detection overlapping no ground truth is never a true positive, whatever the threshold.
 * AP is the area under the monotone precision envelope (VOC 2010+ "all points").
 * A class with no ground truth gets ap = NaN and is left out of \ref meanAP.
 */
APResult
averagePrecision (const BoxesPerImage& detections, const BoxesPerImage& ground_truth, int label,
                  float iou_threshold = 0.25f);

/** \brief AP of labels 1..19 (index 0 unused, label = 0). */
std::vector<APResult>
evaluateDetections (const BoxesPerImage& detections, const BoxesPerImage& ground_truth, float iou_threshold = 0.25f);

/** \brief Mean of the finite APs of labels 1..19 (NaN if none). */
float
meanAP (const std::vector<APResult>& results);

/** \brief Proposal quality over a dataset (RPN / 3D-SS). */
struct ProposalStats
{
  int num_gt = 0;
  float recall = 0.f;              ///< share of ground truth with a proposal of IoU >= threshold
  float abo = 0.f;                 ///< average best overlap over ground truth
  float mean_proposals = 0.f;      ///< proposals per image used
  std::vector<int> class_num_gt;   ///< per label 0..19
  std::vector<float> class_recall; ///< per label 0..19 (NaN where no ground truth)
  std::vector<float> class_abo;    ///< per label 0..19
  std::vector<float> best_iou;     ///< best IoU of every ground-truth box, in image order
};

/** \brief Recall at \a iou_threshold and ABO of the first \a max_proposals proposals of each image (proposals are
 * used in the order given; sort them by score first). Ground truth of label 0 is ignored unless \a all_labels. */
ProposalStats
evaluateProposals (const BoxesPerImage& proposals, const BoxesPerImage& ground_truth, float iou_threshold = 0.25f,
                   int max_proposals = 2000, bool all_labels = false);

/** \brief Recall as a function of the IoU threshold, from best_iou of \ref evaluateProposals:
 * one value per entry of \a thresholds. */
std::vector<float>
recallCurve (const std::vector<float>& best_iou, const std::vector<float>& thresholds);

/** \brief A text table in the layout of the paper's tables: one row per method, one column per class
 * (bathtub ... toilet), then mAP. \a values[row][label-1] in [0, 1] (printed as percentages); NaN prints as "-". */
std::string
formatClassTable (const std::vector<std::string>& row_names, const std::vector<std::vector<float>>& values,
                  const std::string& last_column = "mAP");

} // namespace dss
} // namespace pcl
