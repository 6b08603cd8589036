/*
 * pcl_dss: tests of RegionProposalNetwork (nets/rpn/region_proposal_network.h) and its model folder
 * (nets/rpn/rpn_model.h) on the CPU backend: the core against a reference assembled here from Net, the CPU TSDF and
 * pcl_dss_common's anchor functions; save/load round trips; bad model folders.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "test_rpn_utils.h"

#include <pcl/dss/common/anchor_occupancy.h>
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/nets/weights.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

namespace {

using namespace pcl::dss;
using pcl::dss::test::freshFolder;
using pcl::dss::test::rpnModelSpec;
using pcl::dss::test::sceneImage;
using pcl::dss::test::smallScenes;
using pcl::dss::test::tinyRPNConfig;

RPNRunOptions
cpuOptions ()
{
  RPNRunOptions o;
  o.threads = 2;
  return o;
}

/** The straightforward pipeline: TSDF of the scene grid, the net, a two-class softmax in double, empty anchors,
 * decoding. */
RpnProposals
referenceProposals (const nlohmann::json& spec, const RPNModelConfig& cfg, const RPNTrainingImage& im,
                    std::uint64_t seed, std::size_t* non_empty_count)
{
  // the room direction nearest to the camera's view (y forward): the yaw mod 90 degrees in [-45, 45]
  const float yaw = static_cast<float> (im.room_yaw - std::round (im.room_yaw / (M_PI / 2)) * (M_PI / 2));
  TSDFFrame frame;
  frame.points = im.points.data ();
  frame.camera = im.camera;
  frame.world_to_camera = im.camera.cameraToUpright ().transpose ();
  TSDFOptions to;
  to.encoding = cfg.encoding;
  to.truncation = cfg.truncation;
  TSDFVolume vol;
  computeTSDF (frame, TSDFGridVector (1, TSDFGrid::fromVoxelGrid (cfg.grid, yaw)), cfg.grid.dims, to, vol);

  nlohmann::json s = spec;
  s["layers"][0]["params"]["shape"] = {1, 3, cfg.grid.dims.x (), cfg.grid.dims.y (), cfg.grid.dims.z ()};
  Net net (s, makeCPUBackend (2), Phase::Test, seed);
  net.blob ("data").data.copyFrom (Tensor::fromVector (net.blob ("data").data.shape (), vol.data));
  net.forward ();

  const AnchorSet anchors = cfg.anchorSet ();
  const std::size_t P = static_cast<std::size_t> (anchors.positions ().prod ());
  std::vector<float> prob[2], bbox[2];
  const char* score_names[2] = {"score_l1", "score_l2"};
  const char* bbox_names[2] = {"bbox_l1", "bbox_l2"};
  for (int l = 0; l < 2; ++l) {
    const std::vector<float> sc = net.blob (score_names[l]).data.toVector ();
    bbox[l] = net.blob (bbox_names[l]).data.toVector ();
    const std::size_t A = sc.size () / (2 * P);
    prob[l].resize (sc.size ());
    for (std::size_t a = 0; a < A; ++a)
      for (std::size_t p = 0; p < P; ++p) {
        const double bg = sc[a * P + p], ob = sc[(A + a) * P + p];
        prob[l][a * P + p] = static_cast<float> (1.0 / (1.0 + std::exp (ob - bg)));
        prob[l][(A + a) * P + p] = static_cast<float> (1.0 / (1.0 + std::exp (bg - ob)));
      }
  }
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i + 2 < im.points.size (); i += 3)
    if (std::isfinite (im.points[i]) && std::isfinite (im.points[i + 1]) && std::isfinite (im.points[i + 2]))
      pts.emplace_back (im.points[i], im.points[i + 1], im.points[i + 2]);
  const EmptyAnchors empty = findEmptyAnchors (anchors, pts, yaw, cfg.empty);
  *non_empty_count = empty.num_non_empty;
  RpnHeadOutputs heads;
  for (int l = 0; l < 2; ++l) {
    heads.score[l] = prob[l].data ();
    heads.bbox[l] = bbox[l].data ();
  }
  return decodeRpnProposals (anchors, heads, empty.non_empty, yaw, cfg.proposals);
}

