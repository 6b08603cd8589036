/*
 * pcl_dss: tests of the ORN core (nets/orn/object_recognition_network.h) on the CPU: against the ORN assembled by
 * hand (Net + computeTSDF + postprocessDetections), batches, the model folder and bad input.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda_test_utils.h"
#include "test_orn_utils.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/nets/class_size_stats_json.h>
#include <pcl/dss/nets/device_memory.h>
#include <pcl/dss/nets/orn/object_recognition_network.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {

using namespace pcl::dss;
using pcl::dss::test::freshFolder;
using pcl::dss::test::ornScene;
using pcl::dss::test::relError;
using pcl::dss::test::rpnModelSpec;
using pcl::dss::test::tinyORNConfig;

const char*
specName (bool rgbd)
{
  return rgbd ? "orn_tiny_rgbd.json" : "orn_tiny.json";
}

ORNRunOptions
cpuOptions (int max_batch = 500)
{
  ORNRunOptions o;
  o.threads = 2;
  o.max_batch = max_batch;
  return o;
}

void
expectSameDetections (const Detections& a, const Detections& b, float tol)
{
  ASSERT_EQ (a.boxes.size (), b.boxes.size ());
  for (std::size_t i = 0; i < a.boxes.size (); ++i) {
    EXPECT_EQ (a.boxes[i].label, b.boxes[i].label) << "box " << i;
    EXPECT_EQ (a.proposal[i], b.proposal[i]) << "box " << i;
    EXPECT_NEAR (a.boxes[i].score, b.boxes[i].score, tol) << "box " << i;
    EXPECT_LT ((a.boxes[i].centroid - b.boxes[i].centroid).norm (), 1e-4f) << "box " << i;
    EXPECT_LT ((a.boxes[i].half_size - b.boxes[i].half_size).norm (), 1e-4f) << "box " << i;
  }
}

class ORNBranches : public ::testing::TestWithParam<bool>
{
};

TEST_P (ORNBranches, MatchesTheReferencePipeline)
{
  const bool rgbd = GetParam ();
  const auto scene = ornScene (0);
  ASSERT_GE (scene.proposals.size (), 5u);
  ORNModelConfig cfg = tinyORNConfig (rgbd);
  cfg.sizes = ClassSizeStats::fromBoxes (scene.image.boxes);
  ObjectRecognitionNetwork orn (rpnModelSpec (specName (rgbd)), cfg, cpuOptions (), 11);
  const ORNResult r = orn.compute (scene.frame (), scene.proposals);
  const auto ref = pcl::dss::test::referenceORN (rpnModelSpec (specName (rgbd)), cfg, orn.net (), scene);
  ASSERT_EQ (r.scores.size (), scene.proposals.size () * kNumOrnClasses);
  ASSERT_EQ (r.offsets.size (), scene.proposals.size () * kNumOrnClasses * 6);
  EXPECT_LT (relError (r.scores, ref.scores), 1e-5);
  EXPECT_LT (relError (r.offsets, ref.offsets), 1e-5);
  // the scores differ between the proposals (the volumes reach the net, not one volume repeated)
  EXPECT_GT (relError (std::vector<float> (r.scores.begin (), r.scores.begin () + kNumOrnClasses),
                       std::vector<float> (r.scores.begin () + kNumOrnClasses, r.scores.begin () + 2 * kNumOrnClasses)),
             1e-4);
  const Detections want
      = postprocessDetections (scene.proposals, ref.scores, ref.offsets, cfg.normalization, cfg.sizes);
  ASSERT_FALSE (want.boxes.empty ());
  expectSameDetections (r.detections, want, 1e-5f);
}

TEST_P (ORNBranches, BatchesGiveTheResultOfOneBatch)
{
  const bool rgbd = GetParam ();
  const auto scene = ornScene (1, 6);
  ObjectRecognitionNetwork one (rpnModelSpec (specName (rgbd)), tinyORNConfig (rgbd), cpuOptions (), 12);
  ObjectRecognitionNetwork three (rpnModelSpec (specName (rgbd)), tinyORNConfig (rgbd), cpuOptions (3), 12);
  const ORNResult a = one.compute (scene.frame (), scene.proposals);
  const ORNResult b = three.compute (scene.frame (), scene.proposals);
  ASSERT_GT (scene.proposals.size (), 6u); // several batches, the last one smaller
  EXPECT_LT (relError (b.scores, a.scores), 1e-5);
  EXPECT_LT (relError (b.offsets, a.offsets), 1e-5);
  expectSameDetections (b.detections, a.detections, 1e-5f);
  // a second frame through the same object (the blobs resized back and forth)
  const auto other = ornScene (2, 2);
  const ORNResult c = three.compute (other.frame (), other.proposals);
  const ORNResult d = one.compute (other.frame (), other.proposals);
  EXPECT_LT (relError (c.scores, d.scores), 1e-5);
}

INSTANTIATE_TEST_SUITE_P (DepthAndRGBD, ORNBranches, ::testing::Values (false, true),
                          [] (const ::testing::TestParamInfo<bool>& i) { return i.param ? "RGBD" : "Depth"; });

TEST (ObjectRecognitionNetwork, PostprocessSwitches)
{
  const auto scene = ornScene (0);
  ORNModelConfig cfg = tinyORNConfig (false);
  cfg.sizes = ClassSizeStats::fromBoxes (scene.image.boxes);
  ObjectRecognitionNetwork orn (rpnModelSpec ("orn_tiny.json"), cfg, cpuOptions (), 13);
  DetectionPostprocessOptions po;
  po.box_regression = false;
  po.size_pruning = false;
  orn.setPostprocessOptions (po);
  const ORNResult r = orn.compute (scene.frame (), scene.proposals);
  const Detections want
      = postprocessDetections (scene.proposals, r.scores, r.offsets, cfg.normalization, cfg.sizes, po);
  expectSameDetections (r.detections, want, 0.f);
  for (std::size_t i = 0; i < r.detections.boxes.size (); ++i) // no regression: each box is its proposal's
    EXPECT_LT ((r.detections.boxes[i].centroid - scene.proposals[r.detections.proposal[i]].centroid).norm (), 1e-6f);
}

TEST (ObjectRecognitionNetwork, SaveLoadRoundTrip)
{
  for (bool rgbd : {false, true}) {
    const auto scene = ornScene (0);
    ORNModelConfig cfg = tinyORNConfig (rgbd);
    cfg.sizes = ClassSizeStats::fromBoxes (scene.image.boxes);
    cfg.training = {{"iterations", 3}};
    ObjectRecognitionNetwork orn (rpnModelSpec (specName (rgbd)), cfg, cpuOptions (), 14);
    const std::string dir = freshFolder (std::string ("orn_model_") + (rgbd ? "rgbd" : "depth")) + "/model";
    orn.save (dir);
    auto loaded = ObjectRecognitionNetwork::load (dir, cpuOptions (4));
    EXPECT_EQ (loaded->config ().toJson (), cfg.toJson ());
    EXPECT_EQ (loaded->config ().hasImage (), rgbd);
    const ORNResult a = orn.compute (scene.frame (), scene.proposals);
    const ORNResult b = loaded->compute (scene.frame (), scene.proposals);
    EXPECT_LT (relError (b.scores, a.scores), 1e-6);
    expectSameDetections (b.detections, a.detections, 1e-6f);
  }
}

TEST (ORNModelConfig, JsonRoundTrip)
{
  ORNModelConfig c = tinyORNConfig (true);
  c.encoding = TSDFEncoding::PROJECTIVE_DIRECTIONAL;
  c.padding = 1.5f;
  c.weights_storage = DType::Float16;
  c.sizes = ClassSizeStats::fromBoxes (ornScene (0).image.boxes);
  const ORNModelConfig d = ORNModelConfig::fromJson (c.toJson (), "test");
  EXPECT_EQ (d.toJson (), c.toJson ());
  EXPECT_EQ (d.encoding, c.encoding);
  EXPECT_EQ (d.dims, c.dims);
  EXPECT_EQ (d.image_width, 32);
  EXPECT_EQ (d.normalization.stddev, c.normalization.stddev);
  EXPECT_EQ (classSizeStatsToJSON (d.sizes), classSizeStatsToJSON (c.sizes));
}

/** Write \a j to \a path. */
void
writeJson (const std::string& path, const nlohmann::json& j)
{
  std::ofstream (path) << j.dump (1);
}

