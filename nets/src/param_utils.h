/*
 * pcl_dss: internal helpers to read layer parameters from JSON with one-line errors (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/layer.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace param {

/** \brief Integer \a key of \a p in [lo, hi], else \a dflt when absent; InvalidInput (prefixed by \a w) otherwise. */
inline std::int64_t
getInt (const nlohmann::json& p, const char* key, std::int64_t dflt, std::int64_t lo, std::int64_t hi,
        const std::string& w)
{
  if (!p.contains (key))
    return dflt;
  const auto& v = p.at (key);
  if (!v.is_number_integer ())
    throw InvalidInput (w + "\"" + key + "\" must be an integer");
  const auto x = v.get<std::int64_t> ();
  if (x < lo || x > hi)
    throw InvalidInput (w + "\"" + key + "\" = " + std::to_string (x) + " is out of range [" + std::to_string (lo) +
                        ", " + std::to_string (hi) + "]");
  return x;
}

/** \brief Finite number \a key of \a p, else \a dflt. */
inline float
getFloat (const nlohmann::json& p, const char* key, float dflt, const std::string& w)
{
  if (!p.contains (key))
    return dflt;
  const auto& v = p.at (key);
  if (!v.is_number ())
    throw InvalidInput (w + "\"" + key + "\" must be a number");
  const auto x = v.get<double> ();
  if (!std::isfinite (x) || std::abs (x) > 3e38)
    throw InvalidInput (w + "\"" + key + "\" must be a finite float");
  return static_cast<float> (x);
}

/** \brief Boolean \a key of \a p, else \a dflt. */
inline bool
getBool (const nlohmann::json& p, const char* key, bool dflt, const std::string& w)
{
  if (!p.contains (key))
    return dflt;
  const auto& v = p.at (key);
  if (!v.is_boolean ())
    throw InvalidInput (w + "\"" + key + "\" must be true or false");
  return v.get<bool> ();
}

/** \brief String \a key of \a p, else \a dflt. */
inline std::string
getString (const nlohmann::json& p, const char* key, const std::string& dflt, const std::string& w)
{
  if (!p.contains (key))
    return dflt;
  const auto& v = p.at (key);
  if (!v.is_string ())
    throw InvalidInput (w + "\"" + key + "\" must be a string");
  return v.get<std::string> ();
}

/** \brief [weight, bias] pair of non-negative numbers (e.g. lr_mult) into \a out when present. */
inline void
getPair (const nlohmann::json& p, const char* key, float out[2], const std::string& w)
{
  if (!p.contains (key))
    return;
  const auto& v = p.at (key);
  if (!v.is_array () || v.size () != 2 || !v[0].is_number () || !v[1].is_number ())
    throw InvalidInput (w + "\"" + key + "\" must be [weight, bias]");
  for (int i = 0; i < 2; ++i) {
    const double x = v[static_cast<std::size_t> (i)].get<double> ();
    if (!std::isfinite (x) || x < 0 || x > 1e6)
      throw InvalidInput (w + "\"" + key + "\" must hold non-negative finite numbers");
    out[i] = static_cast<float> (x);
  }
}

/** \brief Check the bottom count is in [bmin, bmax] and the top count is \a ntop. */
inline void
checkCounts (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top, int bmin, int bmax, int ntop,
             const std::string& w)
{
  const int nb = static_cast<int> (bottom.size ());
  if (nb < bmin || nb > bmax)
    throw InvalidInput (w + "needs " + (bmin == bmax ? std::to_string (bmin) : std::to_string (bmin) + ".." + std::to_string (bmax)) +
                        " bottoms, has " + std::to_string (nb));
  if (static_cast<int> (top.size ()) != ntop || ntop < 1)
    throw InvalidInput (w + "needs " + std::to_string (std::max (ntop, 1)) + " tops, has " + std::to_string (top.size ()));
}

} // namespace param
} // namespace dss
} // namespace pcl
