/*
 * pcl_dss: tests of RPNTrainer (nets/rpn/rpn_trainer.h) on the CPU: the loss falls, resume from a checkpoint is
 * bit-identical to an uninterrupted run, damaged or foreign checkpoints are refused, the JSON log, the model folder.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "test_rpn_utils.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/nets/rpn/rpn_trainer.h>
#include <pcl/dss/nets/weights.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using namespace pcl::dss;
using pcl::dss::test::freshFolder;
using pcl::dss::test::rpnModelSpec;
using pcl::dss::test::smallScenes;
using pcl::dss::test::tinyRPNConfig;

RPNTrainerOptions
tinyOptions (std::uint64_t seed = 5)
{
  RPNTrainerOptions o;
  o.model = tinyRPNConfig ();
  o.seed = seed;
  o.run.threads = 2;
  o.data_threads = 2;
  o.solver.base_lr = 0.01f;
  return o;
}

RPNTrainer
makeTrainer (const RPNTrainerOptions& o, std::size_t scenes = 3)
{
  return RPNTrainer (rpnModelSpec (), std::make_shared<SyntheticRPNSource> (smallScenes (), scenes), o);
}

/** Every parameter's float32 bytes, by name. */
WeightFile
weightsOf (RPNTrainer& t)
{
  return collectWeights (t.net (), DType::Float32);
}

TEST (RPNTrainer, LossFallsOnAFewScenes)
{
  RPNTrainerOptions o = tinyOptions ();
  RPNTrainer t (rpnModelSpec (), std::make_shared<SyntheticRPNSource> (smallScenes (), 2), o);
  std::vector<RPNIterationStats> st;
  t.train (16, [&] (const RPNIterationStats& s) { st.push_back (s); });
  ASSERT_EQ (st.size (), 16u);
  EXPECT_EQ (t.iteration (), 16);
  const auto [first, last] = test::firstAndLastFourLosses (st);
  EXPECT_LT (last, 0.8 * first) << "first 4: " << first / 4 << ", last 4: " << last / 4;
  for (const auto& s : st) {
    EXPECT_GT (s.positives, 0);
    EXPECT_LE (s.positives + s.negatives, 2 * 256);
    EXPECT_GE (s.negatives, s.positives); // 1:1 at most, padded with negatives
    EXPECT_GT (s.removed_share, 0.0);
    EXPECT_NEAR (s.loss, s.cls_loss[0] + s.cls_loss[1] + s.reg_loss[0] + s.reg_loss[1], 1e-4f);
    EXPECT_FLOAT_EQ (s.lr, 0.01f);
    EXPECT_GE (s.time_s, s.step_s);
    EXPECT_GE (s.step_s, s.data_wait_s);
  }
}

TEST (RPNTrainer, ResumeIsBitIdentical)
{
  const std::string dir = freshFolder ("resume");
  RPNTrainerOptions o = tinyOptions ();
  o.solver.step_size = 3; // the learning-rate step falls inside the second half
  RPNTrainer straight = makeTrainer (o);
  straight.train (6);

  RPNTrainerOptions oa = o;
  oa.log_path = dir + "/log.jsonl";
  RPNTrainer first = makeTrainer (oa);
  first.train (3);
  first.saveCheckpoint (dir + "/ckpt.safetensors", {{"commands", {"first chunk"}}});
  first.train (5); // the interrupted run went further; its log lines after the checkpoint must go
  RPNTrainer resumed = makeTrainer (oa);
  const nlohmann::json extra = resumed.loadCheckpoint (dir + "/ckpt.safetensors");
  EXPECT_EQ (extra.at ("commands"), nlohmann::json::array ({"first chunk"}));
  EXPECT_EQ (resumed.iteration (), 3);
  resumed.train (6);

  const WeightFile a = weightsOf (straight), b = weightsOf (resumed);
  ASSERT_EQ (a.tensors.size (), b.tensors.size ());
  for (std::size_t i = 0; i < a.tensors.size (); ++i) {
    EXPECT_EQ (a.tensors[i].name, b.tensors[i].name);
    EXPECT_TRUE (a.tensors[i].bytes == b.tensors[i].bytes) << a.tensors[i].name << " differs";
  }
  for (const auto& kv : straight.net ().params ())
    EXPECT_TRUE (straight.solver ().velocity (kv.first).toVector ()
                 == resumed.solver ().velocity (kv.first).toVector ())
        << "momentum of " << kv.first;

  EXPECT_EQ (test::logIterations (oa.log_path), (std::vector<std::int64_t>{1, 2, 3, 4, 5, 6}));
}

