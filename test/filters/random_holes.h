/*
 * pcl_dss: test helper of the filters' tests: depth-sensor holes and bad values in random clouds.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <limits>
#include <random>

namespace pcl {
namespace dss {
namespace test {

/** \brief Makes \a p, with probability 4 / \a every, a hole of one of four kinds: all NaN, z = +inf, x = -inf or
 * y = NaN. */
template <typename PointT>
void
maybeHole (PointT& p, std::mt19937& rng, unsigned every)
{
  const float nan = std::numeric_limits<float>::quiet_NaN (), inf = std::numeric_limits<float>::infinity ();
  switch (rng () % every) {
  case 0:
    p.x = p.y = p.z = nan;
    break;
  case 1:
    p.z = inf;
    break;
  case 2:
    p.x = -inf;
    break;
  case 3:
    p.y = nan;
    break;
  default:
    break;
  }
}

} // namespace test
} // namespace dss
} // namespace pcl
