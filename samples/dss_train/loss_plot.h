/*
 * pcl_dss: dss_train's loss curve: the JSON-lines training log drawn as an RGB picture with OpenCV (written through
 * pcl_dss_io's image writer, so only where io is built).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dss_train {

/** One curve of the plot: (iteration, value) points, the legend name and a colour. */
struct Curve
{
  std::string key;   ///< the log's key ("cls_loss_l1")
  std::string label; ///< the legend's name ("cls l1")
  std::uint8_t r, g, b;
  std::vector<double> x, y;
};

/** What the plot shows of a training log: the loss curves, where the learning rate changed, how many lines. */
struct LossLog
{
  std::vector<Curve> curves;
  /** Iterations whose "lr" differs from the previous line's, and the new rate. */
  std::vector<double> lr_step_x, lr_step_value;
  std::size_t lines = 0; ///< log lines with an "iteration"
};

/** The curves of "loss", "cls_loss_l1", "reg_loss_l1", "cls_loss_l2", "reg_loss_l2" in a JSON-lines log (lines that
 * do not parse are skipped) and the learning-rate steps of its "lr". Throws pcl::dss::IOError when the file cannot
 * be read or holds no line. */
LossLog
readLossLog (const std::string& log_path);

/** The curves of \ref readLossLog alone. */
std::vector<Curve>
readLossCurves (const std::string& log_path);

/** The moving average of \a y over \a window points centred on each (shorter at the ends; non-finite values are
 * left out). */
std::vector<double>
movingAverage (const std::vector<double>& y, std::size_t window);

/** The smoothing window of a run of \a points: 1 % of them, at least 20 (at most \a points). */
std::size_t
smoothingWindow (std::size_t points);

/** An RGB raster (3 bytes a pixel, row-major) of \a width x \a height: the curves on a log-scale y axis (decade
 * labels, light minor ticks), iteration ticks on x, axis titles, each curve faint raw and bold smoothed
 * (\ref smoothingWindow), the learning-rate steps as dashed vertical lines, a title with the number of iterations
 * and a legend with the curves' names right of the plot. Throws pcl::dss::InvalidInput for a size under 320 x 200. */
std::vector<std::uint8_t>
drawLossCurves (const LossLog& log, int width, int height);

} // namespace dss_train
