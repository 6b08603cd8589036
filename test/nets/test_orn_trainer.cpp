/*
 * pcl_dss: tests of ORNTrainer (nets/orn/orn_trainer.h) on the CPU: labels and target normalisation against
 * references, the loss falls, resume is bit-identical, foreign checkpoints are refused, the model folder.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "test_orn_utils.h"

#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/nets/orn/orn_trainer.h>
#include <pcl/dss/nets/weights.h>

#include <gtest/gtest.h>

#include <fstream>

namespace {

using namespace pcl::dss;
using pcl::dss::test::freshFolder;
using pcl::dss::test::rpnModelSpec;
using pcl::dss::test::smallScenes;
using pcl::dss::test::tinyORNConfig;

ORNTrainerOptions
tinyOptions (bool rgbd = false, std::uint64_t seed = 5)
{
  ORNTrainerOptions o;
  o.model = tinyORNConfig (rgbd);
  o.model.normalization = BoxRegressionNormalization::identity ();
  o.seed = seed;
  o.run.threads = 2;
  o.data_threads = 2;
  o.proposals_per_batch = 48;
  o.jitter.per_box = 6;
  o.jitter.random_boxes = 40;
  o.stats_images = 3;
  return o;
}

std::unique_ptr<ORNTrainer>
makeTrainer (const ORNTrainerOptions& o, std::size_t scenes = 3)
{
  return std::make_unique<ORNTrainer> (rpnModelSpec (o.model.hasImage () ? "orn_tiny_rgbd.json" : "orn_tiny.json"),
                                       std::make_shared<SyntheticORNSource> (smallScenes (), scenes), o);
}

TEST (ORNTrainer, LabelsByBestIoU)
{
  const auto scene = pcl::dss::test::ornScene (0, 6);
  OrientedBox3DVector truth = scene.image.boxes;
  truth.push_back (truth[0]);
  truth.back ().label = 0; // "other" never makes a positive
  const ORNLabels l = ornLabelProposals (scene.proposals, truth, 0.25f);
  int positives = 0;
  for (std::size_t i = 0; i < scene.proposals.size (); ++i) {
    float best = 0.f;
    int label = 0;
    for (const OrientedBox3D& g : truth)
      if (g.label > 0 && iou3d (scene.proposals[i], g) > best) {
        best = static_cast<float> (iou3d (scene.proposals[i], g));
        label = best >= 0.25f ? g.label : 0;
      }
    EXPECT_EQ (l.label[i], label) << i;
    EXPECT_NEAR (l.iou[i], best, 1e-6f) << i;
    if (label > 0) {
      EXPECT_EQ (truth[static_cast<std::size_t> (l.gt[i])].label, label);
    }
    positives += label > 0;
  }
  EXPECT_GE (positives, static_cast<int> (scene.image.boxes.size ()) / 2); // the jittered boxes mostly overlap
}

TEST (ORNTrainer, TargetNormalisationPerClass)
{
  std::vector<std::pair<int, Eigen::Matrix<float, 6, 1>>> t;
  Eigen::Matrix<float, 6, 1> a, b;
  a << 1, 2, 3, 0, 0, 0;
  b << 3, 2, 1, 1, 1, 1;
  for (int i = 0; i < 10; ++i) {
    t.emplace_back (5, a);
    t.emplace_back (5, b);
  }
  t.emplace_back (7, a); // too few: the statistics of all classes
  const BoxRegressionNormalization n = ornTargetNormalization (t, 10);
  EXPECT_NO_THROW (n.check ("test"));
  EXPECT_FLOAT_EQ (n.mean[6 * 5 + 0], 2.f);
  EXPECT_FLOAT_EQ (n.stddev[6 * 5 + 0], 1.f);
  EXPECT_FLOAT_EQ (n.stddev[6 * 5 + 1], 1e-3f); // constant: the floor
  EXPECT_NEAR (n.mean[6 * 7 + 0], (11.f * 1 + 10.f * 3) / 21.f, 1e-5f);
  EXPECT_FLOAT_EQ (n.mean[6 * 1 + 0], n.mean[6 * 7 + 0]);
  EXPECT_EQ (ornTargetNormalization ({}, 10).mean, BoxRegressionNormalization::identity ().mean);
}

TEST (ORNTrainer, FallbackProposalsCoverTheTruth)
{
  const auto scene = pcl::dss::test::ornScene (1, 0);
  ORNJitterOptions o;
  const OrientedBox3DVector p = ornJitteredProposals (scene.image.boxes, scene.image.room_yaw, o, 3);
  ASSERT_EQ (p.size (), scene.image.boxes.size () * o.per_box + o.random_boxes);
  for (const OrientedBox3D& b : p)
    EXPECT_TRUE (b.isValid () && b.isGravityAligned ());
  const ORNLabels l = ornLabelProposals (p, scene.image.boxes);
  for (std::size_t g = 0; g < scene.image.boxes.size (); ++g) {
    if (scene.image.boxes[g].label == 0)
      continue;
    int near = 0;
    for (std::size_t i = 0; i < p.size (); ++i)
      near += l.gt[i] == static_cast<int> (g);
    EXPECT_GT (near, 0) << "ground truth " << g << " has no positive proposal";
  }
  EXPECT_EQ (ornJitteredProposals (scene.image.boxes, scene.image.room_yaw, o, 3)[5].centroid, p[5].centroid);
}

TEST (ORNTrainer, LossFallsOnAFewScenes)
{
  for (bool rgbd : {false, true}) {
    ORNTrainerOptions o = tinyOptions (rgbd);
    auto t = makeTrainer (o, 2);
    std::vector<ORNIterationStats> st;
    t->train (24, [&] (const ORNIterationStats& s) { st.push_back (s); });
    ASSERT_EQ (st.size (), 24u);
    const auto [first, last] = test::firstAndLastFourLosses (st);
    EXPECT_LT (last, 0.8 * first) << (rgbd ? "rgbd" : "depth") << ": first 4 " << first / 4 << ", last 4 " << last / 4;
    for (const auto& s : st) {
      EXPECT_EQ (s.positives + s.negatives, 48);
      EXPECT_GT (s.positives, 0);
      EXPECT_LE (s.positives, 12); // 1 : 3
      EXPECT_NEAR (s.loss, s.cls_loss + s.reg_loss, 1e-4f);
      EXPECT_FLOAT_EQ (s.lr, 0.01f);
    }
    // the statistics: a normalisation from the targets, size ranges from the boxes
    const ORNModelConfig& c = t->modelConfig ();
    EXPECT_NE (c.normalization.stddev, BoxRegressionNormalization::identity ().stddev);
    int with_range = 0;
    for (int l = 1; l <= kNumClasses; ++l)
      with_range += c.sizes.range (l).count > 0;
    EXPECT_GT (with_range, 0);
  }
}

TEST (ORNTrainer, ResumeIsBitIdentical)
{
  const std::string dir = freshFolder ("orn_resume");
  ORNTrainerOptions o = tinyOptions ();
  o.solver.step_size = 3;
  auto straight = makeTrainer (o);
  straight->train (6);

  ORNTrainerOptions oa = o;
  oa.log_path = dir + "/log.jsonl";
  auto first = makeTrainer (oa);
  first->train (3);
  first->saveCheckpoint (dir + "/ckpt.safetensors", {{"commands", {"first chunk"}}});
  first->train (5);
  auto resumed = makeTrainer (oa);
  const nlohmann::json extra = resumed->loadCheckpoint (dir + "/ckpt.safetensors");
  EXPECT_EQ (extra.at ("commands"), nlohmann::json::array ({"first chunk"}));
  EXPECT_EQ (resumed->iteration (), 3);
  resumed->train (6);
  EXPECT_EQ (resumed->modelConfig ().toJson (), straight->modelConfig ().toJson ());
  const WeightFile a = collectWeights (straight->net ()), b = collectWeights (resumed->net ());
  ASSERT_EQ (a.tensors.size (), b.tensors.size ());
  for (std::size_t i = 0; i < a.tensors.size (); ++i)
    EXPECT_TRUE (a.tensors[i].bytes == b.tensors[i].bytes) << a.tensors[i].name << " differs";
  EXPECT_EQ (test::logIterations (oa.log_path), (std::vector<std::int64_t>{1, 2, 3, 4, 5, 6}));
}

TEST (ORNTrainer, RefusesForeignCheckpoints)
{
  const std::string dir = freshFolder ("orn_foreign");
  auto t = makeTrainer (tinyOptions ());
  t->train (1);
  t->saveCheckpoint (dir + "/ckpt.safetensors");
  auto other = makeTrainer (tinyOptions (false, 6)); // another seed
  try {
    other->loadCheckpoint (dir + "/ckpt.safetensors");
    ADD_FAILURE () << "a checkpoint of another seed was accepted";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find ("seed"), std::string::npos) << e.what ();
  }
  EXPECT_EQ (other->iteration (), 0);
}

TEST (ORNTrainer, WritesALoadableModelFolder)
{
  const std::string dir = freshFolder ("orn_model_out");
  auto t = makeTrainer (tinyOptions (true));
  t->train (2);
  t->saveModel (dir + "/orn", {{"commands", {"test"}}});
  ORNRunOptions ro;
  ro.threads = 2;
  auto orn = ObjectRecognitionNetwork::load (dir + "/orn", ro);
  EXPECT_EQ (orn->config ().training.at ("iterations"), 2);
  EXPECT_EQ (orn->config ().normalization.mean, t->modelConfig ().normalization.mean);
  EXPECT_TRUE (orn->config ().hasImage ());
  const auto scene = pcl::dss::test::ornScene (0);
  const ORNResult r = orn->compute (scene.frame (), scene.proposals);
  EXPECT_EQ (r.scores.size (), scene.proposals.size () * kNumOrnClasses);
  // the trained weights are the model's
  const WeightFile a = collectWeights (t->net ()), b = collectWeights (orn->net ());
  ASSERT_EQ (a.tensors.size (), b.tensors.size ());
  for (std::size_t i = 0; i < a.tensors.size (); ++i)
    EXPECT_TRUE (a.tensors[i].bytes == b.tensors[i].bytes) << a.tensors[i].name;
}

TEST (ORNTrainer, BadOptions)
{
  ORNTrainerOptions o = tinyOptions ();
  o.proposals_per_batch = 47; // not a multiple of 2 images
  EXPECT_THROW (makeTrainer (o), InvalidInput);
  o = tinyOptions ();
  o.positive_fraction = 1.5f;
  EXPECT_THROW (makeTrainer (o), InvalidInput);
  o = tinyOptions ();
  EXPECT_THROW (ORNTrainer (rpnModelSpec ("orn_tiny.json"), nullptr, o), InvalidInput);
}

} // namespace
