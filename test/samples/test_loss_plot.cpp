/*
 * pcl_dss: dss_train's loss plot (samples/dss_train/loss_plot.h): the log reader against the lines written here,
 * the moving average against a direct sum, and the picture of a synthetic falling log: its size, that it is not
 * blank, that the smoothed curve lies lower on the right than on the left, that the lr step is drawn.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "loss_plot.h"

#include <pcl/dss/common/error.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

/** A log of \a n iterations whose losses fall as exp(-3 i / n) with +-30 % wiggle; the lr drops tenfold after n / 2
 * when \a lr_step. One line that is not JSON and one without "iteration" are mixed in (to be skipped). */
fs::path
writeFallingLog (const std::string& name, int n, bool lr_step)
{
  const fs::path p = fs::temp_directory_path () / ("dss_loss_plot_" + std::to_string (getpid ()) + "_" + name);
  std::ofstream f (p);
  f << "not json\n{\"loss\": 1}\n";
  for (int i = 1; i <= n; ++i) {
    const double fall = std::exp (-3.0 * i / n), wiggle = 1 + 0.3 * std::sin (i * 1.7);
    const double lr = lr_step && i > n / 2 ? 0.001 : 0.01;
    f << "{\"iteration\":" << i << ",\"loss\":" << 4 * fall * wiggle << ",\"cls_loss_l1\":" << fall * wiggle
      << ",\"reg_loss_l1\":" << 0.1 * fall << ",\"cls_loss_l2\":" << 2 * fall * wiggle
      << ",\"reg_loss_l2\":" << 0.5 * fall << ",\"lr\":" << lr << "}\n";
  }
  return p;
}

TEST (LossPlot, ReadsTheCurvesAndTheLearningRateSteps)
{
  const fs::path p = writeFallingLog ("read.jsonl", 50, true);
  const dss_train::LossLog log = dss_train::readLossLog (p.string ());
  EXPECT_EQ (log.lines, 50u);
  ASSERT_EQ (log.curves.size (), 5u);
  const char* keys[] = {"loss", "cls_loss_l1", "reg_loss_l1", "cls_loss_l2", "reg_loss_l2"};
  const char* labels[] = {"loss", "cls l1", "reg l1", "cls l2", "reg l2"};
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ (log.curves[k].key, keys[k]);
    EXPECT_EQ (log.curves[k].label, labels[k]);
    ASSERT_EQ (log.curves[k].x.size (), 50u);
    EXPECT_EQ (log.curves[k].x.front (), 1.0);
    EXPECT_EQ (log.curves[k].x.back (), 50.0);
  }
  EXPECT_NEAR (log.curves[4].y[9], 0.5 * std::exp (-3.0 * 10 / 50), 1e-5);
  ASSERT_EQ (log.lr_step_x.size (), 1u);
  EXPECT_EQ (log.lr_step_x[0], 26.0);
  EXPECT_NEAR (log.lr_step_value[0], 0.001, 1e-12);
  const std::vector<dss_train::Curve> curves = dss_train::readLossCurves (p.string ());
  ASSERT_EQ (curves.size (), 5u);
  EXPECT_EQ (curves[1].y, log.curves[1].y);
  fs::remove (p);
}

TEST (LossPlot, ALogWithoutLinesIsAnIOError)
{
  const fs::path p = fs::temp_directory_path () / ("dss_loss_plot_" + std::to_string (getpid ()) + "_empty.jsonl");
  std::ofstream (p) << "not json\n{\"loss\": 1}\n";
  try {
    dss_train::readLossCurves (p.string ());
    ADD_FAILURE () << "no IOError";
  } catch (const pcl::dss::IOError& e) {
    EXPECT_EQ (e.file (), p.string ());
    EXPECT_NE (std::string (e.what ()).find ("no training log lines"), std::string::npos) << e.what ();
  }
  fs::remove (p);
  EXPECT_THROW (dss_train::readLossLog (p.string ()), pcl::dss::IOError); // gone
}

