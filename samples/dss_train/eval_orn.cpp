/*
 * pcl_dss: dss_train eval-orn -- detections of a trained RPN + ORN on held-out synthetic scenes made in memory (the
 * test split of a seed the models were not trained on), scored against their amodal ground truth: per-class AP and
 * mAP in the paper's 19-class layout and the 10-class layout of VoteNet-style papers, at IoU 0.25 and 0.5 (the
 * toolbox's matching rule, pcl_dss_common's evaluateDetections), with the test-time ablations (no box regression,
 * no size pruning) as switches. PCL- and OpenCV-free, so it runs on the GPU machine next to the trainer.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "eval_orn.h"

#include "held_out.h"
#include "training_run.h"

#include <tool_support.h>

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/class_layout.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/nets/orn/object_recognition_network.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/nets/rpn/rpn_trainer.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace dss_train {

using namespace pcl::dss;
namespace tools = pcl::dss::tools;

namespace {

/** JSON number or null (NaN: a class without ground truth). */
nlohmann::json
numberOrNull (float v)
{
  return std::isfinite (v) ? nlohmann::json (v) : nlohmann::json (nullptr);
}

struct Scene
{
  RPNTrainingImage image;
  std::vector<std::uint8_t> rgb;
};

} // namespace

CLI::App*
addEvalOrnCommand (CLI::App& app, EvalOrnArgs& ev)
{
  CLI::App* c = app.add_subcommand (
      "eval-orn", "detections of a trained RPN + ORN on held-out synthetic scenes: per-class AP and mAP (19 and 10 "
                  "classes) at IoU 0.25 and 0.5 (JSON), with the test-time ablations");
  c->add_option ("--model", ev.model, "ORN model folder (dss_train orn --model-out)")
      ->required ()
      ->check (CLI::ExistingDirectory);
  c->add_option ("--rpn", ev.rpn, "RPN model folder giving the proposals (dss_train rpn --model-out)")
      ->required ()
      ->check (CLI::ExistingDirectory);
  c->add_option ("--output", ev.output, "JSON report to write")->required ();
  c->add_option ("--synthetic", ev.synthetic, "held-out scenes to evaluate")
      ->check (CLI::PositiveNumber)
      ->capture_default_str ();
  c->add_option ("--seed", ev.seed, "seed of the scenes (never one used in training)")->capture_default_str ();
  c->add_option ("--class-mix", ev.class_mix, "class mix of the scenes")
      ->check (CLI::IsMember ({"balanced", "natural"}))
      ->capture_default_str ();
  c->add_option ("--top", ev.top, "RPN proposals a frame")->check (CLI::PositiveNumber)->capture_default_str ();
  c->add_option ("--device", ev.device, "where the TSDF and the nets run")
      ->check (CLI::IsMember ({"cpu", "cuda"}))
      ->capture_default_str ();
  c->add_option ("--storage", ev.storage, "activation storage on CUDA")
      ->check (CLI::IsMember ({"float32", "float16", "bfloat16"}))
      ->capture_default_str ();
  c->add_option ("--threads", ev.threads, "CPU threads making scenes (0: all)")->capture_default_str ();
  c->add_option ("--image-scale", ev.image_scale, "image scale of the scenes (1 = sensor size)")
      ->check (CLI::Range (0.1f, 2.f))
      ->capture_default_str ();
  c->add_flag ("--no-box-regression", ev.no_box_regression, "detections keep their proposals' boxes (ablation)");
  c->add_flag ("--no-size-pruning", ev.no_size_pruning, "no size pruning (ablation)");
  c->add_flag ("--quiet", ev.quiet, "no progress lines");
  return c;
}

