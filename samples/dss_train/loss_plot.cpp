/*
 * pcl_dss: dss_train's loss curve (see loss_plot.h). Drawn with OpenCV in R G B channel order (the colours are given
 * as (r, g, b) scalars and the bytes are handed to the image writer as RGB).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "loss_plot.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace dss_train {

LossLog
readLossLog (const std::string& log_path)
{
  LossLog log;
  log.curves = {{"loss", "loss", 0, 0, 0, {}, {}},
                {"cls_loss_l1", "cls l1", 31, 119, 180, {}, {}},
                {"reg_loss_l1", "reg l1", 44, 160, 44, {}, {}},
                {"cls_loss_l2", "cls l2", 214, 39, 40, {}, {}},
                {"reg_loss_l2", "reg l2", 255, 127, 14, {}, {}}};
  std::istringstream in (pcl::dss::readFileToString (log_path));
  std::string line;
  bool have_lr = false;
  double lr = 0;
  while (std::getline (in, line)) {
    const nlohmann::json j = nlohmann::json::parse (line, nullptr, false);
    if (j.is_discarded () || !j.is_object () || !j.contains ("iteration") || !j["iteration"].is_number ())
      continue;
    ++log.lines;
    const double it = j["iteration"].get<double> ();
    for (Curve& k : log.curves)
      if (j.contains (k.key) && j[k.key].is_number ()) {
        k.x.push_back (it);
        k.y.push_back (j[k.key].get<double> ());
      }
    if (j.contains ("lr") && j["lr"].is_number ()) {
      const double v = j["lr"].get<double> ();
      if (have_lr && v != lr) {
        log.lr_step_x.push_back (it);
        log.lr_step_value.push_back (v);
      }
      have_lr = true;
      lr = v;
    }
  }
  if (log.lines == 0)
    throw pcl::dss::IOError (log_path, "no training log lines (JSON objects with an \"iteration\")");
  return log;
}

std::vector<Curve>
readLossCurves (const std::string& log_path)
{
  return readLossLog (log_path).curves;
}

std::vector<double>
movingAverage (const std::vector<double>& y, std::size_t window)
{
  // prefix sums of the finite values and of their count: each mean is one difference of each
  std::vector<double> sum (y.size () + 1, 0.0), count (y.size () + 1, 0.0);
  for (std::size_t i = 0; i < y.size (); ++i) {
    const bool ok = std::isfinite (y[i]);
    sum[i + 1] = sum[i] + (ok ? y[i] : 0.0);
    count[i + 1] = count[i] + (ok ? 1.0 : 0.0);
  }
  const std::size_t half = std::max<std::size_t> (window, 1) / 2;
  std::vector<double> out (y.size (), std::nan (""));
  for (std::size_t i = 0; i < y.size (); ++i) {
    const std::size_t a = i >= half ? i - half : 0, b = std::min (y.size (), i + half + 1);
    if (count[b] > count[a])
      out[i] = (sum[b] - sum[a]) / (count[b] - count[a]);
  }
  return out;
}

std::size_t
smoothingWindow (std::size_t points)
{
  return std::min (points, std::max<std::size_t> (20, (points + 50) / 100));
}

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

/** "0.01", "1", "100" for the decades within 1e-4 .. 1e4, "1e-5" beyond. */
std::string
decadeLabel (int d)
{
  char buf[32];
  if (d >= 0 && d <= 4)
    std::snprintf (buf, sizeof (buf), "%.0f", std::pow (10.0, d));
  else if (d < 0 && d >= -4)
    std::snprintf (buf, sizeof (buf), "%.*f", -d, std::pow (10.0, d));
  else
    std::snprintf (buf, sizeof (buf), "1e%d", d);
  return buf;
}

