/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief A depth image in metres, row-major; 0 = missing. */
struct DepthImage
{
  int width = 0, height = 0;
  std::vector<float> data; ///< width x height, metres, 0 = missing

  /** \brief Depth at pixel (u, v) (no bounds check). */
  float
  at (int u, int v) const
  {
    return data[static_cast<std::size_t> (v) * width + u];
  }
};

/** \brief An 8-bit RGB image, interleaved, row-major. */
struct ColorImage
{
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb; ///< 3 x width x height, R G B order
};

/** \brief SUN RGB-D's depth encoding: the stored uint16 D is rotated left by 3 bits; d_mm = (D >> 3) | (D << 13).
 * \return metres, 0 where d_mm is 0 or d_mm / 1000 > \a max_depth (the toolbox ignores > 8 m) */
float
decodeSUNRGBDDepth (std::uint16_t stored, float max_depth = 8.f);

/** \brief Inverse of \ref decodeSUNRGBDDepth: metres -> stored uint16 (rounded to mm; <= 0, NaN or > 65.535 m -> 0,
 * i.e. missing). */
std::uint16_t
encodeSUNRGBDDepth (float metres);

/** \brief Decode a 16-bit single-channel PNG held in \a buffer as depth: metres = value / \a scale; 0 stays missing,
 * values beyond \a max_depth become missing. The buffer-level core of \ref loadDepthPNG (fuzzed); \a source names it
 * in error messages. \throws IOError (empty, not a PNG, truncated, garbage, not 16-bit single channel, too large). */
DepthImage
decodeDepthPNG (const std::string& buffer, const std::string& source, float scale, float max_depth = 1e30f);

/** \brief Decode a SUN RGB-D depth PNG held in \a buffer (3-bit rotation, mm, > \a max_depth ignored); the core of
 * \ref loadSUNRGBDDepthPNG. \throws IOError naming \a source. */
DepthImage
decodeSUNRGBDDepthPNG (const std::string& buffer, const std::string& source, float max_depth = 8.f);

/** \brief Decode a colour image held in \a buffer (JPEG, PNG, PPM ...; grey is expanded to RGB); the core of
 * \ref loadColorImage. \throws IOError naming \a source (empty, undecodable, truncated, too large). */
ColorImage
decodeColorImage (const std::string& buffer, const std::string& source);

/** \brief Images with more pixels than this (width x height) are rejected before decoding (a 16k x 16k frame). */
constexpr long long kMaxImagePixels = 16384LL * 16384LL;

/** \brief Load a 16-bit single-channel PNG as depth: metres = value / \a scale (TUM: 5000, mm PNGs: 1000); 0 stays
 * missing, values beyond \a max_depth become missing. Throws IOError (missing file, not a PNG, truncated, not
 * 16-bit single channel). */
DepthImage
loadDepthPNG (const std::string& path, float scale, float max_depth = 1e30f);

/** \brief Load a SUN RGB-D depth PNG (3-bit rotation, mm, > \a max_depth ignored). Throws IOError. */
DepthImage
loadSUNRGBDDepthPNG (const std::string& path, float max_depth = 8.f);

/** \brief Write depth as a SUN RGB-D depth PNG (mm, 3-bit rotation), atomically. Throws IOError. */
void
saveSUNRGBDDepthPNG (const DepthImage& depth, const std::string& path);

/** \brief Load a colour image (JPEG, PNG, PPM ...; grey images are expanded to RGB). Throws IOError (missing,
 * undecodable, truncated). */
ColorImage
loadColorImage (const std::string& path);

/** \brief Write a colour image; the format follows the extension (.png, .jpg). Atomic. Throws IOError. */
void
saveColorImage (const ColorImage& image, const std::string& path);

} // namespace dss
} // namespace pcl