/** Throws IOError whose message names \a what. */
void
expectIOError (const std::string& folder, const std::string& what)
{
  try {
    ObjectRecognitionNetwork::load (folder, cpuOptions ());
    ADD_FAILURE () << "no error for " << what;
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find (what), std::string::npos) << e.what ();
  }
}

TEST (ObjectRecognitionNetwork, BadModelFolders)
{
  const std::string base = freshFolder ("orn_bad");
  expectIOError (base + "/none", "not a model folder");
  ObjectRecognitionNetwork orn (rpnModelSpec ("orn_tiny.json"), tinyORNConfig (false), cpuOptions (), 15);
  const std::string good = base + "/good";
  orn.save (good);
  auto copy = [&] (const std::string& name) {
    const std::string d = base + "/" + name;
    std::filesystem::copy (good, d, std::filesystem::copy_options::recursive);
    return d;
  };
  const nlohmann::json model = nlohmann::json::parse (readFileToString (good + "/model.json"));
  const nlohmann::json spec = nlohmann::json::parse (readFileToString (good + "/spec.json"));
  {
    const std::string d = copy ("no_model");
    std::filesystem::remove (d + "/model.json");
    expectIOError (d, "model.json");
  }
  {
    const std::string d = copy ("no_weights");
    std::filesystem::remove (d + "/weights.safetensors");
    expectIOError (d, "weights.safetensors");
  }
  {
    const std::string d = copy ("malformed");
    std::ofstream (d + "/model.json") << "{\"format\": ";
    expectIOError (d, "not valid JSON");
  }
  {
    const std::string d = copy ("version");
    nlohmann::json m = model;
    m["format_version"] = 99;
    writeJson (d + "/model.json", m);
    expectIOError (d, "format_version");
  }
  {
    const std::string d = copy ("rpn_model");
    nlohmann::json m = model;
    m["format"] = "pcl_dss_rpn";
    writeJson (d + "/model.json", m);
    expectIOError (d, "pcl_dss_orn");
  }
  {
    const std::string d = copy ("missing_key");
    nlohmann::json m = model;
    m.erase ("box_regression");
    writeJson (d + "/model.json", m);
    expectIOError (d, "box_regression");
  }
  {
    const std::string d = copy ("bad_stddev");
    nlohmann::json m = model;
    m["box_regression"]["stddev"][5] = 0.0;
    writeJson (d + "/model.json", m);
    expectIOError (d, "stddev");
  }
  {
    const std::string d = copy ("short_mean");
    nlohmann::json m = model;
    m["box_regression"]["mean"].erase (0);
    writeJson (d + "/model.json", m);
    expectIOError (d, "normalisation");
  }
  {
    const std::string d = copy ("dims");
    nlohmann::json m = model;
    m["tsdf"]["dims"] = {10, 10, 10};
    writeJson (d + "/model.json", m);
    expectIOError (d, "spec.json");
  }
  {
    const std::string d = copy ("image_without_branch");
    nlohmann::json m = model;
    m["image"] = {{"width", 32}, {"height", 24}};
    writeJson (d + "/model.json", m);
    expectIOError (d, "no input 'image'");
  }
  {
    const std::string d = copy ("no_head");
    nlohmann::json s = spec;
    s["layers"].erase (s["layers"].size () - 1);
    writeJson (d + "/spec.json", s);
    expectIOError (d, "bbox_pred");
  }
  {
    // the weights of another net: the rgbd spec's fc2 takes the concatenation
    const std::string d = copy ("other_weights");
    ObjectRecognitionNetwork other (rpnModelSpec ("orn_tiny_rgbd.json"), tinyORNConfig (true), cpuOptions (), 16);
    other.save (base + "/rgbd");
    std::filesystem::copy_file (base + "/rgbd/weights.safetensors", d + "/weights.safetensors",
                                std::filesystem::copy_options::overwrite_existing);
    expectIOError (d, "weights.safetensors");
  }
}

