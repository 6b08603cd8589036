/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "model_folder.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/class_size_stats_json.h>
#include <pcl/dss/nets/orn/orn_model.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace pcl {
namespace dss {

using nets_detail::member;

Shape
ORNModelConfig::inputShape (int batch) const
{
  return {batch, numChannels (encoding), dims.x (), dims.y (), dims.z ()};
}

Shape
ORNModelConfig::imageShape () const
{
  return {1, 3, image_height, image_width};
}

void
ORNModelConfig::validate (const std::string& origin) const
{
  const std::string w = "[pcl::dss::ORNModelConfig::validate] " + origin + ": ";
  if ((dims.array () < 4).any () || (dims.array () > kMaxTSDFDim).any ())
    throw InvalidInput (w + "grid dims must lie in [4, " + std::to_string (kMaxTSDFDim) + "]");
  if (!(truncation > 0.f) || !std::isfinite (truncation))
    throw InvalidInput (w + "truncation must be positive");
  if (!(padding >= 1.f) || !std::isfinite (padding))
    throw InvalidInput (w + "padding must be finite and >= 1");
  if (image_width < 0 || image_height < 0 || (image_width > 0) != (image_height > 0) || image_width > 8192
      || image_height > 8192)
    throw InvalidInput (w + "the image size must be 0 x 0 (no 2D branch) or positive (at most 8192)");
  try {
    normalization.check ("pcl::dss::ORNModelConfig");
  } catch (const InvalidInput& e) {
    throw InvalidInput (w + e.what ());
  }
}

nlohmann::json
ORNModelConfig::toJson () const
{
  return {{"format", "pcl_dss_orn"},
          {"format_version", kORNModelFormatVersion},
          {"spec", kORNSpecFile},
          {"weights", kORNWeightsFile},
          {"weights_storage", toString (weights_storage)},
          {"tsdf",
           {{"encoding", encodingName (encoding)},
            {"truncation", truncation},
            {"padding", padding},
            {"dims", {dims.x (), dims.y (), dims.z ()}}}},
          {"image", {{"width", image_width}, {"height", image_height}}},
          {"box_regression", {{"mean", normalization.mean}, {"stddev", normalization.stddev}}},
          {"class_sizes", nlohmann::json::parse (classSizeStatsToJSON (sizes))},
          {"training", training}};
}

ORNModelConfig
ORNModelConfig::fromJson (const nlohmann::json& j, const std::string& origin)
{
  ORNModelConfig c;
  nets_detail::parseModelJson (origin, [&] {
    c.weights_storage = nets_detail::checkModelHeader (j, "pcl_dss_orn", kORNModelFormatVersion, origin);
    const nlohmann::json& t = member (j, "tsdf", origin);
    c.encoding = parseEncoding (member (t, "encoding", origin).get<std::string> ());
    c.truncation = member (t, "truncation", origin).get<float> ();
    c.padding = member (t, "padding", origin).get<float> ();
    c.dims = nets_detail::readDims (t, "tsdf", origin);
    const nlohmann::json& im = member (j, "image", origin);
    c.image_width = member (im, "width", origin).get<int> ();
    c.image_height = member (im, "height", origin).get<int> ();
    const nlohmann::json& r = member (j, "box_regression", origin);
    c.normalization.mean = member (r, "mean", origin).get<std::vector<float>> ();
    c.normalization.stddev = member (r, "stddev", origin).get<std::vector<float>> ();
    c.sizes = classSizeStatsFromJSON (member (j, "class_sizes", origin).dump (), origin + " (class_sizes)");
    if (j.contains ("training"))
      c.training = j.at ("training");
    c.validate (origin);
  });
  return c;
}

nlohmann::json
ornSpecWithInputs (const nlohmann::json& spec, const ORNModelConfig& config, int batch)
{
  static const char* where = "pcl::dss::ornSpecWithInputs";
  const bool spec_image = !nets_detail::specInputShape (spec, kORNImageBlob).empty ();
  if (spec_image != config.hasImage ())
    DSS_THROW (InvalidInput, where,
               spec_image ? "the spec has the 2D branch (input 'image') but model.json gives no image size"
                          : "model.json gives an image size but the spec has no input 'image'");
  std::map<std::string, Shape> inputs{{kORNInputBlob, config.inputShape (batch)}};
  if (config.hasImage ()) {
    inputs[kORNImageBlob] = config.imageShape ();
    inputs[kORNRoisBlob] = {batch, 5};
  }
  return nets_detail::specWithInputs (spec, inputs, {kORNScoreBlob, kORNBBoxBlob}, where);
}

TSDFOptions
ornTSDFOptions (const ORNModelConfig& config, int threads)
{
  TSDFOptions o;
  o.encoding = config.encoding;
  o.truncation = config.truncation;
  o.threads = threads;
  return o;
}

std::vector<Eigen::Vector4f>
proposalImageBoxes (const float* upright_xyz, const CameraModel& camera, const OrientedBox3DVector& proposals)
{
  static const char* where = "pcl::dss::proposalImageBoxes";
  if (!camera.isValid ())
    DSS_THROW (InvalidInput, where, "invalid camera");
  if (!upright_xyz && !proposals.empty ())
    DSS_THROW (InvalidInput, where, "no points");
  const int W = camera.width, H = camera.height;
  const std::size_t n = static_cast<std::size_t> (W) * H;
  // bucket the finite points in cells of 0.1 m (counting sort: cell start offsets, then pixel indices)
  constexpr float kCell = 0.1f;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant (std::numeric_limits<float>::max ()), hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Map<const Eigen::Vector3f> p (upright_xyz + 3 * i);
    if (p.allFinite ()) {
      lo = lo.cwiseMin (p);
      hi = hi.cwiseMax (p);
    }
  }
  const bool any = (lo.array () <= hi.array ()).all ();
  Eigen::Vector3i cells = Eigen::Vector3i::Ones ();
  if (any)
    cells = (((hi - lo) / kCell).array ().floor ().cast<int> () + 1).matrix ().cwiseMin (4096);
  auto cellOf = [&] (const Eigen::Vector3f& p) {
    Eigen::Vector3i c (0, 0, 0);
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp (static_cast<int> (std::floor ((p[a] - lo[a]) / kCell)), 0, cells[a] - 1);
    return c;
  };
  auto linear = [&] (const Eigen::Vector3i& c) {
    return (static_cast<std::size_t> (c.x ()) * cells.y () + c.y ()) * cells.z () + c.z ();
  };
  const std::size_t num_cells = static_cast<std::size_t> (cells.x ()) * cells.y () * cells.z ();
  std::vector<std::uint32_t> start (num_cells + 1, 0), order;
  if (any) {
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Map<const Eigen::Vector3f> p (upright_xyz + 3 * i);
      if (p.allFinite ())
        ++start[linear (cellOf (p)) + 1];
    }
    for (std::size_t c = 0; c < num_cells; ++c)
      start[c + 1] += start[c];
    order.resize (start[num_cells]);
    std::vector<std::uint32_t> fill (start.begin (), start.end () - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Map<const Eigen::Vector3f> p (upright_xyz + 3 * i);
      if (p.allFinite ())
        order[fill[linear (cellOf (p))]++] = static_cast<std::uint32_t> (i);
    }
  }
  std::vector<Eigen::Vector4f> out;
  out.reserve (proposals.size ());
  for (std::size_t b = 0; b < proposals.size (); ++b) {
    const OrientedBox3D& box = proposals[b];
    if (!box.isValid ())
      DSS_THROW (InvalidInput, where, "proposal " + std::to_string (b) + ": not a valid box");
    int u0 = W, v0 = H, u1 = -1, v1 = -1;
    if (any) {
      const auto bb = box.aabb ();
      if ((bb.second.array () >= lo.array ()).all () && (bb.first.array () <= hi.array ()).all ()) {
        const Eigen::Vector3i c0 = cellOf (bb.first), c1 = cellOf (bb.second);
        for (int x = c0.x (); x <= c1.x (); ++x)
          for (int y = c0.y (); y <= c1.y (); ++y)
            for (int z = c0.z (); z <= c1.z (); ++z) {
              const std::size_t c = linear (Eigen::Vector3i (x, y, z));
              for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
                const std::uint32_t i = order[k];
                if (!box.contains (Eigen::Map<const Eigen::Vector3f> (upright_xyz + 3 * i)))
                  continue;
                const int u = static_cast<int> (i % W), v = static_cast<int> (i / W);
                u0 = std::min (u0, u);
                u1 = std::max (u1, u);
                v0 = std::min (v0, v);
                v1 = std::max (v1, v);
              }
            }
      }
    }
    if (u1 >= 0) {
      out.emplace_back (u0, v0, u1 + 1, v1 + 1);
      continue;
    }
    // no point inside: the projected corners in front of the camera, clipped to the image
    Eigen::Vector2f pmin = Eigen::Vector2f::Constant (std::numeric_limits<float>::max ()), pmax = -pmin;
    for (const Eigen::Vector3f& corner : box.corners ()) {
      Eigen::Vector2f uv;
      float depth = 0.f;
      if (camera.projectUpright (corner, uv, depth)) {
        pmin = pmin.cwiseMin (uv);
        pmax = pmax.cwiseMax (uv);
      }
    }
    Eigen::Vector4f r (0.f, 0.f, static_cast<float> (W), static_cast<float> (H));
    if ((pmin.array () <= pmax.array ()).all ()) {
      const float x1 = std::clamp (pmin.x (), 0.f, static_cast<float> (W - 1));
      const float y1 = std::clamp (pmin.y (), 0.f, static_cast<float> (H - 1));
      const float x2 = std::clamp (pmax.x () + 1.f, x1 + 1.f, static_cast<float> (W));
      const float y2 = std::clamp (pmax.y () + 1.f, y1 + 1.f, static_cast<float> (H));
      r = Eigen::Vector4f (x1, y1, x2, y2);
    }
    out.push_back (r);
  }
  return out;
}

