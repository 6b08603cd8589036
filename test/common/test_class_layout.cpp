/*
 * pcl_dss: tests of pcl/dss/common/class_layout.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/class_layout.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

using namespace pcl::dss;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN ();

std::vector<std::string>
columnsOf (const std::string& table, int line)
{
  std::istringstream is (table);
  std::string l;
  for (int i = 0; i <= line; ++i)
    std::getline (is, l);
  std::istringstream ls (l);
  std::vector<std::string> out;
  for (std::string w; ls >> w;)
    out.push_back (w);
  return out;
}

} // namespace

TEST (ClassLayout, TheTwoLayouts)
{
  const ClassLayout& a = sunrgbd19Layout ();
  ASSERT_EQ (a.labels.size (), 19u);
  for (int i = 0; i < 19; ++i)
    EXPECT_EQ (a.labels[i], i + 1);
  const ClassLayout& b = votenet10Layout ();
  const std::vector<std::string> ten
      = {"bathtub", "bed", "bookshelf", "chair", "desk", "dresser", "night_stand", "sofa", "table", "toilet"};
  ASSERT_EQ (b.labels.size (), ten.size ());
  for (std::size_t i = 0; i < ten.size (); ++i)
    EXPECT_EQ (className (b.labels[i]), ten[i]);
  ASSERT_EQ (classLayouts ().size (), 2u);
  EXPECT_EQ (classLayouts ()[0].name, "sunrgbd19");
  EXPECT_EQ (classLayouts ()[1].name, "votenet10");
}

TEST (ClassLayout, MeanOverTheLayoutsClasses)
{
  std::vector<float> v (20, kNaN);
  for (int l = 1; l <= 19; ++l)
    v[l] = 0.01f * l;
  v[4] = kNaN; // box: not in the 10 classes anyway
  v[2] = kNaN; // bed: left out of both means
  double s19 = 0.0, s10 = 0.0;
  for (int l = 1; l <= 19; ++l)
    if (l != 4 && l != 2)
      s19 += 0.01 * l;
  for (int l : {1, 3, 5, 7, 9, 13, 16, 17, 19})
    s10 += 0.01 * l;
  EXPECT_NEAR (layoutMean (sunrgbd19Layout (), v), s19 / 17, 1e-6);
  EXPECT_NEAR (layoutMean (votenet10Layout (), v), s10 / 9, 1e-6);
  EXPECT_TRUE (std::isnan (layoutMean (votenet10Layout (), std::vector<float> (20, kNaN))));
  EXPECT_THROW (layoutMean (votenet10Layout (), std::vector<float> (19, 0.f)), InvalidInput);
}

TEST (ClassLayout, NineteenClassTableEqualsFormatClassTable)
{
  std::mt19937 rng (4);
  std::uniform_real_distribution<float> u (0.f, 1.f);
  std::vector<std::vector<float>> by_label (3, std::vector<float> (20, kNaN)), by_column (3);
  for (int r = 0; r < 3; ++r)
    for (int l = 1; l <= 19; ++l) {
      by_label[r][l] = (l + r) % 5 == 0 ? kNaN : u (rng);
      by_column[r].push_back (by_label[r][l]);
    }
  const std::vector<std::string> names = {"RPN + ORN", "3D-SS + ORN", "x"};
  EXPECT_EQ (formatLayoutTable (sunrgbd19Layout (), names, by_label), formatClassTable (names, by_column, "mAP"));
}

TEST (ClassLayout, TenClassTable)
{
  std::vector<float> v (20, kNaN);
  for (int l = 1; l <= 19; ++l)
    v[l] = 0.05f * l;
  v[7] = kNaN; // desk
  const std::string t = formatLayoutTable (votenet10Layout (), {"mine"}, {v}, "mAP@0.25");
  const std::vector<std::string> head = columnsOf (t, 0), row = columnsOf (t, 1);
  ASSERT_EQ (head.size (), 12u);
  EXPECT_EQ (head[0], "method");
  EXPECT_EQ (head[7], "night_stand");
  EXPECT_EQ (head[11], "mAP@0.25");
  ASSERT_EQ (row.size (), 12u);
  EXPECT_EQ (row[0], "mine");
  EXPECT_EQ (row[1], "5.0");   // bathtub
  EXPECT_EQ (row[5], "-");     // desk
  EXPECT_EQ (row[7], "65.0");  // night_stand, label 13
  EXPECT_EQ (row[10], "95.0"); // toilet
  char buf[16];
  std::snprintf (buf, sizeof (buf), "%.1f", 100.0 * layoutMean (votenet10Layout (), v));
  EXPECT_EQ (row[11], buf);
  EXPECT_THROW (formatLayoutTable (votenet10Layout (), {"a", "b"}, {v}), InvalidInput);
  EXPECT_THROW (formatLayoutTable (votenet10Layout (), {"a"}, {std::vector<float> (10, 0.f)}), InvalidInput);
}