TEST (RegionProposalNetwork, MatchesTheReferencePipeline)
{
  const nlohmann::json spec = rpnModelSpec ();
  const RPNModelConfig cfg = tinyRPNConfig ();
  for (std::uint64_t scene : {0u, 1u}) {
    const RPNTrainingImage im = sceneImage (scene);
    RegionProposalNetwork rpn (spec, cfg, cpuOptions (), 7);
    const RPNResult r = rpn.compute (im.points.data (), im.camera, im.room_yaw);
    std::size_t ref_non_empty = 0;
    const RpnProposals ref = referenceProposals (spec, cfg, im, 7, &ref_non_empty);
    EXPECT_EQ (r.num_anchors, cfg.anchorSet ().numAnchors ());
    EXPECT_EQ (r.num_non_empty, ref_non_empty);
    EXPECT_LT (r.num_non_empty, r.num_anchors); // some anchors are empty (most of a room is air)
    EXPECT_GT (r.num_non_empty, r.num_anchors / 50) << "scene " << scene;
    ASSERT_GT (ref.boxes.size (), 10u);
    ASSERT_EQ (r.boxes.size (), ref.boxes.size ());
    ASSERT_EQ (r.anchor_type.size (), r.boxes.size ());
    const std::size_t P = static_cast<std::size_t> (cfg.anchorSet ().positions ().prod ());
    for (std::size_t i = 0; i < r.boxes.size (); ++i) {
      EXPECT_EQ (r.anchor[i], ref.anchor[i]) << "box " << i;
      EXPECT_EQ (r.anchor_type[i], static_cast<int> (ref.anchor[i] / static_cast<std::int64_t> (P)));
      EXPECT_NEAR (r.boxes[i].score, ref.boxes[i].score, 1e-6f) << "box " << i;
      EXPECT_LT ((r.boxes[i].centroid - ref.boxes[i].centroid).norm (), 1e-5f) << "box " << i;
      EXPECT_LT ((r.boxes[i].half_size - ref.boxes[i].half_size).norm (), 1e-5f) << "box " << i;
      EXPECT_NEAR (std::abs (r.boxes[i].basis.row (0).dot (ref.boxes[i].basis.row (0))), 1.f, 1e-5f);
    }
    for (std::size_t i = 1; i < r.boxes.size (); ++i)
      EXPECT_GE (r.boxes[i - 1].score, r.boxes[i].score);
  }
}

TEST (RegionProposalNetwork, VolumeInputGivesTheSameProposals)
{
  const RPNModelConfig cfg = tinyRPNConfig ();
  const RPNTrainingImage im = sceneImage (2);
  RegionProposalNetwork rpn (rpnModelSpec (), cfg, cpuOptions (), 3);
  const RPNResult a = rpn.compute (im.points.data (), im.camera, im.room_yaw);
  TSDFVolume vol;
  computeTSDF (tsdfFrameFromUpright (im.points.data (), im.camera), rpnSceneGrids (cfg, im.room_yaw), cfg.grid.dims,
               rpnTSDFOptions (cfg, 2, false), vol);
  const RPNResult b = rpn.compute (vol, finitePoints (im.points.data (), im.points.size () / 3), im.room_yaw);
  ASSERT_EQ (a.boxes.size (), b.boxes.size ());
  for (std::size_t i = 0; i < a.boxes.size (); ++i) {
    EXPECT_EQ (a.anchor[i], b.anchor[i]);
    EXPECT_EQ (a.boxes[i].score, b.boxes[i].score);
  }
  // a volume of another grid is refused
  TSDFVolume wrong = vol;
  wrong.dims = Eigen::Vector3i (26, 26, 13);
  EXPECT_THROW (rpn.compute (wrong, {}, im.room_yaw), InvalidInput);
}