/** A 1, 2 or 5 times a power of ten step giving about \a ticks intervals over \a range. */
double
niceStep (double range, int ticks)
{
  const double raw = range / std::max (ticks, 1);
  const double p = std::pow (10.0, std::floor (std::log10 (raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw)
      return m * p;
  return 10 * p;
}

/** \a c blended towards white, keeping \a share of it (the faint raw curves). */
cv::Scalar
faint (const Curve& c, double share)
{
  auto f = [share] (std::uint8_t v) { return 255 - (255 - v) * share; };
  return {f (c.r), f (c.g), f (c.b)};
}

struct Text
{
  double scale;
  int thickness;
  cv::Size
  size (const std::string& s) const
  {
    int base = 0;
    return cv::getTextSize (s, kFont, scale, thickness, &base);
  }
  /** \a s with its anchor at \a org: \a ax / \a ay 0 left / top, 0.5 centre, 1 right / bottom. */
  void
  put (cv::Mat& m, const std::string& s, cv::Point org, double ax, double ay, cv::Scalar colour) const
  {
    const cv::Size z = size (s);
    const cv::Point p (org.x - static_cast<int> (ax * z.width), org.y + static_cast<int> ((1 - ay) * z.height));
    cv::putText (m, s, p, kFont, scale, colour, thickness, cv::LINE_AA);
  }
};

void
dashedVLine (cv::Mat& m, int x, int y0, int y1, cv::Scalar colour)
{
  for (int y = y0; y < y1; y += 10)
    cv::line (m, {x, y}, {x, std::min (y + 5, y1)}, colour, 1, cv::LINE_AA);
}

} // namespace

std::vector<std::uint8_t>
drawLossCurves (const LossLog& log, int width, int height)
{
  if (width < 320 || height < 200)
    DSS_THROW (pcl::dss::InvalidInput, "drawLossCurves",
               "a loss plot needs at least 320 x 200 pixels, not " + std::to_string (width) + " x "
                   + std::to_string (height));
  const cv::Scalar black (0, 0, 0), grey (110, 110, 110), grid (225, 225, 225), minor_grid (242, 242, 242);
  cv::Mat m (height, width, CV_8UC3, cv::Scalar (255, 255, 255));
  const Text text{std::clamp (height / 1400.0, 0.38, 0.7), 1};
  const Text title_text{text.scale * 1.25, text.thickness + 1};
  const int th = text.size ("0").height, gap = th / 2 + 3;

  // data range: iterations over every point, decades over the positive finite values
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  std::size_t points = 0;
  for (const Curve& c : log.curves) {
    points = std::max (points, c.x.size ());
    for (std::size_t i = 0; i < c.x.size (); ++i)
      if (c.y[i] > 0 && std::isfinite (c.y[i]) && std::isfinite (c.x[i])) {
        x0 = std::min (x0, c.x[i]);
        x1 = std::max (x1, c.x[i]);
        y0 = std::min (y0, std::log10 (c.y[i]));
        y1 = std::max (y1, std::log10 (c.y[i]));
      }
  }
  if (!(x1 >= x0) || !(y1 >= y0)) { // nothing to draw: an empty frame of one decade
    x0 = 0;
    x1 = 1;
    y0 = y1 = 0;
  }
  int d0 = static_cast<int> (std::floor (y0)), d1 = static_cast<int> (std::ceil (y1));
  d0 = std::max (d0, d1 - 10); // a stray tiny value must not squash the curves
  if (d1 <= d0)
    d1 = d0 + 1;
  if (x1 == x0)
    x1 = x0 + 1;
  if (x0 > 0 && x0 <= 0.02 * (x1 - x0)) // a log from iteration 1: the axis from 0
    x0 = 0;
  const std::size_t window = smoothingWindow (points);

  // layout: title band, y labels and title on the left, x labels and title below, legend column on the right
  int label_w = 0;
  for (int d = d0; d <= d1; ++d)
    label_w = std::max (label_w, text.size (decadeLabel (d)).width);
  int legend_w = text.size ("lr step").width;
  for (const Curve& c : log.curves)
    legend_w = std::max (legend_w, text.size (c.label).width);
  legend_w += 28 + 3 * gap;
  const int left = gap + th + 2 * gap + label_w + 8, right = width - legend_w - gap;
  const int top = 2 * title_text.size ("0").height + 2 * gap, bottom = height - (2 * th + 4 * gap + 8);
  auto px = [&] (double x) { return left + static_cast<int> (std::lround ((x - x0) / (x1 - x0) * (right - left))); };
  auto py = [&] (double v) {
    const double l = std::clamp (std::log10 (v), static_cast<double> (d0), static_cast<double> (d1));
    return bottom - static_cast<int> (std::lround ((l - d0) / (d1 - d0) * (bottom - top)));
  };

  // grid: decades, light minor ticks at 2..9 of each; iteration ticks
  for (int d = d0; d <= d1; ++d) {
    const double v = std::pow (10.0, d);
    for (int k = 2; k <= 9 && d < d1; ++k) {
      const int y = py (k * v);
      cv::line (m, {left, y}, {right, y}, minor_grid, 1);
      cv::line (m, {left - 4, y}, {left, y}, grey, 1);
    }
    const int y = py (v);
    cv::line (m, {left, y}, {right, y}, grid, 1);
    cv::line (m, {left - 8, y}, {left, y}, black, 1);
    text.put (m, decadeLabel (d), {left - 11, y}, 1.0, 0.5, black);
  }
  const double step = niceStep (x1 - x0, std::max (2, (right - left) / 110));
  for (double t = std::ceil (x0 / step) * step; t <= x1 + 1e-9 * step; t += step) {
    const int x = px (t);
    cv::line (m, {x, top}, {x, bottom}, grid, 1);
    cv::line (m, {x, bottom}, {x, bottom + 8}, black, 1);
    char buf[32];
    std::snprintf (buf, sizeof (buf), "%.0f", t);
    text.put (m, buf, {x, bottom + 8 + gap}, 0.5, 0.0, black);
  }

  // learning-rate steps: dashed lines with the new rate at their top
  for (std::size_t i = 0; i < log.lr_step_x.size (); ++i) {
    const int x = px (log.lr_step_x[i]);
    dashedVLine (m, x, top, bottom, grey);
    char buf[32];
    std::snprintf (buf, sizeof (buf), "lr %g", log.lr_step_value[i]);
    text.put (m, buf, {x + 4, top + 3}, 0.0, 0.0, grey);
  }

  // curves: every raw one faint first, then every smoothed one bold on top
  cv::Mat plot = m (cv::Rect (left, top, right - left + 1, bottom - top + 1));
  const cv::Point origin (left, top);
  auto polyline = [&] (const Curve& c, const std::vector<double>& y, cv::Scalar colour, int thickness) {
    std::vector<cv::Point> run;
    auto flush = [&] {
      if (!run.empty ())
        cv::polylines (plot, run, false, colour, thickness, cv::LINE_AA);
      run.clear ();
    };
    for (std::size_t i = 0; i < c.x.size (); ++i) {
      if (!(y[i] > 0) || !std::isfinite (y[i]) || !std::isfinite (c.x[i])) { // a gap in the log scale
        flush ();
        continue;
      }
      run.push_back (cv::Point (px (c.x[i]), py (y[i])) - origin);
    }
    flush ();
  };
  for (const Curve& c : log.curves)
    polyline (c, c.y, faint (c, 0.28), 1);
  for (const Curve& c : log.curves)
    polyline (c, movingAverage (c.y, window), cv::Scalar (c.r, c.g, c.b), 2);
  cv::rectangle (m, {left, top}, {right, bottom}, black, 1);

  // axis titles and the title
  text.put (m, "iteration", {(left + right) / 2, height - gap}, 0.5, 1.0, black);
  {
    const std::string s = "loss (log scale)";
    const cv::Size z = text.size (s);
    cv::Mat strip (z.height + 2 * gap, z.width + 4, CV_8UC3, cv::Scalar (255, 255, 255)), turned;
    text.put (strip, s, {2, gap}, 0.0, 0.0, black);
    cv::rotate (strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y = std::max (0, (top + bottom) / 2 - turned.rows / 2);
    if (y + turned.rows <= height && gap + turned.cols <= width)
      turned.copyTo (m (cv::Rect (gap / 2, y, turned.cols, turned.rows)));
  }
  char title[160];
  std::snprintf (title, sizeof (title), "training loss, %zu iterations (bold: moving average of %zu)", log.lines,
                 window);
  title_text.put (m, title, {(left + right) / 2, gap}, 0.5, 0.0, black);

  // legend: a bold swatch and the name of each curve with points, and the lr-step dash
  int ly = top + gap;
  const int lx = right + 2 * gap;
  for (const Curve& c : log.curves) {
    if (c.x.empty ())
      continue;
    cv::line (m, {lx, ly + th / 2}, {lx + 24, ly + th / 2}, cv::Scalar (c.r, c.g, c.b), 2, cv::LINE_AA);
    text.put (m, c.label, {lx + 28 + gap, ly + th / 2}, 0.0, 0.5, black);
    ly += th + 2 * gap;
  }
  if (!log.lr_step_x.empty ()) {
    for (int x = lx; x < lx + 24; x += 10)
      cv::line (m, {x, ly + th / 2}, {std::min (x + 5, lx + 24), ly + th / 2}, grey, 1, cv::LINE_AA);
    text.put (m, "lr step", {lx + 28 + gap, ly + th / 2}, 0.0, 0.5, black);
  }

  std::vector<std::uint8_t> rgb (3 * static_cast<std::size_t> (width) * height);
  cv::Mat out (height, width, CV_8UC3, rgb.data ()); // R G B order already
  m.copyTo (out);
  return rgb;
}

} // namespace dss_train
