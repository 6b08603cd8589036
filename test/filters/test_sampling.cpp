/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The internal block-median sampler that GravityAlignment and RoomOrientation run on organised clouds, against a
 * brute-force reference: every block's valid points fully sorted by (squared range, row-major position).
 */
#include <pcl/dss/filters/impl/sampling.hpp>

#include "random_holes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

/** The reference: the upper median (index n / 2) of the block's valid points sorted by (r2, y, x). */
pcl::PointCloud<pcl::PointXYZ>
referenceSample (const Cloud& in, int stride, float max_range)
{
  const auto s = static_cast<std::uint32_t> (std::max (1, stride));
  const std::uint32_t sw = (in.width + s - 1) / s, sh = (in.height + s - 1) / s;
  pcl::PointCloud<pcl::PointXYZ> out;
  out.resize (static_cast<std::size_t> (sw) * sh);
  const float r2max = max_range * max_range;
  for (std::uint32_t v = 0; v < sh; ++v)
    for (std::uint32_t u = 0; u < sw; ++u) {
      std::vector<std::tuple<float, std::uint32_t, std::uint32_t>> valid;
      for (std::uint32_t y = v * s; y < std::min (in.height, (v + 1) * s); ++y)
        for (std::uint32_t x = u * s; x < std::min (in.width, (u + 1) * s); ++x) {
          const auto& p = in[static_cast<std::size_t> (y) * in.width + x];
          if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
            continue;
          const float r2 = p.x * p.x + p.y * p.y + p.z * p.z;
          if (std::isfinite (r2) && r2 <= r2max)
            valid.emplace_back (r2, y, x);
        }
      auto& q = out[static_cast<std::size_t> (v) * sw + u];
      if (valid.empty ()) {
        q.x = q.y = q.z = std::numeric_limits<float>::quiet_NaN ();
        continue;
      }
      std::sort (valid.begin (), valid.end ());
      const auto& m = valid[valid.size () / 2];
      const auto& p = in[static_cast<std::size_t> (std::get<1> (m)) * in.width + std::get<2> (m)];
      q.x = p.x;
      q.y = p.y;
      q.z = p.z;
    }
  return out;
}

/** A random organised cloud with holes (NaN, inf, -inf, overflowing ranges), far points and, when \a quantise, many
 * equal ranges. */
Cloud
randomCloud (std::uint32_t w, std::uint32_t h, bool quantise, std::mt19937& rng)
{
  Cloud c (w, h);
  std::uniform_real_distribution<float> coord (-4.f, 4.f), depth (0.2f, 12.f);
  std::uniform_int_distribution<int> level (-3, 3);
  for (auto& p : c) {
    if (quantise) {
      // coordinates of a few values only, signs mixed: equal squared ranges at different pixels
      p.x = 0.5f * level (rng);
      p.y = 0.5f * level (rng);
      p.z = 1.f + 0.5f * std::abs (level (rng));
    } else {
      p.x = coord (rng);
      p.y = coord (rng);
      p.z = depth (rng);
    }
    pcl::dss::test::maybeHole (p, rng, 20);
    if (rng () % 50 == 0)
      p.x *= 1e19f; // finite, but of a squared range over FLT_MAX (at |x| > 1.8e19): a hole to the sampler
  }
  return c;
}

void
expectSameCloud (const pcl::PointCloud<pcl::PointXYZ>& got, const pcl::PointCloud<pcl::PointXYZ>& want,
                 const std::string& what)
{
  ASSERT_EQ (got.size (), want.size ()) << what;
  for (std::size_t i = 0; i < got.size (); ++i) {
    const auto &a = got[i], &b = want[i];
    if (std::isnan (b.x)) {
      EXPECT_TRUE (std::isnan (a.x) && std::isnan (a.y) && std::isnan (a.z)) << what << " sample " << i;
      continue;
    }
    // the same input point, so the same bits
    EXPECT_TRUE (a.x == b.x && a.y == b.y && a.z == b.z)
        << what << " sample " << i << ": (" << a.x << ", " << a.y << ", " << a.z << ") vs (" << b.x << ", " << b.y
        << ", " << b.z << ")";
  }
}

