/*
 * pcl_dss: dss_train orn -- the Object Recognition Network trained on synthetic scenes made in memory (PCL- and
 * OpenCV-free: it runs on the GPU machine), on a trained RPN's proposals (--rpn) or, without one, on jittered
 * ground truth and random boxes; resumable chunks as `dss_train rpn` (training_run.h). docs/orn.md.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "train_orn.h"
#include "training_run.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/orn/orn_trainer.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>

namespace dss_train {

using namespace pcl::dss;

namespace {

/** The grid dims of the spec's input "data" [1, C, X, Y, Z] and the image size of its 2D branch (Input "image"
 * [1, 3, H, W]; 0 x 0 without one). */
void
shapesOf (const nlohmann::json& spec, const std::string& path, ORNModelConfig& c)
{
  if (!spec.contains ("layers") || !spec["layers"].is_array ())
    throw IOError (path, "the spec has no \"layers\" array");
  for (const auto& l : spec["layers"])
    if (l.value ("type", "") == "Input" && l.contains ("tops") && l["tops"].size () == 1
        && l["tops"][0] == kORNInputBlob) {
      const auto shape = l.at ("params").at ("shape").get<std::vector<std::int64_t>> ();
      if (shape.size () != 5 || shape[1] != numChannels (c.encoding))
        throw IOError (path, "input 'data' must be [1, " + std::to_string (numChannels (c.encoding))
                                 + ", X, Y, Z] for the encoding " + encodingName (c.encoding));
      c.dims = Eigen::Vector3i (static_cast<int> (shape[2]), static_cast<int> (shape[3]), static_cast<int> (shape[4]));
    }
  for (const auto& l : spec["layers"])
    if (l.value ("type", "") == "Input" && l.contains ("tops") && l["tops"].size () == 1
        && l["tops"][0] == kORNImageBlob) {
      const auto shape = l.at ("params").at ("shape").get<std::vector<std::int64_t>> ();
      if (shape.size () != 4 || shape[1] != 3)
        throw IOError (path, "input 'image' must be [1, 3, H, W]");
      c.image_height = static_cast<int> (shape[2]);
      c.image_width = static_cast<int> (shape[3]);
    }
}

} // namespace

CLI::App*
addOrnCommand (CLI::App& app, OrnArgs& a)
{
  CLI::App* c = app.add_subcommand ("orn", "train the ORN on synthetic scenes made in memory, on an RPN's proposals");
  addTrainOptions (c, a, "models/orn_compact.json, models/orn_compact_rgbd.json",
                   {"directional", "projective", "single", "directional_rgb"});
  c->add_option ("--rpn", a.rpn,
                 "trained RPN model folder whose proposals train the ORN (run on --device); without it: jittered "
                 "ground truth and random boxes (the fallback, docs/orn.md)")
      ->check (CLI::ExistingDirectory);
  c->add_option ("--proposals", a.proposals, "proposals a batch (1 : 3 positives : negatives)")
      ->check (CLI::PositiveNumber)
      ->capture_default_str ();
  c->add_option ("--stats-images", a.stats_images,
                 "training images whose targets and boxes give the normalisation and the size statistics")
      ->check (CLI::PositiveNumber)
      ->capture_default_str ();
  return c;
}

int
runOrn (const OrnArgs& a, const std::string& command,
        const std::function<void (const std::string&, const std::string&)>& write_plot)
{
  nlohmann::json spec = nlohmann::json::parse (readFileToString (a.spec), nullptr, false);
  if (spec.is_discarded ())
    throw IOError (a.spec, "not valid JSON");

  ORNTrainerOptions o;
  o.model.encoding = parseEncoding (a.encoding);
  shapesOf (spec, a.spec, o.model);
  applyTrainArgs (a, o);
  o.proposals_per_batch = a.proposals;
  o.stats_images = a.stats_images;
  const ChunkSettings cs = chunkSettings (a, "dss_train orn", command);

  RegionProposalNetwork::Ptr rpn;
  if (!a.rpn.empty ()) {
    RPNRunOptions ro;
    ro.device = o.run.device;
    ro.storage = o.run.storage;
    ro.threads = a.net_threads;
    rpn = RegionProposalNetwork::load (a.rpn, ro);
  }
  SyntheticSceneGenerator::Params gp;
  gp.seed = a.seed;
  gp.image_scale = a.image_scale;
  auto source = std::make_shared<SyntheticORNSource> (gp, a.synthetic);
  ORNTrainer trainer (spec, source, o, rpn);

  const std::string banner = spec.value ("name", a.spec) + " on " + trainer.net ().backend ().name () + ", "
                             + source->describe () + ", proposals " + (rpn ? "of the RPN " + a.rpn : "jittered")
                             + ", batch " + std::to_string (a.batch) + " x " + std::to_string (a.proposals / a.batch)
                             + ", " + std::to_string (o.data_threads) + " data threads";
  return runTrainingChunk<ORNTrainer, ORNIterationStats> (
      trainer, cs, banner,
      [&] (const ORNIterationStats& s, double rate, const std::string& eta) {
        const double busy = s.time_s > 0 ? 100.0 * (1.0 - s.total_wait_s / s.time_s) : 100.0;
        char line[320];
        std::snprintf (line, sizeof (line),
                       "iter %lld/%lld  loss %.4f (cls %.3f, reg %.3f)  acc %.2f  lr %.1e  pos %d  %.2f it/s  ETA %s  "
                       "busy %.0f%%",
                       static_cast<long long> (s.iteration), static_cast<long long> (a.iterations), s.loss, s.cls_loss,
                       s.reg_loss, s.accuracy, s.lr, s.positives, rate, eta.c_str (), busy);
        return std::string (line);
      },
      write_plot);
}

} // namespace dss_train