TEST (RegionProposalNetwork, TopAndEmptyAnchorOptions)
{
  RPNModelConfig cfg = tinyRPNConfig ();
  const RPNTrainingImage im = sceneImage (0);
  RegionProposalNetwork rpn (rpnModelSpec (), cfg, cpuOptions (), 3);
  RpnProposalOptions po = cfg.proposals;
  po.top_total = 25;
  rpn.setProposalOptions (po);
  const RPNResult r = rpn.compute (im.points.data (), im.camera, im.room_yaw);
  EXPECT_EQ (r.boxes.size (), 25u);
  cfg.remove_empty = false;
  RegionProposalNetwork all (rpnModelSpec (), cfg, cpuOptions (), 3);
  const RPNResult ra = all.compute (im.points.data (), im.camera, im.room_yaw);
  EXPECT_EQ (ra.num_non_empty, ra.num_anchors);
}

TEST (RegionProposalNetwork, SaveLoadRoundTrip)
{
  const std::string dir = freshFolder ("roundtrip") + "/model";
  RPNModelConfig cfg = tinyRPNConfig ();
  cfg.training = {{"command", "test"}};
  const RPNTrainingImage im = sceneImage (1);
  RegionProposalNetwork rpn (rpnModelSpec (), cfg, cpuOptions (), 11);
  rpn.save (dir);
  for (const char* f : {kRPNModelFile, kRPNSpecFile, kRPNWeightsFile})
    EXPECT_TRUE (std::filesystem::exists (dir + "/" + f)) << f;
  auto loaded = RegionProposalNetwork::load (dir, cpuOptions ());
  EXPECT_EQ (loaded->config ().grid.dims, cfg.grid.dims);
  EXPECT_EQ (loaded->config ().training, cfg.training);
  EXPECT_EQ (loaded->config ().anchor_types.size (), 19u);
  const RPNResult a = rpn.compute (im.points.data (), im.camera, im.room_yaw);
  const RPNResult b = loaded->compute (im.points.data (), im.camera, im.room_yaw);
  ASSERT_EQ (a.boxes.size (), b.boxes.size ());
  for (std::size_t i = 0; i < a.boxes.size (); ++i) {
    EXPECT_EQ (a.anchor[i], b.anchor[i]);
    EXPECT_EQ (a.boxes[i].score, b.boxes[i].score);
    EXPECT_EQ (a.boxes[i].centroid, b.boxes[i].centroid);
  }
  // fp16 storage: half the bytes, same layout
  cfg.weights_storage = DType::Float16;
  RegionProposalNetwork half (rpnModelSpec (), cfg, cpuOptions (), 11);
  half.save (dir + "_half");
  EXPECT_LT (std::filesystem::file_size (dir + "_half/" + kRPNWeightsFile),
             std::filesystem::file_size (dir + "/" + kRPNWeightsFile));
  EXPECT_NO_THROW (RegionProposalNetwork::load (dir + "_half", cpuOptions ()));
}

/** The message of the IOError that loading \a dir throws ("" if none). */
std::string
loadError (const std::string& dir)
{
  try {
    RegionProposalNetwork::load (dir, cpuOptions ());
  } catch (const IOError& e) {
    return e.what ();
  }
  return "";
}

