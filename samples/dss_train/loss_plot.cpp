/*
 * pcl_dss: dss_train's loss curve (see loss_plot.h).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "loss_plot.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace dss_train {

std::vector<Curve>
readLossCurves (const std::string& log_path)
{
  std::vector<Curve> c = {{"loss", 0, 0, 0, {}, {}},
                          {"cls_loss_l1", 31, 119, 180, {}, {}},
                          {"reg_loss_l1", 174, 199, 232, {}, {}},
                          {"cls_loss_l2", 214, 39, 40, {}, {}},
                          {"reg_loss_l2", 255, 152, 150, {}, {}}};
  std::istringstream in (pcl::dss::readFileToString (log_path));
  std::string line;
  std::size_t lines = 0;
  while (std::getline (in, line)) {
    const nlohmann::json j = nlohmann::json::parse (line, nullptr, false);
    if (j.is_discarded () || !j.is_object () || !j.contains ("iteration"))
      continue;
    ++lines;
    for (Curve& k : c)
      if (j.contains (k.key) && j[k.key].is_number ()) {
        k.x.push_back (j["iteration"].get<double> ());
        k.y.push_back (j[k.key].get<double> ());
      }
  }
  if (lines == 0)
    throw pcl::dss::IOError (log_path, "no training log lines (JSON objects with an \"iteration\")");
  return c;
}

std::vector<std::uint8_t>
drawLossCurves (const std::vector<Curve>& curves, int width, int height)
{
  std::vector<std::uint8_t> img (3 * static_cast<std::size_t> (width) * height, 255);
  auto put = [&] (int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= width || y >= height)
      return;
    std::uint8_t* p = &img[3 * (static_cast<std::size_t> (y) * width + x)];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Curve& c : curves)
    for (std::size_t i = 0; i < c.x.size (); ++i)
      if (c.y[i] > 0 && std::isfinite (c.y[i])) {
        x0 = std::min (x0, c.x[i]);
        x1 = std::max (x1, c.x[i]);
        y0 = std::min (y0, std::log10 (c.y[i]));
        y1 = std::max (y1, std::log10 (c.y[i]));
      }
  if (!(x1 >= x0) || !(y1 >= y0))
    return img;
  y0 = std::floor (y0);
  y1 = std::max (std::ceil (y1), y0 + 1);
  if (x1 == x0)
    x1 = x0 + 1;
  const int left = 10, right = width - 10, top = 30, bottom = height - 10;
  auto px = [&] (double x) { return left + static_cast<int> (std::lround ((x - x0) / (x1 - x0) * (right - left))); };
  auto py
      = [&] (double ly) { return bottom - static_cast<int> (std::lround ((ly - y0) / (y1 - y0) * (bottom - top))); };
  for (double d = y0; d <= y1 + 1e-9; d += 1)
    for (int x = left; x <= right; ++x)
      put (x, py (d), 220, 220, 220);
  for (int y = top; y <= bottom; ++y) {
    put (left, y, 120, 120, 120);
    put (right, y, 220, 220, 220);
  }
  for (std::size_t k = 0; k < curves.size (); ++k) {
    const Curve& c = curves[k];
    for (int x = 0; x < 30; ++x)
      for (int y = 8; y < 16; ++y)
        put (left + static_cast<int> (k) * 40 + x, y, c.r, c.g, c.b);
    int lx = -1, ly = -1;
    for (std::size_t i = 0; i < c.x.size (); ++i) {
      if (!(c.y[i] > 0) || !std::isfinite (c.y[i]))
        continue;
      const int x = px (c.x[i]), y = py (std::log10 (c.y[i]));
      if (lx >= 0) { // a line from the previous point (DDA)
        const int n = std::max (std::abs (x - lx), std::abs (y - ly));
        for (int s = 0; s <= n; ++s)
          put (lx + (x - lx) * s / std::max (n, 1), ly + (y - ly) * s / std::max (n, 1), c.r, c.g, c.b);
      } else
        put (x, y, c.r, c.g, c.b);
      lx = x;
      ly = y;
    }
  }
  return img;
}

} // namespace dss_train
