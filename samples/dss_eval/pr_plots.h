/*
 * pcl_dss: dss_eval's precision-recall pictures (OpenCV drawing; written with pcl_dss_io's writePNG).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/evaluation.h>

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace eval {

/** \brief One class's precision-recall curves, one line per method (legend: name and AP), recall on x and
 * precision on y, both 0..1, in a \a width x \a height BGR picture titled \a title. A curve of a class without
 * ground truth is not drawn (the legend says "no ground truth"). \a curves[m] may be null (not drawn). */
cv::Mat
plotPrecisionRecall (const std::string& title, const std::vector<std::string>& names,
                     const std::vector<const APResult*>& curves, int width = 640, int height = 480);

/** \brief The 19 classes' plots in a grid of 5 x 4 panels of \a panel_width x \a panel_height under a title line.
 * \a per_method[m] holds the APResults of method m indexed by label 0..19. */
cv::Mat
plotSummaryGrid (const std::string& title, const std::vector<std::string>& names,
                 const std::vector<const std::vector<APResult>*>& per_method, int panel_width = 320,
                 int panel_height = 240);

} // namespace eval
} // namespace dss
} // namespace pcl
