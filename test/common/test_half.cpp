/*
 * pcl_dss: tests of pcl/dss/common/half.h: binary16 and bfloat16 conversions, exhaustive over all 16-bit patterns
 * against float64 / bit-field references (NaN, inf, subnormals, rounding ties, overflow).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/half.h>

#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {

float
floatFromBits (std::uint32_t u)
{
  float f;
  std::memcpy (&f, &u, 4);
  return f;
}

std::uint32_t
bitsFromFloat (float f)
{
  std::uint32_t u;
  std::memcpy (&u, &f, 4);
  return u;
}

/** Value of a binary16 pattern computed from its fields in float64 (independent of halfToFloat). */
double
halfValue (std::uint16_t h)
{
  const int s = h >> 15, e = (h >> 10) & 31, m = h & 1023;
  double v;
  if (e == 0)
    v = std::ldexp (m, -24);
  else if (e == 31)
    v = m ? std::numeric_limits<double>::quiet_NaN () : std::numeric_limits<double>::infinity ();
  else
    v = std::ldexp (1024 + m, e - 25);
  return s ? -v : v;
}

/** Value of a bfloat16 pattern computed from its fields in float64 (independent of bfloat16ToFloat). */
double
bfloat16Value (std::uint16_t b)
{
  const int s = b >> 15, e = (b >> 7) & 255, m = b & 127;
  double v;
  if (e == 0)
    v = std::ldexp (m, -133);
  else if (e == 255)
    v = m ? std::numeric_limits<double>::quiet_NaN () : std::numeric_limits<double>::infinity ();
  else
    v = std::ldexp (128 + m, e - 134);
  return s ? -v : v;
}

/** Round-to-nearest-even of \a f to bfloat16 by bit fields and float64 distances: the two candidates are the
 * truncated pattern and the next one away from zero (2^128 standing for inf), ties go to the even mantissa; NaN
 * keeps sign and top payload bits and is made quiet. */
std::uint16_t
bfloat16Reference (float f)
{
  const std::uint32_t u = bitsFromFloat (f);
  const auto hi = static_cast<std::uint16_t> (u >> 16);
  if (std::isnan (f))
    return static_cast<std::uint16_t> (hi | 0x40u);
  if (std::isinf (f))
    return hi;
  const double x = std::abs (static_cast<double> (f));
  const auto lo = static_cast<std::uint16_t> (hi & 0x7fffu), up = static_cast<std::uint16_t> (lo + 1u);
  const double dlo = x - bfloat16Value (lo);
  const double dup = (up == 0x7f80u ? std::ldexp (1.0, 128) : bfloat16Value (up)) - x;
  const std::uint16_t mag = dlo < dup ? lo : dup < dlo ? up : (lo & 1u) ? up : lo;
  return static_cast<std::uint16_t> ((hi & 0x8000u) | mag);
}

/** \a code, the 16-bit pattern \a f was rounded to, is at least as close to \a f as either neighbouring pattern of
 * the same sign that is finite (\a not_finite says which are not), and where a neighbour is as close, \a code has
 * the even mantissa. \a value: the float64 value of a pattern. */
template <typename ValueOf, typename NotFinite>
void
checkNearestEven (std::uint16_t code, float f, ValueOf value, NotFinite not_finite)
{
  const double err = std::abs (value (code) - f);
  for (int d : {-1, 1}) {
    const auto n = static_cast<std::uint16_t> (code + d);
    if (not_finite (n) || ((code ^ n) & 0x8000))
      continue;
    const double en = std::abs (value (n) - f);
    ASSERT_LE (err, en) << f;
    if (err == en) {
      ASSERT_EQ (code & 1, 0) << f;
    }
  }
}

} // namespace

TEST (Half, AllPatternsRoundTrip)
{
  for (std::uint32_t i = 0; i < 65536; ++i) {
    const auto h = static_cast<std::uint16_t> (i);
    const float f = halfToFloat (h);
    const double v = halfValue (h);
    if (std::isnan (v)) {
      EXPECT_TRUE (std::isnan (f));
      EXPECT_TRUE (std::isnan (halfToFloat (floatToHalf (f))));
      continue;
    }
    ASSERT_EQ (static_cast<double> (f), v) << i;
    ASSERT_EQ (floatToHalf (f), h) << i;
  }
}