TEST (ObjectRecognitionNetwork, BadInput)
{
  const auto scene = ornScene (0);
  ObjectRecognitionNetwork rgbd (rpnModelSpec ("orn_tiny_rgbd.json"), tinyORNConfig (true), cpuOptions (), 17);
  EXPECT_THROW (rgbd.compute (scene.frame (false), scene.proposals), InvalidInput); // no colour for the 2D branch
  ObjectRecognitionNetwork depth (rpnModelSpec ("orn_tiny.json"), tinyORNConfig (false), cpuOptions (), 17);
  EXPECT_NO_THROW (depth.compute (scene.frame (false), scene.proposals)); // the depth-only model needs none
  EXPECT_TRUE (depth.compute (scene.frame (), {}).detections.boxes.empty ());
  ORNFrame no_points = scene.frame ();
  no_points.upright_xyz = nullptr;
  EXPECT_THROW (depth.compute (no_points, scene.proposals), InvalidInput);
  OrientedBox3DVector bad = scene.proposals;
  bad[1].half_size.x () = -1.f;
  EXPECT_THROW (depth.compute (scene.frame (), bad), InvalidInput);
  // a spec with the 2D branch and a config without it, and the other way round
  EXPECT_THROW (ObjectRecognitionNetwork (rpnModelSpec ("orn_tiny_rgbd.json"), tinyORNConfig (false), cpuOptions ()),
                InvalidInput);
  EXPECT_THROW (ObjectRecognitionNetwork (rpnModelSpec ("orn_tiny.json"), tinyORNConfig (true), cpuOptions ()),
                InvalidInput);
  EXPECT_THROW (ObjectRecognitionNetwork (rpnModelSpec ("orn_tiny.json"), tinyORNConfig (false), cpuOptions (0)),
                InvalidInput);
  nlohmann::json few = rpnModelSpec ("orn_tiny.json");
  for (auto& l : few["layers"])
    if (l["name"] == "cls_score")
      l["params"]["num_output"] = 19;
  EXPECT_THROW (ObjectRecognitionNetwork (few, tinyORNConfig (false), cpuOptions ()), InvalidInput);
  if (!device::available ()) { // no usable GPU here: a clear error, not a crash
    ORNRunOptions cuda = cpuOptions ();
    cuda.device = TSDFDevice::CUDA;
    EXPECT_THROW (ObjectRecognitionNetwork (rpnModelSpec ("orn_tiny.json"), tinyORNConfig (false), cuda), InvalidInput);
  }
}

