/*
 * pcl_dss: GPU tests of the ORN (nets/orn): ObjectRecognitionNetwork on CUDA (all proposals' grids in one TSDF
 * call on the device, fed to the net device to device in batches) against the CPU on the same weights. Skip
 * without a GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda_test_utils.h"
#include "test_orn_utils.h"

#include <pcl/dss/nets/device_memory.h>
#include <pcl/dss/nets/orn/object_recognition_network.h>
#include <pcl/dss/nets/orn/orn_trainer.h>
#include <pcl/dss/nets/weights.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>

namespace {

using namespace pcl::dss;
using pcl::dss::test::ornScene;
using pcl::dss::test::relError;
using pcl::dss::test::rpnModelSpec;
using pcl::dss::test::tinyORNConfig;

#define SKIP_WITHOUT_GPU()                                                                                             \
  if (!device::available ())                                                                                           \
  GTEST_SKIP () << "no CUDA device"

ORNRunOptions
options (TSDFDevice device, int max_batch, DType storage = DType::Float32)
{
  ORNRunOptions o;
  o.device = device;
  o.storage = storage;
  o.threads = 4;
  o.max_batch = max_batch;
  return o;
}

/** CPU and CUDA on the same weights (float32 storage): the same scores, offsets and detections. */
void
compareDevices (const char* spec, bool rgbd, int cuda_batch)
{
  const auto scene = ornScene (0, 12);
  ORNModelConfig cfg = tinyORNConfig (rgbd);
  cfg.sizes = ClassSizeStats::fromBoxes (scene.image.boxes);
  ObjectRecognitionNetwork cpu (rpnModelSpec (spec), cfg, options (TSDFDevice::CPU, 500), 31);
  ObjectRecognitionNetwork gpu (rpnModelSpec (spec), cfg, options (TSDFDevice::CUDA, cuda_batch), 31);
  loadWeights (gpu.net (), collectWeights (cpu.net ()), "cpu net");
  const ORNResult a = cpu.compute (scene.frame (), scene.proposals);
  const ORNResult b = gpu.compute (scene.frame (), scene.proposals);
  EXPECT_LT (relError (b.scores, a.scores), 1e-4);
  EXPECT_LT (relError (b.offsets, a.offsets), 1e-4);
  ASSERT_EQ (a.detections.boxes.size (), b.detections.boxes.size ());
  for (std::size_t i = 0; i < a.detections.boxes.size (); ++i) {
    EXPECT_EQ (a.detections.boxes[i].label, b.detections.boxes[i].label) << i;
    EXPECT_NEAR (a.detections.boxes[i].score, b.detections.boxes[i].score, 1e-4f) << i;
  }
}

TEST (CudaObjectRecognitionNetwork, MatchesTheCPUDepthOnly)
{
  SKIP_WITHOUT_GPU ();
  compareDevices ("orn_tiny.json", false, 500);
  compareDevices ("orn_tiny.json", false, 4); // several batches from one device TSDF result
}

TEST (CudaObjectRecognitionNetwork, MatchesTheCPUWithTheImageBranch)
{
  SKIP_WITHOUT_GPU ();
  compareDevices ("orn_tiny_rgbd.json", true, 500);
  compareDevices ("orn_tiny_rgbd.json", true, 5);
}

TEST (CudaObjectRecognitionNetwork, HalfStorageIsClose)
{
  SKIP_WITHOUT_GPU ();
  const auto scene = ornScene (1, 10);
  ObjectRecognitionNetwork f32 (rpnModelSpec ("orn_tiny.json"), tinyORNConfig (false), options (TSDFDevice::CUDA, 500),
                                32);
  ObjectRecognitionNetwork f16 (rpnModelSpec ("orn_tiny.json"), tinyORNConfig (false),
                                options (TSDFDevice::CUDA, 3, DType::Float16), 32);
  const ORNResult a = f32.compute (scene.frame (), scene.proposals);
  const ORNResult b = f16.compute (scene.frame (), scene.proposals);
  EXPECT_LT (relError (b.scores, a.scores), 2e-2);
}