TEST (Half, RoundsToNearestEven)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  std::uniform_int_distribution<std::uint32_t> bits;
  std::uniform_real_distribution<double> mag (-30, 17);
  for (int t = 0; t < 200000; ++t) {
    float f;
    if (t % 2)
      f = floatFromBits (bits (rng));
    else
      f = static_cast<float> (std::pow (2.0, mag (rng)) * (t % 4 == 0 ? -1 : 1));
    if (std::isnan (f))
      continue;
    const std::uint16_t h = floatToHalf (f);
    const double v = halfValue (h);
    if (std::abs (static_cast<double> (f)) >= 65520.0) {
      EXPECT_TRUE (std::isinf (v)) << f;
      continue;
    }
    // no other finite half is closer; at a tie the mantissa is even
    ASSERT_NO_FATAL_FAILURE (checkNearestEven (
        h, f, halfValue, [] (std::uint16_t n) { return (n & 0x7c00) == 0x7c00; }));
  }
}

TEST (BFloat16, RoundTripAndNearestEven)
{
  for (std::uint32_t i = 0; i < 65536; ++i) {
    const auto b = static_cast<std::uint16_t> (i);
    const float f = bfloat16ToFloat (b);
    ASSERT_EQ (bitsFromFloat (f), i << 16);
    if (!std::isnan (f)) {
      ASSERT_EQ (floatToBFloat16 (f), b);
    }
    else {
      ASSERT_TRUE (std::isnan (bfloat16ToFloat (floatToBFloat16 (f))));
    }
  }
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 1);
  std::uniform_int_distribution<std::uint32_t> bits;
  for (int t = 0; t < 100000; ++t) {
    const float f = floatFromBits (bits (rng));
    if (!std::isfinite (f) || std::abs (f) > 3.3e38f)
      continue;
    ASSERT_NO_FATAL_FAILURE (checkNearestEven (
        floatToBFloat16 (f), f, [] (std::uint16_t n) { return static_cast<double> (bfloat16ToFloat (n)); },
        [] (std::uint16_t n) { return ((n >> 7) & 0xff) == 0xff; }));
  }
}

TEST (BFloat16, AllPatternsAgainstFloat64Reference)
{
  for (std::uint32_t i = 0; i < 65536; ++i) {
    const auto b = static_cast<std::uint16_t> (i);
    const double v = bfloat16Value (b);
    const float f = bfloat16ToFloat (b);
    if (std::isnan (v)) { // NaN: stays a quiet NaN of the same sign and top payload bits
      ASSERT_TRUE (std::isnan (f)) << i;
      ASSERT_EQ (floatToBFloat16 (f), static_cast<std::uint16_t> (b | 0x40u)) << i;
      continue;
    }
    ASSERT_EQ (static_cast<double> (f), v) << i; // exact, +-0, subnormals and +-inf included
    ASSERT_EQ (floatToBFloat16 (f), b) << i;
  }
}

TEST (BFloat16, EveryPatternWithLowBitsRoundsLikeTheReference)
{
  // every float whose top 16 bits are any pattern and whose low 16 bits sit at zero, just above zero, just below,
  // at and just above the rounding tie (0x8000), and at the top: covers ties to even, the carry into the exponent,
  // overflow to inf past the largest finite bfloat16, and NaNs whose payload is only in the low bits
  const std::uint32_t lows[] = {0x0000u, 0x0001u, 0x7fffu, 0x8000u, 0x8001u, 0xffffu};
  for (std::uint32_t i = 0; i < 65536; ++i)
    for (const std::uint32_t lo : lows) {
      const float f = floatFromBits ((i << 16) | lo);
      const std::uint16_t got = floatToBFloat16 (f), want = bfloat16Reference (f);
      ASSERT_EQ (got, want) << std::hex << ((i << 16) | lo);
      if (std::isnan (f)) {
        ASSERT_TRUE (std::isnan (bfloat16ToFloat (got)));
      }
    }
  EXPECT_EQ (floatToBFloat16 (std::numeric_limits<float>::max ()), std::uint16_t{0x7f80}); // rounds past 0x7f7f: inf
  EXPECT_EQ (floatToBFloat16 (-std::numeric_limits<float>::max ()), std::uint16_t{0xff80});
  EXPECT_EQ (floatToBFloat16 (floatFromBits (0x7f7f7fffu)), std::uint16_t{0x7f7f}); // below the tie: largest finite
  EXPECT_EQ (floatToBFloat16 (floatFromBits (0x3f808000u)), std::uint16_t{0x3f80}); // tie, even mantissa below: down
  EXPECT_EQ (floatToBFloat16 (floatFromBits (0x3f818000u)), std::uint16_t{0x3f82}); // tie, odd mantissa below: up
  EXPECT_EQ (floatToBFloat16 (floatFromBits (0x7f800001u)), std::uint16_t{0x7fc0}); // sNaN, low payload: quiet
  EXPECT_EQ (floatToBFloat16 (floatFromBits (0xffc00000u)), std::uint16_t{0xffc0}); // negative quiet NaN
}
