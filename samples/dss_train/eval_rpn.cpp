/*
 * pcl_dss: dss_train eval-rpn -- proposals of a trained RPN on held-out synthetic scenes made in memory (the test
 * split of a seed the model was not trained on), scored against their amodal ground truth: recall at IoU 0.25 and
 * 0.5, ABO, per class, the recall-vs-IoU curve, for each proposal budget; the empty-anchor share and the stage times.
 * PCL- and OpenCV-free, so it runs on the GPU machine next to the trainer.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "eval_rpn.h"

#include "held_out.h"
#include "training_run.h"

#include <tool_support.h>

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/nets/rpn/rpn_trainer.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace dss_train {

using namespace pcl::dss;
namespace tools = pcl::dss::tools;

namespace {

/** The first \a k boxes of every image. */
BoxesPerImage
prefix (const BoxesPerImage& all, int k)
{
  BoxesPerImage out (all.size ());
  for (std::size_t i = 0; i < all.size (); ++i)
    out[i].assign (all[i].begin (), all[i].begin () + std::min<std::size_t> (all[i].size (), k));
  return out;
}

nlohmann::json
statsJSON (const BoxesPerImage& proposals, const BoxesPerImage& truth, int top)
{
  const ProposalStats s25 = evaluateProposals (proposals, truth, 0.25f, top);
  const ProposalStats s50 = evaluateProposals (proposals, truth, 0.5f, top);
  nlohmann::json per_class = nlohmann::json::object ();
  for (int l = 1; l <= kNumClasses; ++l) {
    if (s25.class_num_gt[l] == 0)
      continue;
    per_class[className (l)] = {{"num_gt", s25.class_num_gt[l]},
                                {"recall_25", s25.class_recall[l]},
                                {"recall_50", s50.class_recall[l]},
                                {"abo", s25.class_abo[l]}};
  }
  std::vector<float> thresholds;
  for (int t = 5; t <= 95; t += 5)
    thresholds.push_back (t / 100.f);
  return {{"top", top},
          {"num_gt", s25.num_gt},
          {"mean_proposals", s25.mean_proposals},
          {"recall_25", s25.recall},
          {"recall_50", s50.recall},
          {"abo", s25.abo},
          {"per_class", per_class},
          {"recall_curve", {{"iou", thresholds}, {"recall", recallCurve (s25.best_iou, thresholds)}}}};
}

} // namespace

int
runEvalRpn (const EvalRpnArgs& a)
{
  static const char* where = "dss_train eval-rpn";
  if (a.tops.empty ())
    DSS_THROW (InvalidInput, where, "--top needs at least one proposal budget");
  for (int t : a.tops)
    if (t < 1)
      DSS_THROW (InvalidInput, where, "--top " + std::to_string (t) + ": budgets must be positive");
  const int decoded = *std::max_element (a.tops.begin (), a.tops.end ());

  RPNRunOptions ro;
  ro.device = deviceTypeOf (a.device);
  ro.storage = storageTypeOf (a.storage);
  auto rpn = RegionProposalNetwork::load (a.model, ro);
  RpnProposalOptions po = rpn->config ().proposals;
  po.top_total = decoded;
  rpn->setProposalOptions (po);
  if (a.keep_empty)
    rpn->setEmptyAnchorRemoval (false);

  const HeldOutScenes held_out (a.seed, a.image_scale, a.class_mix, a.synthetic);
  const SyntheticSceneGenerator& gen = held_out.generator;
  const std::vector<std::uint64_t>& scenes = held_out.scenes;

  // scenes are made on CPU threads a chunk ahead; the net runs on this thread
  const int threads = tools::resolveThreads (a.threads);
  const std::size_t chunk = static_cast<std::size_t> (std::max (1, threads));
  BoxesPerImage proposals, truth;
  std::vector<double> tsdf_ms, net_ms, decode_ms, removed;
  tools::Progress bar (scenes.size (), "held-out scenes");
  std::vector<RPNTrainingImage> images;
  for (std::size_t c0 = 0; c0 < scenes.size (); c0 += chunk) {
    const std::size_t n = std::min (chunk, scenes.size () - c0);
    images.assign (n, RPNTrainingImage ());
    tools::parallelFor (n, threads, [&] (std::size_t i) {
      SyntheticSceneInfo info;
      const RGBDFrame f = gen.generate (scenes[c0 + i], &info);
      images[i] = rpnTrainingImage (f, info.room_yaw);
    });
    for (std::size_t i = 0; i < n; ++i) {
      const RPNTrainingImage& im = images[i];
      const RPNResult r = rpn->compute (im.points.data (), im.camera, im.room_yaw);
      proposals.push_back (r.boxes);
      truth.push_back (im.boxes);
      tsdf_ms.push_back (r.tsdf_ms);
      net_ms.push_back (r.net_ms);
      decode_ms.push_back (r.decode_ms);
      removed.push_back (r.num_anchors ? 1.0 - static_cast<double> (r.num_non_empty) / r.num_anchors : 0.0);
      bar.update (c0 + i + 1, c0 + i + 1 == scenes.size ());
    }
  }

  nlohmann::json budgets = nlohmann::json::array ();
  for (int t : a.tops)
    budgets.push_back (statsJSON (t == decoded ? proposals : prefix (proposals, t), truth, t));
  double removed_mean = 0;
  for (double r : removed)
    removed_mean += r / std::max<std::size_t> (1, removed.size ());
  const nlohmann::json report
      = {{"model", a.model},
         {"device", a.device},
         {"storage", a.storage},
         {"scenes", held_out.describe ()},
         {"empty_anchor_removal", !a.keep_empty},
         {"empty_anchor_share_mean", removed_mean},
         {"median_ms", {{"tsdf", median (tsdf_ms)}, {"net", median (net_ms)}, {"decode", median (decode_ms)}}},
         {"budgets", budgets}};
  atomicWriteString (a.output, report.dump (1) + "\n");

  std::ostringstream s;
  for (const auto& b : budgets) {
    char line[200];
    std::snprintf (line, sizeof (line), "top %d: recall@0.25 %.1f %%, recall@0.5 %.1f %%, ABO %.3f (%d ground truth)\n",
                   b["top"].get<int> (), 100.0 * b["recall_25"].get<double> (), 100.0 * b["recall_50"].get<double> (),
                   b["abo"].get<double> (), b["num_gt"].get<int> ());
    s << line;
  }
  char line[200];
  std::snprintf (line, sizeof (line), "empty anchors %.1f %%; median TSDF %.1f ms, net %.1f ms, decoding %.1f ms\n",
                 100.0 * removed_mean, median (tsdf_ms), median (net_ms), median (decode_ms));
  s << line;
  std::cout << s.str () << std::flush;
  tools::say ("report " + a.output);
  return 0;
}

} // namespace dss_train