/** ORNTrainer on CUDA (each image's grids computed on the device and copied into the net's input): the loss falls,
 * depth-only and RGB-D, as on the CPU (test_orn_trainer.cpp). */
TEST (CudaORNTrainer, LossFallsOnAFewScenes)
{
  SKIP_WITHOUT_GPU ();
  for (bool rgbd : {false, true}) {
    ORNTrainerOptions o;
    o.model = tinyORNConfig (rgbd);
    o.model.normalization = BoxRegressionNormalization::identity ();
    o.seed = 5;
    o.run = options (TSDFDevice::CUDA, 500);
    o.data_threads = 2;
    o.proposals_per_batch = 48;
    o.jitter.per_box = 6;
    o.jitter.random_boxes = 40;
    o.stats_images = 3;
    ORNTrainer t (rpnModelSpec (rgbd ? "orn_tiny_rgbd.json" : "orn_tiny.json"),
                  std::make_shared<SyntheticORNSource> (pcl::dss::test::smallScenes (), 2), o);
    std::vector<float> loss;
    t.train (24, [&] (const ORNIterationStats& s) { loss.push_back (s.loss); });
    ASSERT_EQ (loss.size (), 24u);
    float first = 0, last = 0;
    for (int i = 0; i < 4; ++i) {
      first += loss[static_cast<std::size_t> (i)];
      last += loss[loss.size () - 1 - static_cast<std::size_t> (i)];
    }
    for (float l : loss)
      EXPECT_TRUE (std::isfinite (l));
    EXPECT_LT (last, 0.8f * first) << (rgbd ? "rgbd" : "depth") << ": first 4 " << first / 4 << ", last 4 " << last / 4;
  }
}

/** The compact specs on 2000 proposals of a full-size frame: timings of the stages (printed, not asserted). */
TEST (CudaObjectRecognitionNetwork, CompactSpecsOn2000Proposals)
{
  SKIP_WITHOUT_GPU ();
  SyntheticSceneGenerator::Params p = pcl::dss::test::smallScenes ();
  p.image_scale = 1.f;
  SyntheticSceneGenerator gen (p);
  SyntheticSceneInfo info;
  const RGBDFrame f = gen.generate (0, &info);
  const RPNTrainingImage im = rpnTrainingImage (f, info.room_yaw);
  OrientedBox3DVector proposals;
  for (int k = 0; proposals.size () < 2000; ++k)
    for (const OrientedBox3D& g : im.boxes) {
      OrientedBox3D b = g;
      b.centroid += Eigen::Vector3f (0.02f * (k % 7 - 3), 0.02f * (k % 5 - 2), 0.01f * (k % 3 - 1));
      b.label = 0;
      proposals.push_back (b);
    }
  proposals.resize (2000);
  ORNFrame frame;
  frame.upright_xyz = im.points.data ();
  frame.rgb = f.rgb.data ();
  frame.camera = im.camera;
  for (bool rgbd : {false, true}) {
    ORNModelConfig cfg;
    if (rgbd) {
      cfg.image_width = 320;
      cfg.image_height = 240;
    }
    ObjectRecognitionNetwork orn (rpnModelSpec (rgbd ? "orn_compact_rgbd.json" : "orn_compact.json"), cfg,
                                  options (TSDFDevice::CUDA, 500, DType::Float16), 33);
    orn.compute (frame, proposals); // warm-up: plans, workspaces
    const auto t0 = std::chrono::steady_clock::now ();
    const ORNResult r = orn.compute (frame, proposals);
    const double ms = std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now () - t0).count ();
    EXPECT_EQ (r.scores.size (), 2000u * kNumOrnClasses);
    std::cout << "[ cuda orn ] " << (rgbd ? "orn_compact_rgbd" : "orn_compact") << " 2000 proposals: " << ms
              << " ms (tsdf " << r.tsdf_ms << ", net " << r.net_ms << ", post " << r.post_ms << "); "
              << orn.net ().memory ().toString () << "\n";
  }
}

} // namespace