TEST (RegionProposalNetwork, BadModelFolders)
{
  const std::string base = freshFolder ("bad");
  RegionProposalNetwork rpn (rpnModelSpec (), tinyRPNConfig (), cpuOptions (), 1);
  const std::string good = base + "/good";
  rpn.save (good);
  ASSERT_EQ (loadError (good), "");

  EXPECT_NE (loadError (base + "/nothing").find ("not a model folder"), std::string::npos);

  auto copy = [&] (const std::string& name) {
    const std::string d = base + "/" + name;
    std::filesystem::copy (good, d);
    return d;
  };
  std::string d = copy ("no_model_json");
  std::filesystem::remove (d + "/model.json");
  EXPECT_NE (loadError (d).find ("model.json"), std::string::npos) << loadError (d);

  d = copy ("no_weights");
  std::filesystem::remove (d + "/weights.safetensors");
  EXPECT_NE (loadError (d).find ("weights.safetensors"), std::string::npos) << loadError (d);

  d = copy ("version");
  nlohmann::json m = nlohmann::json::parse (readFileToString (d + "/model.json"));
  m["format_version"] = 99;
  atomicWriteString (d + "/model.json", m.dump ());
  EXPECT_NE (loadError (d).find ("format_version 99"), std::string::npos) << loadError (d);

  d = copy ("missing_key");
  m.erase ("grid");
  m["format_version"] = kRPNModelFormatVersion;
  atomicWriteString (d + "/model.json", m.dump ());
  EXPECT_NE (loadError (d).find ("'grid' missing"), std::string::npos) << loadError (d);

  d = copy ("not_json");
  atomicWriteString (d + "/spec.json", "{ not json");
  EXPECT_NE (loadError (d).find ("spec.json: not valid JSON"), std::string::npos) << loadError (d);

  // the spec and the weights disagree: the loader names the blob and both shapes
  d = copy ("mismatch");
  nlohmann::json s = nlohmann::json::parse (readFileToString (d + "/spec.json"));
  for (auto& l : s["layers"])
    if (l["name"] == "score_l1")
      l["params"] = {{"num_output", 8}, {"kernel", {4, 4, 4}}, {"pad", 2}}; // same output shape
  atomicWriteString (d + "/spec.json", s.dump ());
  std::string e = loadError (d);
  EXPECT_NE (e.find ("weights.safetensors"), std::string::npos) << e;
  EXPECT_NE (e.find ("score_l1.weight"), std::string::npos) << e;
  EXPECT_NE (e.find ("[8, 8, 2, 2, 2]"), std::string::npos) << e;
  EXPECT_NE (e.find ("[8, 8, 4, 4, 4]"), std::string::npos) << e;

  // a spec made for another grid
  d = copy ("grid");
  s = nlohmann::json::parse (readFileToString (d + "/spec.json"));
  s["layers"][0]["params"]["shape"] = {1, 3, 208, 208, 100};
  atomicWriteString (d + "/spec.json", s.dump ());
  e = loadError (d);
  EXPECT_NE (e.find ("spec.json"), std::string::npos) << e;
  EXPECT_NE (e.find ("[1, 3, 26, 26, 12]"), std::string::npos) << e;

  // heads that do not fit the anchors (a level-1 head for 3 types instead of 4)
  d = copy ("heads");
  s = nlohmann::json::parse (readFileToString (d + "/spec.json"));
  for (auto& l : s["layers"])
    if (l["name"] == "score_l1")
      l["params"]["num_output"] = 6;
  atomicWriteString (d + "/spec.json", s.dump ());
  e = loadError (d);
  EXPECT_NE (e.find ("head 'score_l1'"), std::string::npos) << e;
}

TEST (RegionProposalNetwork, BadInput)
{
  RegionProposalNetwork rpn (rpnModelSpec (), tinyRPNConfig (), cpuOptions (), 1);
  RPNTrainingImage im = sceneImage (0);
  std::fill (im.points.begin (), im.points.end (), std::numeric_limits<float>::quiet_NaN ());
  EXPECT_THROW (rpn.compute (im.points.data (), im.camera, im.room_yaw), InvalidInput);
  EXPECT_THROW (rpn.compute (nullptr, im.camera, im.room_yaw), InvalidInput);
  nlohmann::json no_head = rpnModelSpec ();
  no_head["layers"].erase (no_head["layers"].size () - 1);
  EXPECT_THROW (RegionProposalNetwork (no_head, tinyRPNConfig (), cpuOptions (), 1), InvalidInput);
  RPNModelConfig bad = tinyRPNConfig ();
  bad.anchor_types.resize (4); // level 1 only
  EXPECT_THROW (RegionProposalNetwork (rpnModelSpec (), bad, cpuOptions (), 1), InvalidInput);
  RPNRunOptions cuda = cpuOptions ();
  cuda.device = TSDFDevice::CUDA;
  if (!cudaBackendBuilt ())
    EXPECT_THROW (RegionProposalNetwork (rpnModelSpec (), tinyRPNConfig (), cuda, 1), InvalidInput);
}

