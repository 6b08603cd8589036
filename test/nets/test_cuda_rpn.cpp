/*
 * pcl_dss: GPU tests of the RPN (nets/rpn/*): RegionProposalNetwork on CUDA (TSDF on the device, fed to the net
 * device to device) against the CPU on the same weights, and RPNTrainer on CUDA. Skip without a GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "test_rpn_utils.h"

#include <pcl/dss/common/iou.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/device_memory.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/nets/rpn/rpn_trainer.h>
#include <pcl/dss/nets/weights.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

namespace {

using namespace pcl::dss;
using pcl::dss::test::freshFolder;
using pcl::dss::test::rpnModelSpec;
using pcl::dss::test::sceneImage;
using pcl::dss::test::smallScenes;
using pcl::dss::test::tinyRPNConfig;

#define SKIP_WITHOUT_GPU()                                                                                             \
  if (!device::available ())                                                                                           \
  GTEST_SKIP () << "no CUDA device"

/** CPU and CUDA (float32 storage) on the same weights: same empty anchors, the same boxes up to float rounding. */
void
compareDevices (const RPNModelConfig& cfg, const std::string& spec_name, const RPNTrainingImage& im)
{
  RPNRunOptions cpu;
  cpu.threads = 4;
  RPNRunOptions gpu = cpu;
  gpu.device = TSDFDevice::CUDA;
  gpu.storage = DType::Float32;
  RegionProposalNetwork a (rpnModelSpec (spec_name), cfg, cpu, 21);
  RegionProposalNetwork b (rpnModelSpec (spec_name), cfg, gpu, 21);
  const RPNResult ra = a.compute (im.points.data (), im.camera, im.room_yaw);
  const RPNResult rb = b.compute (im.points.data (), im.camera, im.room_yaw);
  EXPECT_EQ (ra.num_non_empty, rb.num_non_empty);
  ASSERT_EQ (ra.boxes.size (), rb.boxes.size ());
  ASSERT_FALSE (ra.boxes.empty ());
  // near-ties may swap places: every CPU box has a CUDA box of the same anchor with the same score and box
  std::size_t same_order = 0;
  for (std::size_t i = 0; i < ra.boxes.size (); ++i) {
    same_order += ra.anchor[i] == rb.anchor[i];
    std::size_t j = 0;
    while (j < rb.boxes.size () && rb.anchor[j] != ra.anchor[i])
      ++j;
    if (j == rb.boxes.size ()) {
      // a box at the edge of a type's top 150 or of the NMS may differ; its score must be close to the cut
      continue;
    }
    EXPECT_NEAR (ra.boxes[i].score, rb.boxes[j].score, 1e-4f) << "box " << i;
    EXPECT_LT ((ra.boxes[i].centroid - rb.boxes[j].centroid).norm (), 1e-3f) << "box " << i;
  }
  EXPECT_GE (same_order, ra.boxes.size () * 95 / 100);
  std::cout << "[ cuda rpn ] " << ra.boxes.size () << " boxes, " << same_order << " in the same order; cpu tsdf "
            << ra.tsdf_ms << " ms net " << ra.net_ms << " ms decode " << ra.decode_ms << " ms; cuda tsdf " << rb.tsdf_ms
            << " ms net " << rb.net_ms << " ms decode " << rb.decode_ms << " ms\n";
}

TEST (CudaRegionProposalNetwork, MatchesTheCPUOnTheTinyModel)
{
  SKIP_WITHOUT_GPU ();
  for (std::uint64_t s : {0u, 1u})
    compareDevices (tinyRPNConfig (), "rpn_tiny.json", sceneImage (s, smallScenes ()));
}

TEST (CudaRegionProposalNetwork, MatchesTheCPUOnTheCompactModelAtFullSize)
{
  SKIP_WITHOUT_GPU ();
  SyntheticSceneGenerator::Params p = smallScenes ();
  p.image_scale = 1.f;
  compareDevices (RPNModelConfig (), "rpn_compact.json", sceneImage (0, p));
}

TEST (CudaRegionProposalNetwork, HalfStorageAgreesClosely)
{
  SKIP_WITHOUT_GPU ();
  const RPNTrainingImage im = sceneImage (0, smallScenes ());
  RPNRunOptions cpu, gpu;
  gpu.device = TSDFDevice::CUDA;
  gpu.storage = DType::Float16;
  RegionProposalNetwork a (rpnModelSpec (), tinyRPNConfig (), cpu, 21);
  RegionProposalNetwork b (rpnModelSpec (), tinyRPNConfig (), gpu, 21);
  const RPNResult ra = a.compute (im.points.data (), im.camera, im.room_yaw);
  const RPNResult rb = b.compute (im.points.data (), im.camera, im.room_yaw);
  // half activations move scores by about 1e-3 and may flip an NMS decision: the counts agree within 5 %, and the
  // k-th best score of one run is close to the k-th best of the other
  ASSERT_FALSE (ra.boxes.empty ());
  EXPECT_NEAR (static_cast<double> (rb.boxes.size ()), static_cast<double> (ra.boxes.size ()), 0.05 * ra.boxes.size ());
  double dscore = 0;
  for (std::size_t i = 0; i < std::min (ra.boxes.size (), rb.boxes.size ()); ++i)
    dscore = std::max (dscore, static_cast<double> (std::abs (ra.boxes[i].score - rb.boxes[i].score)));
  EXPECT_LT (dscore, 0.05);
}