std::vector<float>
ornImageInput (const std::uint8_t* rgb, int width, int height, int out_width, int out_height)
{
  if (!rgb || width <= 0 || height <= 0 || out_width <= 0 || out_height <= 0)
    DSS_THROW (InvalidInput, "pcl::dss::ornImageInput", "no colour image or a bad image size");
  std::vector<float> out (static_cast<std::size_t> (3) * out_width * out_height);
  const float sx = static_cast<float> (width) / out_width, sy = static_cast<float> (height) / out_height;
  const std::size_t plane = static_cast<std::size_t> (out_width) * out_height;
  for (int y = 0; y < out_height; ++y) {
    const float fy = std::clamp ((y + 0.5f) * sy - 0.5f, 0.f, static_cast<float> (height - 1));
    const int y0 = static_cast<int> (fy), y1 = std::min (y0 + 1, height - 1);
    const float wy = fy - y0;
    for (int x = 0; x < out_width; ++x) {
      const float fx = std::clamp ((x + 0.5f) * sx - 0.5f, 0.f, static_cast<float> (width - 1));
      const int x0 = static_cast<int> (fx), x1 = std::min (x0 + 1, width - 1);
      const float wx = fx - x0;
      for (int c = 0; c < 3; ++c) {
        auto px = [&] (int xx, int yy) {
          return static_cast<float> (rgb[3 * (static_cast<std::size_t> (yy) * width + xx) + c]);
        };
        const float v
            = (1 - wy) * ((1 - wx) * px (x0, y0) + wx * px (x1, y0)) + wy * ((1 - wx) * px (x0, y1) + wx * px (x1, y1));
        out[c * plane + static_cast<std::size_t> (y) * out_width + x] = v / 255.f - 0.5f;
      }
    }
  }
  return out;
}

} // namespace dss
} // namespace pcl