TEST (RPNModelConfig, JsonRoundTripAndAnchorGrid)
{
  const RPNModelConfig paper;
  const AnchorSet a = paper.anchorSet ();
  EXPECT_EQ (a.positions (), Eigen::Vector3i (53, 53, 26));
  EXPECT_NEAR (a.stride (), 0.1f, 1e-7f);
  EXPECT_EQ (a.numAnchors (), 1387646u);
  RPNModelConfig c = tinyRPNConfig ();
  c.encoding = TSDFEncoding::PROJECTIVE_DIRECTIONAL;
  c.weights_storage = DType::Float16;
  c.remove_empty = false;
  c.proposals.top_total = 300;
  const RPNModelConfig r = RPNModelConfig::fromJson (c.toJson (), "mem");
  EXPECT_EQ (r.toJson (), c.toJson ());
  EXPECT_EQ (r.anchorSet ().positions (), Eigen::Vector3i (7, 7, 4));
  EXPECT_EQ (r.typesOfLevel (1), 4);
  EXPECT_EQ (r.typesOfLevel (2), 15);
}

TEST (RPNModelConfig, TrainingSpecHasTheTwoLevelLoss)
{
  const RPNModelConfig c = tinyRPNConfig ();
  Net net (rpnTrainingSpec (rpnModelSpec (), c, 2), makeCPUBackend (1), Phase::Train, 1);
  EXPECT_EQ (net.blob ("data").data.shape (), (Shape{2, 3, 26, 26, 12}));
  EXPECT_EQ (net.blob ("label_l1").data.shape (), (Shape{2, 4 * 196}));
  EXPECT_EQ (net.blob ("label_l2").data.shape (), (Shape{2, 15 * 196}));
  EXPECT_EQ (net.blob ("target_l2").data.shape (), (Shape{2, 90, 7, 7, 4}));
  for (const char* l : {"cls_loss_l1", "reg_loss_l1", "cls_loss_l2", "reg_loss_l2"})
    EXPECT_TRUE (net.layer (l).isLoss ()) << l;
}

TEST (RPNModel, RoomYawNearestToTheView)
{
  const float q = static_cast<float> (M_PI / 2);
  for (float y : {0.f, 0.3f, -0.7f, 1.2f, 2.9f, -2.97904f, 3.1f, -3.14f, 10.f}) {
    const float r = rpnRoomYaw (y);
    EXPECT_GE (r, -q / 2 - 1e-6f) << y;
    EXPECT_LT (r, q / 2 + 1e-6f) << y;
    const float k = (y - r) / q; // a whole number of quarter turns
    EXPECT_NEAR (k, std::round (k), 1e-4f) << y;
  }
  EXPECT_NEAR (rpnRoomYaw (-2.97904f), -2.97904f + 2 * q, 1e-5f);
}

TEST (RPNModel, SoftmaxOfTwoClasses)
{
  const float score[4] = {0.f, 1.f, 2.f, -1.f}; // A = 1, P = 2: bg (0, 1), object (2, -1)
  float prob[4];
  rpnSoftmax (score, 1, 2, prob);
  EXPECT_NEAR (prob[2], 1.f / (1.f + std::exp (-2.f)), 1e-6f);
  EXPECT_NEAR (prob[3], 1.f / (1.f + std::exp (2.f)), 1e-6f);
  EXPECT_NEAR (prob[0] + prob[2], 1.f, 1e-6f);
  EXPECT_NEAR (prob[1] + prob[3], 1.f, 1e-6f);
}

} // namespace
