/*
 * pcl_dss: IEEE binary16 and bfloat16 conversions.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/half.h>

#include <cmath>
#include <cstring>

namespace pcl {
namespace dss {

namespace {
std::uint32_t
bitsOf (float f)
{
  std::uint32_t u;
  std::memcpy (&u, &f, 4);
  return u;
}

float
floatOf (std::uint32_t u)
{
  float f;
  std::memcpy (&f, &u, 4);
  return f;
}
} // namespace

std::uint16_t
floatToHalf (float f)
{
  const std::uint32_t x = bitsOf (f);
  const std::uint32_t sign = (x >> 16) & 0x8000u;
  const std::uint32_t absx = x & 0x7fffffffu;
  if (absx >= 0x7f800000u) // inf or NaN
    return static_cast<std::uint16_t> (sign | 0x7c00u | (absx > 0x7f800000u ? 0x200u | ((absx >> 13) & 0x3ffu) : 0u));
  if (absx >= 0x477ff000u) // rounds to >= 65520: overflow to inf
    return static_cast<std::uint16_t> (sign | 0x7c00u);
  if (absx < 0x38800000u) { // below the smallest normal half (2^-14): subnormal or zero
    if (absx < 0x33000000u) // < 2^-25: rounds to zero
      return static_cast<std::uint16_t> (sign);
    const std::uint32_t mant = (absx & 0x7fffffu) | 0x800000u;
    const int e = static_cast<int> (absx >> 23); // 102 .. 112
    const int shift = 126 - e;                   // 14 .. 24 : value = mant * 2^(e-150), half unit 2^-24
    std::uint32_t h = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1u);
    const std::uint32_t halfway = 1u << (shift - 1);
    if (rem > halfway || (rem == halfway && (h & 1u)))
      ++h;
    return static_cast<std::uint16_t> (sign | h);
  }
  // normal: rebias exponent 127 -> 15, round mantissa 23 -> 10 bits (nearest even)
  std::uint32_t h = ((absx >> 13) - (112u << 10));
  const std::uint32_t rem = absx & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u)))
    ++h;
  return static_cast<std::uint16_t> (sign | h);
}

float
halfToFloat (std::uint16_t h)
{
  const std::uint32_t sign = (static_cast<std::uint32_t> (h) & 0x8000u) << 16;
  const std::uint32_t e = (h >> 10) & 0x1fu;
  const std::uint32_t m = h & 0x3ffu;
  if (e == 0) {
    if (m == 0)
      return floatOf (sign);
    const float v = std::ldexp (static_cast<float> (m), -24);
    return sign ? -v : v;
  }
  if (e == 31)
    return floatOf (sign | 0x7f800000u | (m << 13));
  return floatOf (sign | ((e + 112u) << 23) | (m << 13));
}

std::uint16_t
floatToBFloat16 (float f)
{
  const std::uint32_t x = bitsOf (f);
  if ((x & 0x7fffffffu) > 0x7f800000u) // NaN: keep it a (quiet) NaN
    return static_cast<std::uint16_t> ((x >> 16) | 0x40u);
  const std::uint32_t lsb = (x >> 16) & 1u;
  return static_cast<std::uint16_t> ((x + 0x7fffu + lsb) >> 16);
}

float
bfloat16ToFloat (std::uint16_t b)
{
  return floatOf (static_cast<std::uint32_t> (b) << 16);
}

} // namespace dss
} // namespace pcl
