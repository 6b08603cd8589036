/*
 * pcl_dss: what Conv and Pool share in laying a window over their input (not installed); each layer keeps its own
 * checks of the result and their messages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/layer.h>

#include <cstdint>
#include <string>

namespace pcl {
namespace dss {
namespace layers {

/** \brief The spatial rank a Conv or Pool spec \a p asks for: the length of its "kernel" array, else 3. */
inline int
windowRank (const nlohmann::json& p)
{
  if (p.contains ("kernel") && p.at ("kernel").is_array ())
    return static_cast<int> (p.at ("kernel").size ());
  return 3;
}

/** \brief Throws InvalidInput (prefixed by \a w) unless input \a s has rank \a spatial + 2 (\a noun: "kernel" or
 * "window", what the message calls the window). */
inline void
checkWindowRank (const Shape& s, int spatial, const char* noun, const std::string& w)
{
  if (static_cast<int> (s.size ()) != spatial + 2)
    throw InvalidInput (w + "input " + shapeToString (s) + " does not fit a " + std::to_string (spatial) + "D " + noun
                        + " (need rank " + std::to_string (spatial + 2) + ")");
}

/** \brief \a win over input \a s (rank kernel size + 2) on three axes, a 2D window's leading axis of extent 1 with
 * kernel 1, stride 1, pad 0: input extent \a in, kernel \a k, stride \a st, pad \a p. */
inline void
windowAxes (const WindowParams& win, const Shape& s, std::int64_t in[3], std::int64_t k[3], std::int64_t st[3],
            std::int64_t p[3])
{
  const int spatial = static_cast<int> (win.kernel.size ());
  const int off = 3 - spatial;
  for (int i = 0; i < 3; ++i) {
    in[i] = 1, k[i] = 1, st[i] = 1, p[i] = 0;
  }
  for (int i = 0; i < spatial; ++i) {
    const auto ui = static_cast<std::size_t> (i);
    in[off + i] = s[2 + ui];
    k[off + i] = win.kernel[ui];
    st[off + i] = win.stride[ui];
    p[off + i] = win.pad[ui];
  }
}

} // namespace layers
} // namespace dss
} // namespace pcl