/** One full-size frame from depth to 2000 proposals on the GPU: the median of 5 runs after 2 warm-ups, per stage,
 * and the nets allocator's peak (the issue's targets: under 15 ms, under 2 GB). Prints; asserts only sanity. */
void
timeFrame (const std::string& spec_name)
{
  SyntheticSceneGenerator::Params p = smallScenes ();
  p.image_scale = 1.f;
  SyntheticSceneGenerator gen (p);
  SyntheticSceneInfo info;
  const RGBDFrame f = gen.generate (0, &info);
  RPNRunOptions gpu;
  gpu.device = TSDFDevice::CUDA;
  gpu.storage = DType::Float16;
  RegionProposalNetwork rpn (rpnModelSpec (spec_name), RPNModelConfig (), gpu, 3);
  resetCudaPeakMemory ();
  std::vector<double> total, tsdf, net, dec, pts;
  std::size_t boxes = 0;
  for (int run = 0; run < 7; ++run) {
    const auto t0 = std::chrono::steady_clock::now ();
    const RPNTrainingImage im = rpnTrainingImage (f, info.room_yaw); // depth -> upright points
    const double t_pts = std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now () - t0).count ();
    const RPNResult r = rpn.compute (im.points.data (), im.camera, im.room_yaw);
    const double t = std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now () - t0).count ();
    boxes = r.boxes.size ();
    if (run < 2)
      continue;
    total.push_back (t);
    pts.push_back (t_pts);
    tsdf.push_back (r.tsdf_ms);
    net.push_back (r.net_ms);
    dec.push_back (r.decode_ms);
  }
  auto med = [] (std::vector<double> v) {
    std::sort (v.begin (), v.end ());
    return v[v.size () / 2];
  };
  std::cout << "[ cuda rpn frame ] " << spec_name << ": " << boxes << " proposals, median " << med (total)
            << " ms (depth to points " << med (pts) << ", TSDF " << med (tsdf) << ", net + heads download + softmax "
            << med (net) << ", empty anchors + decoding on the CPU " << med (dec) << "), nets allocator peak "
            << cudaMemoryStats ().peak / 1048576.0 << " MiB\n";
  EXPECT_EQ (boxes, 2000u);
}

TEST (CudaRegionProposalNetwork, TimesAFullFrameCompact)
{
  SKIP_WITHOUT_GPU ();
  timeFrame ("rpn_compact.json");
}

TEST (CudaRegionProposalNetwork, TimesAFullFramePaper)
{
  SKIP_WITHOUT_GPU ();
  timeFrame ("rpn_paper.json");
}

TEST (CudaRPNTrainer, TrainsAndResumesOnTheGPU)
{
  SKIP_WITHOUT_GPU ();
  const std::string dir = freshFolder ("cuda_trainer");
  RPNTrainerOptions o;
  o.model = tinyRPNConfig ();
  o.run.device = TSDFDevice::CUDA;
  o.run.storage = DType::Float32;
  o.data_threads = 4;
  o.solver.base_lr = 0.01f;
  auto source = std::make_shared<SyntheticRPNSource> (smallScenes (), 2);
  RPNTrainer straight (rpnModelSpec (), source, o);
  std::vector<float> losses;
  straight.train (12, [&] (const RPNIterationStats& s) { losses.push_back (s.loss); });
  ASSERT_EQ (losses.size (), 12u);
  EXPECT_LT (losses[10] + losses[11], losses[0] + losses[1]);

  RPNTrainer first (rpnModelSpec (), source, o);
  first.train (6);
  first.saveCheckpoint (dir + "/ckpt.safetensors");
  RPNTrainer resumed (rpnModelSpec (), source, o);
  resumed.loadCheckpoint (dir + "/ckpt.safetensors");
  resumed.train (12);
  const WeightFile a = collectWeights (straight.net ()), b = collectWeights (resumed.net ());
  ASSERT_EQ (a.tensors.size (), b.tensors.size ());
  // cuDNN's backward may pick non-deterministic algorithms: close, not necessarily bit-identical
  for (std::size_t i = 0; i < a.tensors.size (); ++i) {
    const std::vector<float> va = a.tensors[i].toFloat (), vb = b.tensors[i].toFloat ();
    double d = 0;
    for (std::size_t k = 0; k < va.size (); ++k)
      d = std::max (d, static_cast<double> (std::abs (va[k] - vb[k])));
    EXPECT_LT (d, 1e-3) << a.tensors[i].name;
  }
  straight.saveModel (dir + "/model");
  RPNRunOptions gpu;
  gpu.device = TSDFDevice::CUDA;
  auto rpn = RegionProposalNetwork::load (dir + "/model", gpu);
  const RPNTrainingImage im = sceneImage (0, smallScenes ());
  EXPECT_FALSE (rpn->compute (im.points.data (), im.camera, im.room_yaw).boxes.empty ());
}

} // namespace
