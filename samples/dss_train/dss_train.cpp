/*
 * pcl_dss: dss_train, training of the Deep Sliding Shapes networks. `dss_train rpn` trains the Region Proposal
 * Network from synthetic scenes made in memory (no PCL or OpenCV needed: it runs on the GPU machine), in resumable
 * chunks: checkpoints written atomically every --checkpoint-every iterations and on stop (--max-minutes, SIGINT,
 * SIGTERM), a JSON-lines log, the model folder at the end. `dss_train plot` draws the log's loss curve (PNG, where
 * pcl_dss_io is built). docs/rpn.md describes the commands and the files.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "eval_orn.h"
#include "eval_rpn.h"
#include "train_orn.h"
#include "training_run.h"

#include <tool_support.h>

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/rpn/rpn_trainer.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#ifdef DSS_TRAIN_WITH_IO
#include "loss_plot.h"
#include <pcl/dss/io/image.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <string>

namespace {

using namespace pcl::dss;

/** `dss_train rpn`: the shared options and the RPN's own. */
struct RpnArgs : dss_train::TrainArgs
{
  float voxel_size = 0.025f;
  double min_density = 5000.0;
  bool keep_empty = false;
  RpnArgs () { spec = "models/rpn_compact.json"; }
};

std::string
commandLine (int argc, char** argv)
{
  std::string s;
  for (int i = 0; i < argc; ++i)
    s += (i ? " " : "") + std::string (argv[i]);
  return s;
}

/** The paper's scene volume (5.2 x 5.2 x 2.5 m from (-2.6, 0.4, -1.5)) at \a voxel voxels. */
VoxelGrid
sceneGrid (float voxel)
{
  VoxelGrid g = VoxelGrid::sceneDefault ();
  const Eigen::Vector3f extent (5.2f, 5.2f, 2.5f);
  g.voxel_size = voxel;
  for (int a = 0; a < 3; ++a)
    g.dims[a] = static_cast<int> (std::floor (extent[a] / voxel + 1e-3f));
  return g;
}

void
writePlot (const std::string& log, const std::string& png)
{
#ifdef DSS_TRAIN_WITH_IO
  ColorImage img;
  img.width = 1200;
  img.height = 720;
  img.rgb = dss_train::drawLossCurves (dss_train::readLossLog (log), img.width, img.height);
  saveColorImage (img, png);
#else
  (void)log;
  (void)png;
  throw InvalidInput ("[dss_train plot] this build has no pcl_dss_io (image writers): run `dss_train plot --log " + log
                      + "` where it is built");
#endif
}

bool
plotAvailable ()
{
#ifdef DSS_TRAIN_WITH_IO
  return true;
#else
  return false;
#endif
}

/** writePlot where pcl_dss_io is built, else none. */
std::function<void (const std::string&, const std::string&)>
plotWriter ()
{
  if (!plotAvailable ())
    return {};
  return [] (const std::string& log, const std::string& png) { writePlot (log, png); };
}