TEST (BlockMedianSample, MatchesFullSortOnRandomClouds)
{
  std::mt19937 rng (20261218);
  // strides 1-9 take both of the sampler's selection paths (rank counting up to 48 candidates, nth_element above)
  for (int stride = 1; stride <= 9; ++stride)
    for (const bool quantise : {false, true})
      for (const auto& wh : {std::pair<std::uint32_t, std::uint32_t>{37, 23}, {64, 48}, {5, 3}, {1, 1}}) {
        const Cloud c = randomCloud (wh.first, wh.second, quantise, rng);
        for (const float max_range : {100.f, 6.f, 2.f, std::numeric_limits<float>::infinity ()}) {
          pcl::PointCloud<pcl::PointXYZ> got;
          pcl::dss::detail::blockMedianSample (c, stride, max_range, got);
          const std::string what = "stride " + std::to_string (stride) + (quantise ? " quantised " : " ")
                                   + std::to_string (wh.first) + "x" + std::to_string (wh.second) + " max_range "
                                   + std::to_string (max_range);
          EXPECT_EQ (got.width, (wh.first + stride - 1) / stride) << what;
          EXPECT_EQ (got.height, (wh.second + stride - 1) / stride) << what;
          EXPECT_FALSE (got.is_dense);
          expectSameCloud (got, referenceSample (c, stride, max_range), what);
        }
      }
}

TEST (BlockMedianSample, FixedBlock)
{
  // one 3x2 block: ranges 5, NaN, 1, 3, 2 (and one beyond max_range): sorted 1, 2, 3, 5 -> upper median 3
  Cloud c (3, 2);
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  const float zs[6] = {5.f, nan, 1.f, 3.f, 2.f, 50.f};
  for (int i = 0; i < 6; ++i) {
    c[i].x = c[i].y = 0.f;
    c[i].z = zs[i];
  }
  pcl::PointCloud<pcl::PointXYZ> out;
  pcl::dss::detail::blockMedianSample (c, 3, 10.f, out);
  ASSERT_EQ (out.size (), 1u);
  EXPECT_EQ (out[0].z, 3.f);
  // six equal ranges (unit vectors): stable rank 3 is pixel 3, (-1, 0, 0)
  const float units[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  for (int i = 0; i < 6; ++i) {
    c[i].x = units[i][0];
    c[i].y = units[i][1];
    c[i].z = units[i][2];
  }
  pcl::dss::detail::blockMedianSample (c, 3, 10.f, out);
  EXPECT_EQ (out[0].x, -1.f);
  EXPECT_EQ (out[0].y, 0.f);
  EXPECT_EQ (out[0].z, 0.f);
  // finite coordinates whose squared range overflows are holes too, with or without a range cut
  c[0].x = 1e20f;
  c[1].y = -3e19f;
  c[2].z = 2e19f;
  for (const float max_range : {10.f, std::numeric_limits<float>::max (), std::numeric_limits<float>::infinity ()}) {
    pcl::dss::detail::blockMedianSample (c, 3, max_range, out);
    EXPECT_EQ (out[0].x, 0.f) << max_range; // the upper median of the three left, all of range 1: pixel 4
    EXPECT_EQ (out[0].y, -1.f) << max_range;
    EXPECT_EQ (out[0].z, 0.f) << max_range;
  }
  // NaN max_range keeps nothing
  pcl::dss::detail::blockMedianSample (c, 3, nan, out);
  EXPECT_TRUE (std::isnan (out[0].x));
  // a block with no valid point gives NaN
  for (auto& p : c)
    p.z = nan;
  pcl::dss::detail::blockMedianSample (c, 3, 10.f, out);
  EXPECT_TRUE (std::isnan (out[0].x) && std::isnan (out[0].y) && std::isnan (out[0].z));
}

} // namespace