int
runEvalOrn (const EvalOrnArgs& a)
{
  RPNRunOptions ro;
  ro.device = deviceTypeOf (a.device);
  ro.storage = storageTypeOf (a.storage);
  auto rpn = RegionProposalNetwork::load (a.rpn, ro);
  RpnProposalOptions po = rpn->config ().proposals;
  po.top_total = a.top;
  rpn->setProposalOptions (po);
  ORNRunOptions oo;
  oo.device = ro.device;
  oo.storage = ro.storage;
  auto orn = ObjectRecognitionNetwork::load (a.model, oo);
  DetectionPostprocessOptions post = orn->postprocessOptions ();
  post.box_regression = !a.no_box_regression;
  post.size_pruning = !a.no_size_pruning;
  orn->setPostprocessOptions (post);

  const HeldOutScenes held_out (a.seed, a.image_scale, a.class_mix, a.synthetic);
  const SyntheticSceneGenerator& gen = held_out.generator;
  const std::vector<std::uint64_t>& scenes = held_out.scenes;

  const int threads = tools::resolveThreads (a.threads);
  const std::size_t chunk = static_cast<std::size_t> (std::max (1, threads));
  BoxesPerImage detections, truth;
  std::vector<double> rpn_ms, tsdf_ms, net_ms, post_ms, num_proposals;
  tools::Progress bar (scenes.size (), "held-out scenes");
  std::vector<Scene> batch;
  for (std::size_t c0 = 0; c0 < scenes.size (); c0 += chunk) {
    const std::size_t n = std::min (chunk, scenes.size () - c0);
    batch.assign (n, Scene ());
    tools::parallelFor (n, threads, [&] (std::size_t i) {
      SyntheticSceneInfo info;
      const RGBDFrame f = gen.generate (scenes[c0 + i], &info);
      batch[i].image = rpnTrainingImage (f, info.room_yaw);
      if (f.colorRegistered ())
        batch[i].rgb = f.rgb;
    });
    for (std::size_t i = 0; i < n; ++i) {
      const RPNTrainingImage& im = batch[i].image;
      const RPNResult r = rpn->compute (im.points.data (), im.camera, im.room_yaw);
      ORNFrame frame;
      frame.upright_xyz = im.points.data ();
      frame.rgb = batch[i].rgb.empty () ? nullptr : batch[i].rgb.data ();
      frame.camera = im.camera;
      const ORNResult d = orn->compute (frame, r.boxes);
      detections.push_back (d.detections.boxes);
      truth.push_back (im.boxes);
      rpn_ms.push_back (r.tsdf_ms + r.net_ms + r.decode_ms);
      tsdf_ms.push_back (d.tsdf_ms);
      net_ms.push_back (d.net_ms);
      post_ms.push_back (d.post_ms);
      num_proposals.push_back (static_cast<double> (r.boxes.size ()));
      bar.update (c0 + i + 1, c0 + i + 1 == scenes.size ());
    }
  }

  nlohmann::json thresholds = nlohmann::json::array ();
  std::vector<std::string> rows;
  std::vector<std::vector<float>> table;
  for (float t : {0.25f, 0.5f}) {
    const std::vector<APResult> ap = evaluateDetections (detections, truth, t);
    std::vector<float> per_label (kNumClasses + 1, std::nanf (""));
    nlohmann::json per_class = nlohmann::json::object ();
    for (int l = 1; l <= kNumClasses; ++l) {
      per_label[static_cast<std::size_t> (l)] = ap[static_cast<std::size_t> (l)].ap;
      per_class[className (l)] = {{"ap", numberOrNull (ap[static_cast<std::size_t> (l)].ap)},
                                  {"num_gt", ap[static_cast<std::size_t> (l)].num_gt},
                                  {"num_det", ap[static_cast<std::size_t> (l)].num_det}};
    }
    nlohmann::json layouts = nlohmann::json::object ();
    for (const ClassLayout& L : classLayouts ())
      layouts[L.name] = numberOrNull (layoutMean (L, per_label));
    thresholds.push_back ({{"iou", t}, {"mAP", layouts}, {"per_class", per_class}});
    rows.push_back ("IoU " + std::string (t == 0.25f ? "0.25" : "0.5"));
    table.push_back (per_label);
  }
  const nlohmann::json report = {{"model", a.model},
                                 {"rpn", a.rpn},
                                 {"device", a.device},
                                 {"storage", a.storage},
                                 {"scenes", held_out.describe ()},
                                 {"proposals_per_frame", {{"top", a.top}, {"median", median (num_proposals)}}},
                                 {"box_regression", !a.no_box_regression},
                                 {"size_pruning", !a.no_size_pruning},
                                 {"image_branch", orn->config ().hasImage ()},
                                 {"median_ms",
                                  {{"rpn", median (rpn_ms)},
                                   {"orn_tsdf", median (tsdf_ms)},
                                   {"orn_net", median (net_ms)},
                                   {"post", median (post_ms)}}},
                                 {"thresholds", thresholds}};
  atomicWriteString (a.output, report.dump (1) + "\n");
  for (const ClassLayout& L : classLayouts ())
    std::cout << L.title << "\n" << formatLayoutTable (L, rows, table) << "\n";
  std::cout << std::flush;
  tools::say ("report " + a.output);
  return 0;
}

} // namespace dss_train
