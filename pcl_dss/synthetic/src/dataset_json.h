/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Numbers in the dataset's JSON files: rounded to 6 significant digits (short, stable text).

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace pcl {
namespace dss {
namespace dataset {
namespace detail {

using ojson = nlohmann::ordered_json;

/** \a v rounded to 6 significant digits (0 for a non-finite value) */
inline double
r6 (double v)
{
  if (!std::isfinite (v))
    return 0.0;
  char buf[32];
  std::snprintf (buf, sizeof (buf), "%.6g", v);
  return std::strtod (buf, nullptr);
}

inline ojson
vec3 (const Eigen::Vector3f& v)
{
  return ojson::array ({r6 (v.x ()), r6 (v.y ()), r6 (v.z ())});
}

} // namespace detail
} // namespace dataset
} // namespace dss
} // namespace pcl
