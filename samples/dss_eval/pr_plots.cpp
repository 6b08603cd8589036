/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pr_plots.h"

#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pcl {
namespace dss {
namespace eval {

namespace {

const cv::Scalar kBlack (0, 0, 0), kGrid (225, 225, 225);

/** Line colours of the methods (BGR), in order. */
cv::Scalar
methodColour (std::size_t m)
{
  static const cv::Scalar c[]
      = {{200, 60, 20}, {30, 30, 220}, {40, 160, 40}, {160, 40, 160}, {20, 150, 200}, {120, 120, 120}};
  return c[m % (sizeof (c) / sizeof (c[0]))];
}

std::string
oneDecimal (double v)
{
  char buf[32];
  std::snprintf (buf, sizeof (buf), "%.1f", v);
  return buf;
}

} // namespace

cv::Mat
plotPrecisionRecall (const std::string& title, const std::vector<std::string>& names,
                     const std::vector<const APResult*>& curves, int width, int height)
{
  if (names.size () != curves.size ())
    DSS_THROW (InvalidInput, "pcl::dss::eval::plotPrecisionRecall", "one name per curve needed");
  if (width < 160 || height < 120)
    DSS_THROW (InvalidInput, "pcl::dss::eval::plotPrecisionRecall", "picture smaller than 160 x 120");
  const double font = std::max (0.3, height / 1200.0);
  const int left = static_cast<int> (width * 0.11), right = static_cast<int> (width * 0.04);
  const int top = static_cast<int> (height * 0.09), bottom = static_cast<int> (height * 0.11);
  cv::Mat img (height, width, CV_8UC3, cv::Scalar (255, 255, 255));
  auto px = [&] (double recall, double precision) {
    return cv::Point (left + static_cast<int> (std::lround (recall * (width - left - right))),
                      height - bottom - static_cast<int> (std::lround (precision * (height - top - bottom))));
  };
  for (int k = 0; k <= 10; ++k) {
    const double f = k / 10.0;
    cv::line (img, px (f, 0.0), px (f, 1.0), kGrid, 1);
    cv::line (img, px (0.0, f), px (1.0, f), kGrid, 1);
    if (k % 5 == 0) {
      const std::string t = oneDecimal (f);
      cv::putText (img, t, px (f, 0.0) + cv::Point (-8, static_cast<int> (bottom * 0.45)), cv::FONT_HERSHEY_SIMPLEX,
                   font, kBlack, 1, cv::LINE_AA);
      cv::putText (img, t, px (0.0, f) + cv::Point (-static_cast<int> (left * 0.8), 4), cv::FONT_HERSHEY_SIMPLEX, font,
                   kBlack, 1, cv::LINE_AA);
    }
  }
  cv::rectangle (img, px (0.0, 0.0), px (1.0, 1.0), kBlack, 1);
  // the axis names and the title on the line above the plot: "precision" over the y axis, the title after it
  const int head_y = static_cast<int> (top * 0.7);
  cv::putText (img, "precision", cv::Point (2, head_y), cv::FONT_HERSHEY_SIMPLEX, font, kBlack, 1, cv::LINE_AA);
  cv::putText (img, title, cv::Point (left + static_cast<int> (width * 0.08), head_y), cv::FONT_HERSHEY_SIMPLEX,
               font * 1.2, kBlack, 1, cv::LINE_AA);
  cv::putText (img, "recall", px (0.45, 0.0) + cv::Point (0, static_cast<int> (bottom * 0.9)), cv::FONT_HERSHEY_SIMPLEX,
               font, kBlack, 1, cv::LINE_AA);
  const int line_h = static_cast<int> (std::lround (40 * font));
  std::vector<std::string> legends;
  for (std::size_t m = 0; m < curves.size (); ++m) {
    const cv::Scalar colour = methodColour (m);
    const APResult* c = curves[m];
    std::string legend = names[m];
    if (!c)
      legend += ": -";
    else if (c->num_gt == 0)
      legend += ": no ground truth";
    else {
      legend += ": AP " + oneDecimal (100.0 * c->ap);
      // the curve: one point per detection (recall, precision), drawn only where it moves a pixel
      std::vector<cv::Point> pts;
      pts.reserve (std::min<std::size_t> (c->precision.size () + 1, 4096));
      for (std::size_t i = 0; i < c->precision.size (); ++i) {
        const cv::Point p = px (c->recall[i], c->precision[i]);
        if (pts.empty () || p != pts.back ())
          pts.push_back (p);
      }
      if (pts.size () == 1)
        cv::circle (img, pts[0], 2, colour, cv::FILLED, cv::LINE_AA);
      else if (!pts.empty ())
        cv::polylines (img, pts, false, colour, 2, cv::LINE_AA);
    }
    legends.push_back (legend);
  }
  // the legend in the lower left corner, on white so that curves under it do not hide it
  int text_w = 0;
  for (const std::string& l : legends)
    text_w = std::max (text_w, cv::getTextSize (l, cv::FONT_HERSHEY_SIMPLEX, font, 1, nullptr).width);
  const cv::Point corner = px (0.0, 0.0) + cv::Point (4, -4);
  const int box_h = line_h * static_cast<int> (legends.size ()) + line_h / 2;
  cv::rectangle (img, cv::Rect (corner.x, corner.y - box_h, text_w + line_h + 16, box_h), cv::Scalar (255, 255, 255),
                 cv::FILLED);
  cv::rectangle (img, cv::Rect (corner.x, corner.y - box_h, text_w + line_h + 16, box_h), kGrid, 1);
  for (std::size_t m = 0; m < legends.size (); ++m) {
    const cv::Point at = corner + cv::Point (4, -static_cast<int> (line_h * (legends.size () - m - 1)) - line_h / 2);
    cv::line (img, at + cv::Point (0, -4), at + cv::Point (line_h, -4), methodColour (m), 2);
    cv::putText (img, legends[m], at + cv::Point (line_h + 6, 0), cv::FONT_HERSHEY_SIMPLEX, font, kBlack, 1,
                 cv::LINE_AA);
  }
  return img;
}

cv::Mat
plotSummaryGrid (const std::string& title, const std::vector<std::string>& names,
                 const std::vector<const std::vector<APResult>*>& per_method, int panel_width, int panel_height)
{
  constexpr int kCols = 5, kRows = 4;
  const int head = 40;
  cv::Mat grid (head + kRows * panel_height, kCols * panel_width, CV_8UC3, cv::Scalar (255, 255, 255));
  cv::putText (grid, title, cv::Point (10, 28), cv::FONT_HERSHEY_SIMPLEX, 0.8, kBlack, 2, cv::LINE_AA);
  for (int l = 1; l <= kNumClasses; ++l) {
    std::vector<const APResult*> curves;
    for (const std::vector<APResult>* m : per_method)
      curves.push_back (m ? &m->at (static_cast<std::size_t> (l)) : nullptr);
    const cv::Mat panel = plotPrecisionRecall (className (l), names, curves, panel_width, panel_height);
    const int r = (l - 1) / kCols, c = (l - 1) % kCols;
    panel.copyTo (grid (cv::Rect (c * panel_width, head + r * panel_height, panel_width, panel_height)));
  }
  return grid;
}

} // namespace eval
} // namespace dss
} // namespace pcl
