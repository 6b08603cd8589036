/*
 * pcl_dss: tests of pcl/dss/common/class_size_stats.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/class_size_stats.h>
#include <pcl/dss/common/error.h>

#include "common_test_utils.h"
#include "dss_test_utils.h"
#include "postprocess_test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {

/** Percentile by the textbook rule, written independently: rank r = p (n - 1) / 100 over the sorted values, then
 * the value at floor(r) plus (r - floor(r)) times the step to the next one (numpy's "linear"), in long double. */
double
referencePercentile (std::vector<double> v, double p)
{
  std::sort (v.begin (), v.end ());
  const long double r = static_cast<long double> (p) * (v.size () - 1) / 100.0L;
  const std::size_t lo = static_cast<std::size_t> (r);
  const std::size_t hi = std::min (lo + 1, v.size () - 1);
  return static_cast<double> (v[lo] + (r - lo) * (static_cast<long double> (v[hi]) - v[lo]));
}

} // namespace

TEST (BoxSizeFeatures, OrderIndependentOfAxes)
{
  const OrientedBox3D a = OrientedBox3D::fromYaw (Eigen::Vector3f::Zero (), 0.f, Eigen::Vector3f (0.3f, 0.8f, 0.4f));
  const OrientedBox3D b = OrientedBox3D::fromYaw (Eigen::Vector3f::Zero (), 1.2f, Eigen::Vector3f (0.8f, 0.3f, 0.4f));
  const auto fa = boxSizeFeatures (a), fb = boxSizeFeatures (b);
  for (int k = 0; k < kNumSizeFeatures; ++k)
    EXPECT_FLOAT_EQ (fa[k], fb[k]) << sizeFeatureNames ()[k];
  EXPECT_FLOAT_EQ (fa[0], 1.6f);
  EXPECT_FLOAT_EQ (fa[1], 0.6f);
  EXPECT_FLOAT_EQ (fa[2], 0.8f);
  EXPECT_FLOAT_EQ (fa[3], 0.6f / 1.6f);
  EXPECT_FLOAT_EQ (fa[4], 0.8f / 1.6f);
}

TEST (ClassSizeStats, PercentilesMatchReference)
{
  std::mt19937 rng (7);
  OrientedBox3DVector boxes = test::trainingBoxes (rng, 57);
  boxes.push_back (OrientedBox3D::fromYaw (Eigen::Vector3f::Zero (), 0.f, Eigen::Vector3f (9.f, 9.f, 9.f), 0));
  for (const auto& pr : std::vector<std::pair<float, float>>{{1.f, 99.f}, {0.f, 100.f}, {10.f, 90.f}, {50.f, 50.f}}) {
    const ClassSizeStats s = ClassSizeStats::fromBoxes (boxes, pr.first, pr.second);
    for (int c = 1; c <= kNumClasses; ++c) {
      std::array<std::vector<double>, 5> vals;
      for (const OrientedBox3D& b : boxes)
        if (b.label == c) {
          const auto f = test::referenceFeatures (b);
          for (int k = 0; k < 5; ++k)
            vals[k].push_back (f[k]);
        }
      const ClassSizeRange& r = s.range (c);
      ASSERT_EQ (r.count, 57);
      for (int k = 0; k < 5; ++k) {
        EXPECT_NEAR (r.low[k], referencePercentile (vals[k], pr.first), 1e-5) << c << " " << k;
        EXPECT_NEAR (r.high[k], referencePercentile (vals[k], pr.second), 1e-5) << c << " " << k;
        if (pr.first == 0.f) {
          EXPECT_FLOAT_EQ (r.low[k], *std::min_element (vals[k].begin (), vals[k].end ()));
          EXPECT_FLOAT_EQ (r.high[k], *std::max_element (vals[k].begin (), vals[k].end ()));
        }
      }
    }
  }
}

TEST (ClassSizeStats, ContainsByEveryFeature)
{
  std::mt19937 rng (3);
  const OrientedBox3DVector boxes = test::trainingBoxes (rng, 400);
  const ClassSizeStats s = ClassSizeStats::fromBoxes (boxes);
  // the training boxes themselves: only the tails beyond 1 % / 99 % of some feature fall outside
  int outside = 0, total = 0;
  for (const OrientedBox3D& b : boxes) {
    ++total;
    const ClassSizeRange& r = s.range (b.label);
    const auto f = test::referenceFeatures (b);
    bool in = true;
    for (int k = 0; k < 5; ++k)
      in = in && f[k] >= r.low[k] && f[k] <= r.high[k];
    EXPECT_EQ (s.contains (b, b.label), in);
    outside += in ? 0 : 1;
  }
  EXPECT_GT (outside, total / 50); // at least the 2 % tails of one feature
  EXPECT_LT (outside, total / 5);  // at most the tails of all five
  const OrientedBox3D huge = OrientedBox3D::fromYaw (Eigen::Vector3f::Zero (), 0.f, Eigen::Vector3f (5.f, 5.f, 5.f));
  EXPECT_FALSE (s.contains (huge, 3));
  EXPECT_TRUE (s.contains (huge, 0));                 // "other" is never pruned
  EXPECT_TRUE (ClassSizeStats ().contains (huge, 3)); // no ranges: everything passes
}

TEST (ClassSizeStats, BadInput)
{
  OrientedBox3DVector b (1, OrientedBox3D::fromYaw (Eigen::Vector3f::Zero (), 0.f, Eigen::Vector3f (1, 1, 1), 20));
  EXPECT_THROW (ClassSizeStats::fromBoxes (b), InvalidInput);
  b[0].label = 2;
  b[0].half_size.x () = 0.f;
  test::expectThrowContains<InvalidInput> ([&] { ClassSizeStats::fromBoxes (b); }, "box 0: sizes");
  b[0].half_size.x () = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (ClassSizeStats::fromBoxes (b), InvalidInput);
  b[0].half_size.x () = 1.f;
  EXPECT_THROW (ClassSizeStats::fromBoxes (b, 60.f, 40.f), InvalidInput);
  EXPECT_THROW (ClassSizeStats::fromBoxes (b, -1.f, 99.f), InvalidInput);
  EXPECT_THROW (ClassSizeStats::fromBoxes (b, 1.f, 101.f), InvalidInput);
  ClassSizeStats s;
  EXPECT_THROW (s.range (0), InvalidInput);
  EXPECT_THROW (s.range (20), InvalidInput);
  ClassSizeRange r;
  r.count = 3;
  r.low[1] = 2.f;
  r.high[1] = 1.f;
  EXPECT_THROW (s.setRange (2, r), InvalidInput);
  r.high[1] = 3.f;
  s.setRange (2, r);
  EXPECT_EQ (s.range (2).count, 3);
  r.count = -1;
  EXPECT_THROW (s.setRange (2, r), InvalidInput);
  test::expectThrowContains<InvalidInput> ([&] { s.setPercentiles (60.f, 40.f); }, "0 <= low <= high <= 100");
  EXPECT_THROW (s.setPercentiles (-1.f, 99.f), InvalidInput);
  EXPECT_THROW (s.setPercentiles (1.f, 101.f), InvalidInput);
  EXPECT_THROW (s.setPercentiles (std::numeric_limits<float>::quiet_NaN (), 99.f), InvalidInput);
  EXPECT_EQ (s.lowPercentile (), 1.f); // a rejected call changes nothing
  s.setPercentiles (5.f, 95.f);
  EXPECT_EQ (s.lowPercentile (), 5.f);
  EXPECT_EQ (s.highPercentile (), 95.f);
}
