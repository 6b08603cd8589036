/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "model_folder.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/rpn/rpn_model.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace pcl {
namespace dss {

using nets_detail::member;
using nets_detail::readVec3;

using nets_detail::vec3Json;

AnchorSet
RPNModelConfig::anchorSet () const
{
  const Eigen::Vector3i positions = (grid.dims.array () / 4 + 1).matrix ();
  return AnchorSet (anchor_types, grid.origin, 4.f * grid.voxel_size, positions);
}

Shape
RPNModelConfig::inputShape (int batch) const
{
  return {batch, numChannels (encoding), grid.dims.x (), grid.dims.y (), grid.dims.z ()};
}

int
RPNModelConfig::typesOfLevel (int level) const
{
  return static_cast<int> (std::count_if (anchor_types.begin (), anchor_types.end (),
                                          [level] (const AnchorType& t) { return t.level == level; }));
}

void
RPNModelConfig::validate (const std::string& origin) const
{
  const std::string w = "[pcl::dss::RPNModelConfig::validate] " + origin + ": ";
  if (!grid.isValid () || (grid.dims.array () < 4).any ())
    throw InvalidInput (w + "invalid scene grid (dims of at least 4 voxels and a positive voxel size needed)");
  if (!(truncation > 0.f) || !std::isfinite (truncation))
    throw InvalidInput (w + "truncation must be positive");
  bool seen_level2 = false;
  for (const AnchorType& t : anchor_types) {
    if (t.level != 1 && t.level != 2)
      throw InvalidInput (w + "anchor level " + std::to_string (t.level) + " (levels are 1 and 2)");
    if (t.level == 1 && seen_level2)
      throw InvalidInput (w + "level-1 anchor types must come before the level-2 ones");
    seen_level2 = seen_level2 || t.level == 2;
  }
  if (typesOfLevel (1) == 0 || typesOfLevel (2) == 0)
    throw InvalidInput (w + "both levels need at least one anchor type");
  if (!(empty.min_density >= 0.0) || !(empty.counted_fraction > 0.f && empty.counted_fraction <= 1.f))
    throw InvalidInput (w + "empty-anchor density must be >= 0 and the counted fraction in (0, 1]");
  if (!(proposals.nms_iou > 0.f && proposals.nms_iou <= 1.f))
    throw InvalidInput (w + "NMS threshold must be in (0, 1]");
  (void)anchorSet (); // the anchor set checks the sizes
}

nlohmann::json
RPNModelConfig::toJson () const
{
  nlohmann::json types = nlohmann::json::array ();
  for (const AnchorType& t : anchor_types)
    types.push_back ({{"size", vec3Json (t.size)}, {"level", t.level}});
  const AnchorSet a = anchorSet ();
  return {
      {"format", "pcl_dss_rpn"},
      {"format_version", kRPNModelFormatVersion},
      {"spec", kRPNSpecFile},
      {"weights", kRPNWeightsFile},
      {"weights_storage", toString (weights_storage)},
      {"grid",
       {{"origin", vec3Json (grid.origin)},
        {"voxel_size", grid.voxel_size},
        {"dims", {grid.dims.x (), grid.dims.y (), grid.dims.z ()}},
        {"frame", "room (the upright frame turned by the room yaw about z)"}}},
      {"tsdf", {{"encoding", encodingName (encoding)}, {"truncation", truncation}}},
      {"anchors",
       {{"types", types},
        {"first_center", vec3Json (a.firstCenter ())},
        {"stride", a.stride ()},
        {"positions", {a.positions ().x (), a.positions ().y (), a.positions ().z ()}}}},
      {"empty_anchors",
       {{"remove", remove_empty}, {"min_density", empty.min_density}, {"counted_fraction", empty.counted_fraction}}},
      {"proposals",
       {{"nms_iou", proposals.nms_iou},
        {"top_per_type", proposals.top_per_type},
        {"top_total", proposals.top_total},
        {"max_log_size", proposals.max_log_size}}},
      {"training", training}};
}

RPNModelConfig
RPNModelConfig::fromJson (const nlohmann::json& j, const std::string& origin)
{
  RPNModelConfig c;
  nets_detail::parseModelJson (origin, [&] {
    c.weights_storage = nets_detail::checkModelHeader (j, "pcl_dss_rpn", kRPNModelFormatVersion, origin);
    const nlohmann::json& g = member (j, "grid", origin);
    c.grid.origin = readVec3 (g, "origin", origin);
    c.grid.voxel_size = member (g, "voxel_size", origin).get<float> ();
    c.grid.dims = nets_detail::readDims (g, "grid", origin);
    const nlohmann::json& t = member (j, "tsdf", origin);
    c.encoding = parseEncoding (member (t, "encoding", origin).get<std::string> ());
    c.truncation = member (t, "truncation", origin).get<float> ();
    const nlohmann::json& a = member (j, "anchors", origin);
    c.anchor_types.clear ();
    for (const auto& at : member (a, "types", origin))
      c.anchor_types.push_back ({readVec3 (at, "size", origin), member (at, "level", origin).get<int> ()});
    const nlohmann::json& e = member (j, "empty_anchors", origin);
    c.remove_empty = member (e, "remove", origin).get<bool> ();
    c.empty.min_density = member (e, "min_density", origin).get<double> ();
    c.empty.counted_fraction = member (e, "counted_fraction", origin).get<float> ();
    const nlohmann::json& p = member (j, "proposals", origin);
    c.proposals.nms_iou = member (p, "nms_iou", origin).get<float> ();
    c.proposals.top_per_type = member (p, "top_per_type", origin).get<int> ();
    c.proposals.top_total = member (p, "top_total", origin).get<int> ();
    c.proposals.max_log_size = member (p, "max_log_size", origin).get<float> ();
    if (j.contains ("training"))
      c.training = j.at ("training");
    c.validate (origin);
    // the stored anchor grid must be the one the grid gives (a model written by another rule would decode wrongly)
    const AnchorSet s = c.anchorSet ();
    if ((readVec3 (a, "first_center", origin) - s.firstCenter ()).cwiseAbs ().maxCoeff () > 1e-5f
        || std::abs (member (a, "stride", origin).get<float> () - s.stride ()) > 1e-6f)
      throw IOError (origin, "model.json: the anchor grid does not follow from the scene grid");
  });
  return c;
}

nlohmann::json
rpnSpecWithInput (const nlohmann::json& spec, const Shape& input_shape)
{
  std::vector<std::string> heads;
  for (int l = 0; l < 2; ++l)
    heads.insert (heads.end (), {kRPNScoreBlob[l], kRPNBBoxBlob[l]});
  return nets_detail::specWithInputs (spec, {{kRPNInputBlob, input_shape}}, heads, "pcl::dss::rpnSpecWithInput");
}

nlohmann::json
rpnTrainingSpec (const nlohmann::json& spec, const RPNModelConfig& config, int batch)
{
  nlohmann::json s = rpnSpecWithInput (spec, config.inputShape (batch));
  auto& L = s["layers"];
  // the heads start small (Gaussian, std 0.01, as Faster R-CNN's RPN): He-normal heads give logits and offsets of
  // several units, a softmax loss of 5 and more, and a slow first few hundred iterations
  for (auto& layer : L)
    for (int l = 0; l < 2; ++l)
      if ((layer["name"] == kRPNScoreBlob[l] || layer["name"] == kRPNBBoxBlob[l])
          && !layer["params"].contains ("weight_std"))
        layer["params"]["weight_std"] = 0.01;
  const Eigen::Vector3i pos = config.anchorSet ().positions ();
  const std::int64_t P = static_cast<std::int64_t> (pos.prod ());
  for (int lvl = 1; lvl <= 2; ++lvl) {
    const std::int64_t A = config.typesOfLevel (lvl);
    const std::string l = "_l" + std::to_string (lvl);
    const Shape offsets{batch, 6 * A, pos.x (), pos.y (), pos.z ()};
    L.push_back (
        {{"name", "label" + l}, {"type", "Input"}, {"tops", {"label" + l}}, {"params", {{"shape", {batch, A * P}}}}});
    L.push_back (
        {{"name", "target" + l}, {"type", "Input"}, {"tops", {"target" + l}}, {"params", {{"shape", offsets}}}});
    L.push_back ({{"name", "bw" + l}, {"type", "Input"}, {"tops", {"bw" + l}}, {"params", {{"shape", offsets}}}});
    L.push_back ({{"name", "score_flat" + l},
                  {"type", "Reshape"},
                  {"bottoms", {"score" + l}},
                  {"tops", {"score_flat" + l}},
                  {"params", {{"shape", {0, 2, -1}}}}});
    L.push_back ({{"name", "cls_loss" + l},
                  {"type", "SoftmaxWithLoss"},
                  {"bottoms", {"score_flat" + l, "label" + l}},
                  {"tops", {"cls_loss" + l}},
                  {"params", {{"ignore_label", -1}, {"normalization", "valid"}}}});
    L.push_back ({{"name", "reg_loss" + l},
                  {"type", "SmoothL1Loss"},
                  {"bottoms", {"bbox" + l, "target" + l, "bw" + l}},
                  {"tops", {"reg_loss" + l}},
                  {"params", {{"normalization", "weights"}}}});
  }
  return s;
}

TSDFFrame
tsdfFrameFromUpright (const float* upright_xyz, const CameraModel& camera)
{
  TSDFFrame f;
  f.points = upright_xyz;
  f.camera = camera;
  f.world_to_camera = camera.cameraToUpright ().transpose ();
  f.world_to_camera_t.setZero ();
  return f;
}

float
rpnRoomYaw (float room_yaw)
{
  const double q = M_PI / 2;
  double y = std::fmod (static_cast<double> (room_yaw) + M_PI / 4, q);
  if (y < 0)
    y += q;
  return static_cast<float> (y - M_PI / 4);
}

TSDFGridVector
rpnSceneGrids (const RPNModelConfig& config, float room_yaw)
{
  return TSDFGridVector (1, TSDFGrid::fromVoxelGrid (config.grid, rpnRoomYaw (room_yaw)));
}

TSDFOptions
rpnTSDFOptions (const RPNModelConfig& config, int threads, bool half)
{
  TSDFOptions o;
  o.encoding = config.encoding;
  o.truncation = config.truncation;
  o.threads = threads;
  o.half = half;
  return o;
}

std::vector<Eigen::Vector3f>
finitePoints (const float* xyz, std::size_t n)
{
  std::vector<Eigen::Vector3f> p;
  p.reserve (n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f v (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    if (v.allFinite ())
      p.push_back (v);
  }
  return p;
}

void
rpnSoftmax (const float* score, int num_types, std::size_t positions, float* prob)
{
  const std::size_t A = static_cast<std::size_t> (num_types);
  for (std::size_t a = 0; a < A; ++a)
    for (std::size_t p = 0; p < positions; ++p) {
      const float bg = score[a * positions + p], ob = score[(A + a) * positions + p];
      const float m = std::max (bg, ob);
      const float eb = std::exp (bg - m), eo = std::exp (ob - m);
      const float inv = 1.f / (eb + eo);
      prob[a * positions + p] = eb * inv;
      prob[(A + a) * positions + p] = eo * inv;
    }
}

} // namespace dss
} // namespace pcl
