/*
 * pcl_dss: what the GPU tests of nets share: relative errors, tolerances per storage dtype, values as a dtype stores
 * them, normal samples.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/tensor.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace pcl {
namespace dss {
namespace test {

using Vecf = std::vector<float>;

/** ||a - b|| / ||b|| (1 when b is 0 and a is not); NaN anywhere gives +inf. */
inline double
relError (const Vecf& a, const Vecf& b)
{
  if (a.size () != b.size ())
    return std::numeric_limits<double>::infinity ();
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size (); ++i) {
    if (!std::isfinite (a[i]) || !std::isfinite (b[i]))
      return std::numeric_limits<double>::infinity ();
    const double d = static_cast<double> (a[i]) - b[i];
    num += d * d;
    den += static_cast<double> (b[i]) * b[i];
  }
  if (den == 0)
    return num == 0 ? 0 : 1;
  return std::sqrt (num / den);
}

inline double
tolFor (DType t)
{
  return t == DType::Float32 ? 1e-5 : 1e-2;
}

/** Values as \a t would store them (so both backends see identical inputs). */
inline Vecf
quantize (const Vecf& v, DType t)
{
  if (t == DType::Float32)
    return v;
  return Tensor::fromVector ({static_cast<std::int64_t> (v.size ())}, v).cast (t).cast (DType::Float32).toVector ();
}

inline Vecf
randn (std::mt19937_64& rng, std::size_t n, float scale = 1.f)
{
  std::normal_distribution<float> nd (0.f, scale);
  Vecf v (n);
  for (auto& x : v)
    x = nd (rng);
  return v;
}

} // namespace test
} // namespace dss
} // namespace pcl