TEST (LossPlot, MovingAverageIsTheCentredMeanOfTheFiniteValues)
{
  const std::vector<double> y = {1, 2, std::nan (""), 4, 8, 16, 32};
  const std::vector<double> m = dss_train::movingAverage (y, 3);
  ASSERT_EQ (m.size (), y.size ());
  const double want[] = {1.5, 1.5, 3.0, 6.0, 28.0 / 3, 56.0 / 3, 24.0};
  for (std::size_t i = 0; i < y.size (); ++i)
    EXPECT_DOUBLE_EQ (m[i], want[i]) << i;
  EXPECT_EQ (dss_train::smoothingWindow (8), 8u);
  EXPECT_EQ (dss_train::smoothingWindow (100), 20u);
  EXPECT_EQ (dss_train::smoothingWindow (4917), 49u);
  EXPECT_EQ (dss_train::smoothingWindow (100000), 1000u);
}

/** Mean row of the pixels within 40 (summed over R G B) of \a rgb in the columns [x0, x1); their count in \a n. */
double
meanRowOfColour (const std::vector<std::uint8_t>& img, int width, int height, const std::uint8_t rgb[3], int x0, int x1,
                 int& n)
{
  double sum = 0;
  n = 0;
  for (int y = 0; y < height; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* p = &img[3 * (static_cast<std::size_t> (y) * width + x)];
      if (std::abs (p[0] - rgb[0]) + std::abs (p[1] - rgb[1]) + std::abs (p[2] - rgb[2]) < 40) {
        sum += y;
        ++n;
      }
    }
  return n ? sum / n : 0;
}

TEST (LossPlot, AFallingLogIsDrawnFallingWithItsLearningRateStep)
{
  const int w = 640, h = 400;
  const fs::path p = writeFallingLog ("draw.jsonl", 400, true), q = writeFallingLog ("draw_flat_lr.jsonl", 400, false);
  const dss_train::LossLog log = dss_train::readLossLog (p.string ());
  const std::vector<std::uint8_t> img = dss_train::drawLossCurves (log, w, h);
  ASSERT_EQ (img.size (), 3u * w * h);
  std::size_t inked = 0;
  for (std::size_t i = 0; i < img.size (); i += 3)
    inked += img[i] < 200 || img[i + 1] < 200 || img[i + 2] < 200;
  EXPECT_GT (inked, static_cast<std::size_t> (0.02 * w * h)) << "the picture is (nearly) blank";
  EXPECT_LT (inked, static_cast<std::size_t> (0.5 * w * h));

  // the bold cls l1 curve (its colour as read) in a band left and right of the middle; the legend is beyond 3/4
  const dss_train::Curve& c = log.curves[1];
  const std::uint8_t rgb[3] = {c.r, c.g, c.b};
  int nl = 0, nr = 0;
  const double left = meanRowOfColour (img, w, h, rgb, w / 8, w / 3, nl);
  const double right = meanRowOfColour (img, w, h, rgb, w / 2, 3 * w / 4, nr);
  ASSERT_GT (nl, 30);
  ASSERT_GT (nr, 30);
  EXPECT_GT (right, left + 0.1 * h) << "rows: left " << left << ", right " << right;

  // the same log without the lr step gives another picture (the dashed line and its label)
  const std::vector<std::uint8_t> flat = dss_train::drawLossCurves (dss_train::readLossLog (q.string ()), w, h);
  ASSERT_EQ (flat.size (), img.size ());
  EXPECT_NE (flat, img);
  fs::remove (p);
  fs::remove (q);
}

TEST (LossPlot, TooSmallAPictureIsInvalidInput)
{
  dss_train::LossLog log;
  EXPECT_THROW (dss_train::drawLossCurves (log, 100, 400), pcl::dss::InvalidInput);
  EXPECT_THROW (dss_train::drawLossCurves (log, 640, 50), pcl::dss::InvalidInput);
  // no points at all: an empty frame, not a crash
  EXPECT_EQ (dss_train::drawLossCurves (log, 320, 200).size (), 3u * 320 * 200);
}

} // namespace