TEST (ORNModel, TightImageBoxesMatchBruteForce)
{
  const auto scene = ornScene (3, 8);
  OrientedBox3DVector boxes = scene.proposals;
  // a box behind the camera and one far outside the room: no points, the fallback boxes
  boxes.push_back (OrientedBox3D::fromYaw (Eigen::Vector3f (0.f, -3.f, 0.f), 0.f, Eigen::Vector3f (0.3f, 0.3f, 0.3f)));
  boxes.push_back (OrientedBox3D::fromYaw (Eigen::Vector3f (0.2f, 30.f, 0.f), 0.f, Eigen::Vector3f (0.3f, 0.3f, 0.3f)));
  const CameraModel& cam = scene.image.camera;
  const auto got = proposalImageBoxes (scene.image.points.data (), cam, boxes);
  const auto want = pcl::dss::test::bruteForceImageBoxes (scene.image.points, cam, boxes);
  ASSERT_EQ (got.size (), boxes.size ());
  int with_points = 0;
  for (std::size_t i = 0; i < boxes.size (); ++i) {
    if (want[i][0] >= 0) {
      ++with_points;
      EXPECT_EQ (got[i], want[i]) << "box " << i;
    }
  }
  EXPECT_GE (with_points, static_cast<int> (scene.image.boxes.size ()));
  // behind the camera: the whole image
  EXPECT_EQ (got[boxes.size () - 2], Eigen::Vector4f (0, 0, cam.width, cam.height));
  // far ahead: the projected corners, a small box near the image centre column
  const Eigen::Vector4f far = got.back ();
  EXPECT_LT (far[2] - far[0], cam.width / 4.f);
  EXPECT_GT (far[2], far[0]);
  EXPECT_GE (far[0], 0.f);
  EXPECT_LE (far[2], static_cast<float> (cam.width));
}

TEST (ORNModel, ImageInputResizesAndCentres)
{
  // 4 x 2 image of 2 x 2 blocks of one colour each -> 2 x 1: each output pixel is its block's colour
  std::vector<std::uint8_t> rgb (4 * 2 * 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[3 * (y * 4 + x) + c] = static_cast<std::uint8_t> (x < 2 ? 51 * c : 255 - 51 * c);
  const std::vector<float> out = ornImageInput (rgb.data (), 4, 2, 2, 1);
  ASSERT_EQ (out.size (), 6u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR (out[c * 2 + 0], 51.f * c / 255.f - 0.5f, 1e-6f);
    EXPECT_NEAR (out[c * 2 + 1], (255.f - 51.f * c) / 255.f - 0.5f, 1e-6f);
  }
  // same size: the values themselves, channel-major
  const std::vector<float> same = ornImageInput (rgb.data (), 4, 2, 4, 2);
  EXPECT_NEAR (same[1 * 8 + 1 * 4 + 3], (255.f - 51.f) / 255.f - 0.5f, 1e-6f);
  EXPECT_THROW (ornImageInput (nullptr, 4, 2, 2, 1), InvalidInput);
}

} // namespace
