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

/** \brief Organised block sampling: each stride x stride block of an organised cloud gives its point of median range
 * (distance from the origin, the viewpoint) among its finite points within \a max_range, NaN if none. Unlike taking
 * every stride-th pixel this bridges the scattered holes of depth sensors, which would otherwise shrink the
 * integral-image normal windows (PCL treats NaN neighbours as depth edges). */
template <typename PointT>
void
blockMedianSample (const pcl::PointCloud<PointT>& in, int stride, float max_range, pcl::PointCloud<pcl::PointXYZ>& out)
{
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  const float r2max = max_range * max_range;
  const std::uint32_t s = static_cast<std::uint32_t> (std::max (1, stride));
  const std::uint32_t sw = (in.width + s - 1) / s, sh = (in.height + s - 1) / s;
  out.resize (static_cast<std::size_t> (sw) * sh);
  out.width = sw;
  out.height = sh;
  out.is_dense = false;
  std::vector<std::pair<float, const PointT*>> block;
  block.reserve (static_cast<std::size_t> (s) * s);
  for (std::uint32_t v = 0; v < sh; ++v)
    for (std::uint32_t u = 0; u < sw; ++u) {
      block.clear ();
      const std::uint32_t v1 = std::min (in.height, (v + 1) * s), u1 = std::min (in.width, (u + 1) * s);
      for (std::uint32_t y = v * s; y < v1; ++y) {
        const PointT* row = &in[static_cast<std::size_t> (y) * in.width];
        for (std::uint32_t x = u * s; x < u1; ++x) {
          const PointT& p = row[x];
          if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
            continue;
          const float r2 = p.x * p.x + p.y * p.y + p.z * p.z;
          if (r2 <= r2max)
            block.emplace_back (r2, &p);
        }
      }
      pcl::PointXYZ& q = out[static_cast<std::size_t> (v) * sw + u];
      if (block.empty ()) {
        q.x = q.y = q.z = nan;
        continue;
      }
      auto mid = block.begin () + static_cast<std::ptrdiff_t> (block.size () / 2);
      std::nth_element (block.begin (), mid, block.end (),
                        [] (const auto& a, const auto& b) { return a.first < b.first; });
      q.x = mid->second->x;
      q.y = mid->second->y;
      q.z = mid->second->z;
    }
}

} // namespace detail
} // namespace dss
} // namespace pcl
