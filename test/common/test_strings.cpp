/*
 * pcl_dss: tests of pcl/dss/common/strings.h against a table of the 26 letters, on every byte value and on random
 * strings.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/strings.h>

#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

using namespace pcl::dss;

namespace {

/** the reference: position in the upper-case alphabet, else the byte itself */
char
lowerByTable (char c)
{
  static const std::string upper = "ABCDEFGHIJKLMNOPQRSTUVWXYZ", lower = "abcdefghijklmnopqrstuvwxyz";
  const auto i = upper.find (c);
  return i == std::string::npos ? c : lower[i];
}

} // namespace

TEST (ToLowerAscii, EveryByteValue)
{
  for (int b = 0; b < 256; ++b) {
    const char c = static_cast<char> (b);
    EXPECT_EQ (toLowerAscii (std::string (1, c)), std::string (1, lowerByTable (c))) << "byte " << b;
  }
}

TEST (ToLowerAscii, FixedAndRandomStrings)
{
  EXPECT_EQ (toLowerAscii (""), "");
  EXPECT_EQ (toLowerAscii ("Night_Stand"), "night_stand");
  EXPECT_EQ (toLowerAscii (".PCD"), ".pcd");
  EXPECT_EQ (toLowerAscii ("Lab"), "lab");
  EXPECT_EQ (toLowerAscii ("T\xC3\x9cR"), "t\xC3\x9cr"); // UTF-8 "TÜR": the multi-byte letter is left alone
  EXPECT_EQ (toLowerAscii (std::string ("A\0B", 3)), std::string ("a\0b", 3));
  std::mt19937 rng (pcl::dss::test::testSeed (77));
  std::uniform_int_distribution<int> byte (0, 255), len (0, 64);
  for (int t = 0; t < 500; ++t) {
    std::string s (static_cast<std::size_t> (len (rng)), '\0');
    for (char& c : s)
      c = static_cast<char> (byte (rng));
    const std::string l = toLowerAscii (s);
    ASSERT_EQ (l.size (), s.size ());
    for (std::size_t i = 0; i < s.size (); ++i)
      ASSERT_EQ (l[i], lowerByTable (s[i])) << "string " << t << ", byte " << i;
  }
}