TEST (RPNTrainer, RefusesDamagedAndForeignCheckpoints)
{
  const std::string dir = freshFolder ("badckpt");
  RPNTrainer t = makeTrainer (tinyOptions ());
  t.train (1);
  const std::string ck = dir + "/ckpt.safetensors";
  t.saveCheckpoint (ck);

  // one flipped byte in the tensor data
  std::string bytes = readFileToString (ck);
  bytes[bytes.size () - 5] = static_cast<char> (bytes[bytes.size () - 5] ^ 0x40);
  atomicWriteString (dir + "/flipped.safetensors", bytes);
  RPNTrainer u = makeTrainer (tinyOptions ());
  try {
    u.loadCheckpoint (dir + "/flipped.safetensors");
    ADD_FAILURE () << "a damaged checkpoint was accepted";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find ("checksum mismatch"), std::string::npos) << e.what ();
  }
  EXPECT_EQ (u.iteration (), 0);

  // truncated
  atomicWriteString (dir + "/cut.safetensors", bytes.substr (0, bytes.size () / 2));
  EXPECT_THROW (u.loadCheckpoint (dir + "/cut.safetensors"), IOError);

  // another seed: resuming would not continue the same run
  RPNTrainer other = makeTrainer (tinyOptions (99));
  try {
    other.loadCheckpoint (ck);
    ADD_FAILURE () << "a checkpoint of another seed was accepted";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find ("another seed"), std::string::npos) << e.what ();
  }
  // another source
  RPNTrainer fewer = makeTrainer (tinyOptions (), 7);
  EXPECT_THROW (fewer.loadCheckpoint (ck), IOError);
  // a missing file
  EXPECT_THROW (u.loadCheckpoint (dir + "/none.safetensors"), IOError);
}

TEST (RPNTrainer, WritesALoadableModelFolder)
{
  const std::string dir = freshFolder ("model");
  RPNTrainer t = makeTrainer (tinyOptions ());
  t.train (2);
  t.saveModel (dir + "/m", {{"command", "dss_train rpn ..."}});
  auto rpn = RegionProposalNetwork::load (dir + "/m");
  EXPECT_EQ (rpn->config ().training.at ("iterations"), 2);
  EXPECT_EQ (rpn->config ().training.at ("command"), "dss_train rpn ...");
  // the saved weights are the trained ones
  const WeightFile a = collectWeights (t.net ()), b = collectWeights (rpn->net ());
  ASSERT_EQ (a.tensors.size (), b.tensors.size ());
  for (std::size_t i = 0; i < a.tensors.size (); ++i)
    EXPECT_TRUE (a.tensors[i].bytes == b.tensors[i].bytes) << a.tensors[i].name;
  const RPNTrainingImage im = pcl::dss::test::sceneImage (0);
  const RPNResult r = rpn->compute (im.points.data (), im.camera, im.room_yaw);
  EXPECT_FALSE (r.boxes.empty ());
}

TEST (RPNTrainer, SplitCheckpointResumesExactly)
{
  const std::string dir = freshFolder ("split");
  RPNTrainerOptions o = tinyOptions ();
  o.checkpoint_part_bytes = 400000; // the tiny net's 1 MB of weights and momentum (largest tensor 360 kB)
  RPNTrainer straight = makeTrainer (o);
  straight.train (4);
  RPNTrainer first = makeTrainer (o);
  first.train (2);
  const std::string ck = dir + "/ckpt.safetensors";
  first.saveCheckpoint (ck);
  ASSERT_TRUE (std::filesystem::exists (ck + ".part1"));
  ASSERT_TRUE (std::filesystem::exists (ck + ".part2"));
  for (const auto& e : std::filesystem::directory_iterator (dir))
    if (e.path ().string ().rfind (ck, 0) == 0)
      EXPECT_LE (std::filesystem::file_size (e.path ()), 400000u + 8192u) << e.path (); // data + header
  RPNTrainer resumed = makeTrainer (o);
  resumed.loadCheckpoint (ck);
  resumed.train (4);
  const WeightFile a = weightsOf (straight), b = weightsOf (resumed);
  ASSERT_EQ (a.tensors.size (), b.tensors.size ());
  for (std::size_t i = 0; i < a.tensors.size (); ++i)
    EXPECT_TRUE (a.tensors[i].bytes == b.tensors[i].bytes) << a.tensors[i].name;
  // a missing part is named; a part of another save fails the checksum
  first.train (3);
  first.saveCheckpoint (dir + "/other.safetensors");
  std::filesystem::copy_file (dir + "/other.safetensors.part1", ck + ".part1",
                              std::filesystem::copy_options::overwrite_existing);
  RPNTrainer u = makeTrainer (o);
  try {
    u.loadCheckpoint (ck);
    ADD_FAILURE () << "a checkpoint with a foreign part was accepted";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find ("checksum mismatch"), std::string::npos) << e.what ();
  }
  std::filesystem::remove (ck + ".part2");
  try {
    u.loadCheckpoint (ck);
    ADD_FAILURE () << "a checkpoint with a missing part was accepted";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find (".part2"), std::string::npos) << e.what ();
  }
  EXPECT_EQ (u.iteration (), 0);
}

TEST (RPNTrainer, StopsWhenAsked)
{
  RPNTrainer t = makeTrainer (tinyOptions ());
  t.train (10, [&] (const RPNIterationStats& s) {
    if (s.iteration == 2)
      t.requestStop ();
  });
  EXPECT_EQ (t.iteration (), 2);
  t.train (3); // a new call runs again
  EXPECT_EQ (t.iteration (), 3);
}

TEST (RPNTrainer, BadOptions)
{
  RPNTrainerOptions o = tinyOptions ();
  o.images_per_batch = 0;
  EXPECT_THROW (makeTrainer (o), InvalidInput);
  EXPECT_THROW (RPNTrainer (rpnModelSpec (), nullptr, tinyOptions ()), InvalidInput);
  EXPECT_THROW (makeTrainer (tinyOptions (), 0), InvalidInput);
}

} // namespace
