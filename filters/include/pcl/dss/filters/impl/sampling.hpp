/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal: the sampled PointXYZ clouds the filters' estimators run on.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace detail {

/** \brief Stride of the block sampling that leaves about \a target_width columns of a \a width-wide image. */
inline int
sampleStride (std::uint32_t width, int target_width)
{
  return std::max (1, static_cast<int> (std::lround (static_cast<double> (width) / std::max (1, target_width))));
}

/** \brief Index, among the \a n keys, of the one of stable rank \a k: the k-th smallest, ties broken by position.
 * Unlike std::nth_element (whose pick among equal keys is up to the library) this names one element on every
 * platform. Small blocks count ranks (branch-free, vectorised); large ones sort (key, position) pairs. */
inline std::uint32_t
stableRankSelect (const float* key, std::uint32_t n, std::uint32_t k,
                  std::vector<std::pair<float, std::uint32_t>>& scratch)
{
  if (n <= 48) {
    for (std::uint32_t i = 0; i < n; ++i) {
      const float ki = key[i];
      std::uint32_t rank = 0;
      for (std::uint32_t j = 0; j < i; ++j)
        rank += key[j] <= ki;
      for (std::uint32_t j = i + 1; j < n; ++j)
        rank += key[j] < ki;
      if (rank == k)
        return i;
    }
  }
  scratch.resize (n);
  for (std::uint32_t i = 0; i < n; ++i)
    scratch[i] = {key[i], i};
  std::nth_element (scratch.begin (), scratch.begin () + k, scratch.end ());
  return scratch[k].second;
}

/** \brief Organised block sampling: each stride x stride block of an organised cloud gives its point of median range
 * (distance from the origin, the viewpoint) among its points of finite squared range within \a max_range, NaN if none
 * (so NaN and infinite coordinates are holes, and so are points beyond 1.8e19 m). Unlike taking every stride-th pixel
 * this bridges the scattered holes of depth sensors, which would otherwise shrink the integral-image normal windows
 * (PCL treats NaN neighbours as depth edges). Of an even count the upper median is taken; of equal ranges the first
 * in row-major order within the block. */
template <typename PointT>
void
blockMedianSample (const pcl::PointCloud<PointT>& in, int stride, float max_range, pcl::PointCloud<pcl::PointXYZ>& out)
{
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  // a squared range over FLT_MAX is infinite: a NaN or infinite coordinate gives an infinite or NaN r2, so one compare
  // keeps exactly the points of finite coordinates and finite r2 within the cut (NaN max_range keeps none)
  const float r2max = std::min (max_range * max_range, std::numeric_limits<float>::max ());
  const std::uint32_t s = static_cast<std::uint32_t> (std::max (1, stride));
  const std::uint32_t sw = (in.width + s - 1) / s, sh = (in.height + s - 1) / s;
  out.resize (static_cast<std::size_t> (sw) * sh);
  out.width = sw;
  out.height = sh;
  out.is_dense = false;
  // the block's candidates: squared range and the point; every pixel is written, only valid ones advance the count
  std::vector<float> key (static_cast<std::size_t> (s) * s);
  std::vector<const PointT*> pt (static_cast<std::size_t> (s) * s);
  std::vector<std::pair<float, std::uint32_t>> scratch;
  for (std::uint32_t v = 0; v < sh; ++v)
    for (std::uint32_t u = 0; u < sw; ++u) {
      std::uint32_t n = 0;
      const std::uint32_t v1 = std::min (in.height, (v + 1) * s), u1 = std::min (in.width, (u + 1) * s);
      for (std::uint32_t y = v * s; y < v1; ++y) {
        const PointT* row = &in[static_cast<std::size_t> (y) * in.width];
        for (std::uint32_t x = u * s; x < u1; ++x) {
          const PointT& p = row[x];
          const float r2 = p.x * p.x + p.y * p.y + p.z * p.z;
          const bool ok = r2 <= r2max;
          key[n] = r2;
          pt[n] = &p;
          n += ok;
        }
      }
      pcl::PointXYZ& q = out[static_cast<std::size_t> (v) * sw + u];
      if (n == 0) {
        q.x = q.y = q.z = nan;
        continue;
      }
      const PointT& m = *pt[stableRankSelect (key.data (), n, n / 2, scratch)];
      q.x = m.x;
      q.y = m.y;
      q.z = m.z;
    }
}

} // namespace detail
} // namespace dss
} // namespace pcl
