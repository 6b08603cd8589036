/*
 * pcl_dss: dss_train's loss curve: the JSON-lines training log drawn as an RGB picture (written through
 * pcl_dss_io's image writer, so only where io is built).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dss_train {

/** One curve of the plot: (iteration, value) points and a colour. */
struct Curve
{
  std::string key;
  std::uint8_t r, g, b;
  std::vector<double> x, y;
};

/** The curves of "loss", "cls_loss_l1", "reg_loss_l1", "cls_loss_l2", "reg_loss_l2" in a JSON-lines log (lines that
 * do not parse are skipped). Throws pcl::dss::IOError when the file cannot be read or holds no line. */
std::vector<Curve>
readLossCurves (const std::string& log_path);

/** An RGB raster (3 bytes a pixel) of \a width x \a height with the curves on a log-scale y axis, a light grid per
 * decade and a legend strip of the curves' colours at the top. */
std::vector<std::uint8_t>
drawLossCurves (const std::vector<Curve>& curves, int width, int height);

} // namespace dss_train
