/*
 * pcl_dss: tests of pcl/dss/nets/class_size_stats_json.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/class_size_stats_json.h>

#include "common/postprocess_test_utils.h"
#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <limits>
#include <random>
#include <string>

using namespace pcl::dss;

TEST (ClassSizeStatsJSON, RoundTripIsExact)
{
  std::mt19937 rng (11);
  OrientedBox3DVector boxes = test::trainingBoxes (rng, 23);
  boxes.erase (std::remove_if (boxes.begin (), boxes.end (), [] (const OrientedBox3D& b) { return b.label == 4; }),
               boxes.end ());
  const ClassSizeStats s = ClassSizeStats::fromBoxes (boxes, 2.5f, 97.5f);
  const std::string dir = test::tempDir ("class_size_stats").string ();
  const std::string path = dir + "/sizes.json";
  saveClassSizeStats (s, path);
  const ClassSizeStats t = loadClassSizeStats (path);
  EXPECT_EQ (t.lowPercentile (), 2.5f);
  EXPECT_EQ (t.highPercentile (), 97.5f);
  for (int c = 1; c <= kNumClasses; ++c) {
    EXPECT_EQ (t.range (c).count, c == 4 ? 0 : 23);
    for (int k = 0; k < kNumSizeFeatures; ++k) {
      EXPECT_EQ (t.range (c).low[k], s.range (c).low[k]);
      EXPECT_EQ (t.range (c).high[k], s.range (c).high[k]);
    }
  }
  EXPECT_EQ (classSizeStatsToJSON (t), classSizeStatsToJSON (s));
}

TEST (ClassSizeStatsJSON, WritesShortestFloatTextInLabelOrder)
{
  ClassSizeStats s;
  s.setPercentiles (0.1f, 99.9f);
  ClassSizeRange r;
  r.count = 7;
  r.low = {0.1f, 0.2f, 0.3f, 0.4f, 1e-7f};
  r.high = {0.7f, 0.8f, 0.9f, 1.f, std::numeric_limits<float>::max ()}; // its text 3.4028235e+38 lies above it
  s.setRange (17, r);                                                   // table
  r.count = 2;
  s.setRange (5, r); // chair
  const std::string text = classSizeStatsToJSON (s);
  // what a reader of the model folder sees: the floats' shortest texts, not their widened doubles
  EXPECT_NE (text.find ("0.1,"), std::string::npos) << text;
  EXPECT_NE (text.find ("99.9\n"), std::string::npos) << text;
  EXPECT_NE (text.find ("3.4028235e+38"), std::string::npos) << text;
  EXPECT_EQ (text.find ("0.100000"), std::string::npos) << text;
  EXPECT_EQ (text.find ("bathtub"), std::string::npos) << text; // classes without boxes are left out
  const nlohmann::json j = nlohmann::json::parse (text);        // an independent reader
  EXPECT_EQ (j.at ("features").get<std::vector<std::string>> ()[4], "height_over_long");
  EXPECT_EQ (j.at ("classes").at ("table").at ("count").get<int> (), 7);
  EXPECT_EQ (j.at ("classes").at ("chair").at ("high")[4].get<double> (), 3.4028235e38);
  EXPECT_LT (text.find ("\"chair\""), text.find ("\"table\""));
  const ClassSizeStats t = classSizeStatsFromJSON (text);
  EXPECT_EQ (t.lowPercentile (), 0.1f);
  EXPECT_EQ (t.highPercentile (), 99.9f);
  for (int k = 0; k < kNumSizeFeatures; ++k) {
    EXPECT_EQ (t.range (17).low[k], r.low[k]);
    EXPECT_EQ (t.range (5).high[k], r.high[k]);
  }
  EXPECT_EQ (t.range (5).count, 2);
  EXPECT_EQ (t.range (1).count, 0);
}

TEST (ClassSizeStatsJSON, MalformedJsonNamesSourceAndField)
{
  std::mt19937 rng (5);
  const std::string good = classSizeStatsToJSON (ClassSizeStats::fromBoxes (test::trainingBoxes (rng, 5)));
  // every needle must appear in the message, which starts with the source
  auto expectError = [] (const std::string& text, const std::vector<std::string>& needles) {
    try {
      classSizeStatsFromJSON (text, "model/sizes.json");
      ADD_FAILURE () << "no error for " << text.substr (0, 80);
    } catch (const IOError& e) {
      const std::string m = e.what ();
      EXPECT_EQ (m.rfind ("model/sizes.json: ", 0), 0u) << m;
      for (const std::string& needle : needles)
        EXPECT_NE (m.find (needle), std::string::npos) << needle << " | " << m;
    }
  };
  auto replaced = [&good] (const std::string& from, const std::string& to) {
    std::string s = good;
    const std::size_t at = s.find (from);
    EXPECT_NE (at, std::string::npos) << from;
    return s.replace (at, from.size (), to);
  };
  // malformed JSON, in nlohmann's words (position where it gives one)
  expectError ("{\"percentiles\": [1, 99", {"not valid JSON: line 1, column 23: ", "expected ']'"});
  expectError ("{\"a\": 1,\n \"a\": 2}", {"not valid JSON: member \"a\" given twice"});
  expectError ("{\"a\": tru}", {"invalid literal"});
  expectError ("{\"a\": 01}", {"expected '}'"});
  expectError ("{\"a\": \"\\ud800\"}", {"surrogate"});
  expectError (std::string (100, '[') + std::string (100, ']'), {"nested more than 64 deep"});
  expectError (std::string (65, '[') + std::string (65, ']'), {"(top level)"}); // 64 levels below the top: allowed
  expectError ("{\"a\": 1e999}", {"not valid JSON: ", "number overflow"});
  expectError (good + "x", {"expected end of input"});
  // the document's structure, naming the field
  expectError ("[1, 2]", {"(top level)"});
  expectError (replaced ("\"percentiles\"", "\"pct\""), {"'percentiles' missing"});
  expectError (replaced ("\"percentiles\": [\n    1.0,", "\"percentiles\": [\"1\","), {"'percentiles'"});
  expectError (replaced ("\"percentiles\": [\n    1.0,", "\"percentiles\": [100,"), {"'percentiles' must satisfy"});
  expectError (replaced ("\"long_side\"", "\"longest\""), {"'features'"});
  expectError (replaced ("\"bathtub\"", "\"spaceship\""), {"'classes.spaceship' is not one of the 19"});
  expectError (replaced ("\"bed\"", "\"bathtub\""), {"member \"classes.bathtub\" given twice"});
  expectError (replaced ("\"count\": 5", "\"count\": 0"), {"'classes.bathtub.count'"});
  expectError (replaced ("\"count\": 5", "\"count\": 2.5"), {"'classes.bathtub.count'"});
  expectError (replaced ("\"count\": 5", "\"count\": -5"), {"'classes.bathtub.count'"});
  expectError (replaced ("\"low\": [", "\"low\": [1,"), {"'classes.bathtub.low' must be an array of 5 numbers"});
  expectError (replaced ("\"high\": [", "\"high\": [null, "), {"'classes.bathtub.high'"});
  expectError (replaced ("\"high\": [", "\"high\": [1e300, "), {"classes.bathtub.high"});
  // bathtub's first high value replaced: up to half a step above the largest float rounds down to it, beyond fails
  auto firstHigh = [&good] (const std::string& to) {
    std::string s = good;
    const std::size_t at = s.find ("\"high\": [") + 9;
    return s.replace (at, s.find_first_of (",]", at) - at, to);
  };
  EXPECT_EQ (classSizeStatsFromJSON (firstHigh ("3.40282356e38")).range (1).high[0],
             std::numeric_limits<float>::max ());
  expectError (firstHigh ("3.4028236e38"), {"'classes.bathtub.high' holds a value that is not a finite float"});
  expectError (firstHigh ("-1e39"), {"'classes.bathtub.high' holds a value that is not a finite float"});
  {
    // low above high in one feature
    const std::size_t at = good.find ("\"low\": [") + 8;
    std::string s = good;
    s.insert (at, "50");
    s.erase (at + 2, s.find_first_of (",]", at + 2) - (at + 2));
    expectError (s, {"'classes.bathtub' needs low <= high"});
  }
  EXPECT_THROW (loadClassSizeStats ("/nonexistent/sizes.json"), IOError);
}
