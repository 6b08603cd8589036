/*
 * pcl_dss: tests of pcl/dss/common/classes.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/classes.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <set>

using namespace pcl::dss;

// The class list of DESIGN.md (the paper's 19 SUN RGB-D classes), labels 1..19 in this order.
TEST (Classes, PaperListInOrder)
{
  const char* expect[] = {"bathtub", "bed",     "bookshelf", "box",         "chair",  "counter", "desk",
                          "door",    "dresser", "garbage_bin", "lamp",      "monitor", "night_stand", "pillow",
                          "sink",    "sofa",    "table",     "tv",          "toilet"};
  EXPECT_EQ (kNumClasses, 19);
  ASSERT_EQ (classNames ().size (), 20u);
  EXPECT_EQ (classNames ()[0], "background");
  for (int l = 1; l <= 19; ++l) {
    EXPECT_EQ (classNames ()[l], expect[l - 1]);
    EXPECT_EQ (className (l), expect[l - 1]);
  }
  EXPECT_EQ (std::set<std::string> (classNames ().begin (), classNames ().end ()).size (), 20u);
}

TEST (Classes, NameLabelRoundTrip)
{
  for (int l = 1; l <= kNumClasses; ++l) {
    const std::string n = className (l);
    EXPECT_EQ (classLabel (n), l) << n;
    std::string upper = n;
    std::transform (upper.begin (), upper.end (), upper.begin (), [] (unsigned char c) { return std::toupper (c); });
    EXPECT_EQ (classLabel (upper), l) << upper; // case-insensitive
    std::string spaced = n;
    std::replace (spaced.begin (), spaced.end (), '_', ' ');
    EXPECT_EQ (classLabel (spaced), l) << spaced; // "garbage bin", "night stand"
  }
}

TEST (Classes, AliasesAndUnknown)
{
  EXPECT_EQ (classLabel ("nightstand"), classLabel ("night_stand"));
  EXPECT_EQ (classLabel ("garbage bin"), classLabel ("garbage_bin"));
  EXPECT_EQ (classLabel ("television"), classLabel ("tv"));
  EXPECT_EQ (classLabel ("bookcase"), classLabel ("bookshelf"));
  EXPECT_EQ (classLabel ("tv_stand"), 0);
  EXPECT_EQ (classLabel ("projector"), 0); // annotated in SUN RGB-D but not one of the 19
  EXPECT_EQ (classLabel (""), 0);
  EXPECT_EQ (classLabel ("background"), 0);
  EXPECT_EQ (className (0), "background");
  EXPECT_EQ (className (-1), "unknown");
  EXPECT_EQ (className (20), "unknown");
}