int
runRpn (const RpnArgs& a, const std::string& command)
{
  const std::string spec_text = readFileToString (a.spec);
  nlohmann::json spec = nlohmann::json::parse (spec_text, nullptr, false);
  if (spec.is_discarded ())
    throw IOError (a.spec, "not valid JSON");

  RPNTrainerOptions o;
  o.model.grid = sceneGrid (a.voxel_size);
  o.model.encoding = parseEncoding (a.encoding);
  if (o.model.encoding == TSDFEncoding::DIRECTIONAL_RGB)
    throw InvalidInput ("[dss_train rpn] --encoding directional_rgb is not supported by the trainer yet");
  o.model.empty.min_density = a.min_density;
  o.model.remove_empty = !a.keep_empty;
  dss_train::applyTrainArgs (a, o);
  const dss_train::ChunkSettings cs = dss_train::chunkSettings (a, "dss_train rpn", command);

  SyntheticSceneGenerator::Params gp;
  gp.seed = a.seed;
  gp.image_scale = a.image_scale;
  auto source = std::make_shared<SyntheticRPNSource> (gp, a.synthetic);
  RPNTrainer trainer (spec, source, o);
  const std::string banner = spec.value ("name", a.spec) + " on " + trainer.net ().backend ().name () + ", "
                             + source->describe () + ", batch " + std::to_string (a.batch) + ", "
                             + std::to_string (o.data_threads) + " data threads";
  const bool cuda = a.device == "cuda";
  return dss_train::runTrainingChunk<RPNTrainer, RPNIterationStats> (
      trainer, cs, banner,
      [&] (const RPNIterationStats& s, double rate, const std::string& eta) {
        const double busy = s.time_s > 0 ? 100.0 * (1.0 - s.total_wait_s / s.time_s) : 100.0;
        char line[320];
        std::snprintf (line, sizeof (line),
                       "iter %lld/%lld  loss %.4f (l1 %.3f+%.3f, l2 %.3f+%.3f)  lr %.1e  pos %d  %.2f it/s  ETA %s  "
                       "%s busy %.0f%%  empty %.1f%%",
                       static_cast<long long> (s.iteration), static_cast<long long> (a.iterations), s.loss,
                       s.cls_loss[0], s.reg_loss[0], s.cls_loss[1], s.reg_loss[1], s.lr, s.positives, rate,
                       eta.c_str (), cuda ? "GPU" : "net", busy, 100.0 * s.removed_share);
        return std::string (line);
      },
      plotWriter ());
}

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_train: train the Deep Sliding Shapes networks (rpn: the 3D Region Proposal Network, orn: the "
               "Object Recognition Network) and evaluate them on held-out synthetic scenes (eval-rpn, eval-orn)"};
  app.require_subcommand (1);
  RpnArgs a;
  CLI::App* rpn = app.add_subcommand ("rpn", "train the RPN on synthetic scenes made in memory");
  dss_train::addTrainOptions (rpn, a, "models/rpn_compact.json, models/rpn_paper.json",
                              {"directional", "projective", "single"});
  rpn->add_option ("--voxel-size", a.voxel_size, "scene voxel size in m (0.025: the paper's 208 x 208 x 100)")
      ->check (CLI::Range (0.01f, 1.f))
      ->capture_default_str ();
  rpn->add_option ("--min-density", a.min_density, "empty anchors: points per m^3 of the counted region")
      ->check (CLI::NonNegativeNumber)
      ->capture_default_str ();
  rpn->add_flag ("--keep-empty", a.keep_empty, "no empty-anchor removal (the ablation)");

  dss_train::OrnArgs oa;
  CLI::App* orn = dss_train::addOrnCommand (app, oa);

  std::string plot_log, plot_out;
  CLI::App* plot = app.add_subcommand ("plot", "draw a training log's loss curve as a PNG (needs pcl_dss_io)");
  plot->add_option ("--log", plot_log, "JSON-lines training log")->required ()->check (CLI::ExistingFile);
  plot->add_option ("-o,--output", plot_out, "PNG to write")->required ();

  dss_train::EvalRpnArgs ev;
  CLI::App* eval = app.add_subcommand (
      "eval-rpn", "proposals of a trained RPN on held-out synthetic scenes (the test split of a seed it was not "
                  "trained on): recall at IoU 0.25 / 0.5, ABO, per class, recall-vs-IoU, per proposal budget (JSON)");
  eval->add_option ("--model", ev.model, "model folder (dss_train rpn --model-out)")
      ->required ()
      ->check (CLI::ExistingDirectory);
  eval->add_option ("--output", ev.output, "JSON report to write")->required ();
  eval->add_option ("--synthetic", ev.synthetic, "held-out scenes to evaluate")
      ->check (CLI::PositiveNumber)
      ->capture_default_str ();
  eval->add_option ("--seed", ev.seed, "seed of the scenes (never one used in training)")->capture_default_str ();
  eval->add_option ("--class-mix", ev.class_mix, "class mix of the scenes")
      ->check (CLI::IsMember ({"balanced", "natural"}))
      ->capture_default_str ();
  eval->add_option ("--top", ev.tops, "proposal budgets (e.g. --top 2000 300)")->capture_default_str ();
  eval->add_option ("--device", ev.device, "where the TSDF and the net run")
      ->check (CLI::IsMember ({"cpu", "cuda"}))
      ->capture_default_str ();
  eval->add_option ("--storage", ev.storage, "activation storage on CUDA")
      ->check (CLI::IsMember ({"float32", "float16", "bfloat16"}))
      ->capture_default_str ();
  eval->add_option ("--threads", ev.threads, "CPU threads making scenes (0: all)")->capture_default_str ();
  eval->add_option ("--image-scale", ev.image_scale, "image scale of the scenes (1 = sensor size)")
      ->check (CLI::Range (0.1f, 2.f))
      ->capture_default_str ();
  eval->add_flag ("--keep-empty", ev.keep_empty, "decode every anchor (the empty-anchor removal ablation)");
  eval->add_flag ("--quiet", ev.quiet, "no progress lines");

  dss_train::EvalOrnArgs eo;
  CLI::App* eval_orn = dss_train::addEvalOrnCommand (app, eo);

  CLI11_PARSE (app, argc, argv);
  try {
    if (*eval) {
      pcl::dss::tools::setToolName ("dss_train eval-rpn");
      pcl::dss::tools::setQuiet (ev.quiet);
      if (ev.device == "cuda" && !cudaBackendBuilt ())
        throw InvalidInput ("[dss_train eval-rpn] --device cuda: this build has no CUDA backend");
      return dss_train::runEvalRpn (ev);
    }
    if (*eval_orn) {
      pcl::dss::tools::setToolName ("dss_train eval-orn");
      pcl::dss::tools::setQuiet (eo.quiet);
      if (eo.device == "cuda" && !cudaBackendBuilt ())
        throw InvalidInput ("[dss_train eval-orn] --device cuda: this build has no CUDA backend");
      return dss_train::runEvalOrn (eo);
    }
    if (*orn) {
      if (oa.device == "cuda" && !cudaBackendBuilt ())
        throw InvalidInput ("[dss_train orn] --device cuda: this build has no CUDA backend");
      return dss_train::runOrn (oa, commandLine (argc, argv), plotWriter ());
    }
    if (*rpn) {
      if (a.device == "cuda" && !cudaBackendBuilt ())
        throw InvalidInput ("[dss_train rpn] --device cuda: this build has no CUDA backend");
      return runRpn (a, commandLine (argc, argv));
    }
    writePlot (plot_log, plot_out);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "dss_train: " << e.what () << "\n";
    return 1;
  }
}
