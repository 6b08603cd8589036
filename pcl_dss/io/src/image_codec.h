/*
 * pcl_dss: internal helpers of pcl_dss_io (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <opencv2/core.hpp>

#include <cctype>
#include <cstdint>
#include <string>

namespace pcl {
namespace dss {
namespace detail {

// size limits of the readers: a file larger than these is refused before it is read (no reader loads without bound)
constexpr std::uintmax_t kMaxImageFileBytes = 1ull << 30;  ///< images (a 16384^2 PPM is 768 MiB)
constexpr std::uintmax_t kMaxSmallTextBytes = 1ull << 20;  ///< intrinsics.txt, extrinsics, scene.txt, K files
constexpr std::uintmax_t kMaxJSONBytes = 64ull << 20;      ///< detections, dataset indexes
constexpr std::uintmax_t kMaxAnnotationBytes = 4ull << 20; ///< annotation3Dfinal/index.json (SUN RGB-D: < 200 KiB)
constexpr std::uintmax_t kMaxPCDBytes = 4ull << 30;        ///< PCD clouds
constexpr std::size_t kMaxAnnotationObjects = 10000;       ///< objects in one annotation (SUN RGB-D: < 100)

/** \brief \a text on one line: newlines and tabs become spaces, trailing blanks removed (for error messages). */
inline std::string
oneLine (std::string text)
{
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == '\t')
      c = ' ';
  while (!text.empty () && text.back () == ' ')
    text.pop_back ();
  return text;
}

/** \brief Move \a pos past whitespace and '#' comments (to the end of their line) in a PNM / PGM header. */
inline void
skipPNMSpace (const std::string& b, std::size_t& pos)
{
  for (;;) {
    while (pos < b.size () && std::isspace (static_cast<unsigned char> (b[pos])))
      ++pos;
    if (pos < b.size () && b[pos] == '#') {
      while (pos < b.size () && b[pos] != '\n' && b[pos] != '\r')
        ++pos;
      continue;
    }
    return;
  }
}

/** \brief Decode an image held in memory; throws IOError naming \a source (empty, truncated PNG/JPEG, garbage). */
cv::Mat
decodeImage (const std::string& buffer, const std::string& source, int flags);

/** \brief cv::imwrite to \a path atomically (format from the extension); throws IOError. */
void
encodeImageFile (const std::string& path, const cv::Mat& image);

} // namespace detail
} // namespace dss
} // namespace pcl
