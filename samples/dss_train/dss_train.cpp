/*
 * pcl_dss: dss_train, training of the Deep Sliding Shapes networks. `dss_train rpn` trains the Region Proposal
 * Network from synthetic scenes made in memory (no PCL or OpenCV needed: it runs on the GPU machine), in resumable
 * chunks: checkpoints written atomically every --checkpoint-every iterations and on stop (--max-minutes, SIGINT,
 * SIGTERM), a JSON-lines log, the model folder at the end. `dss_train plot` draws the log's loss curve (PNG, where
 * pcl_dss_io is built). docs/rpn.md describes the commands and the files.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "eval_rpn.h"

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
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>

namespace {

using namespace pcl::dss;

std::atomic<RPNTrainer*> g_trainer{nullptr};

extern "C" void
onSignal (int)
{
  if (RPNTrainer* t = g_trainer.load ())
    t->requestStop ();
}

struct RpnArgs
{
  std::size_t synthetic = 0;
  std::uint64_t seed = 1;
  std::string model_out, spec = "models/rpn_compact.json", resume, checkpoint, log;
  std::int64_t iterations = 1000, checkpoint_every = 500, lr_step = 0;
  std::string device = "cpu", storage = "float16", encoding = "directional";
  int threads = 0, net_threads = 0, batch = 2, queue = 0;
  float lr = 1e-3f, image_scale = 1.f, voxel_size = 0.025f;
  double min_density = 5000.0, max_minutes = 0, progress_seconds = 10;
  bool quiet = false, keep_empty = false;
};

std::string
formatDuration (double s)
{
  char b[32];
  const long t = static_cast<long> (std::max (0.0, s));
  std::snprintf (b, sizeof (b), t >= 3600 ? "%ldh%02ldm%02lds" : "%ldm%02lds", t >= 3600 ? t / 3600 : t / 60,
                 t >= 3600 ? (t / 60) % 60 : t % 60, t % 60);
  return b;
}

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
  o.seed = a.seed;
  o.images_per_batch = a.batch;
  o.solver.base_lr = a.lr;
  o.solver.step_size = a.lr_step > 0 ? a.lr_step : std::max<std::int64_t> (1, a.iterations * 2 / 3);
  o.run.device = a.device == "cuda" ? TSDFDevice::CUDA : TSDFDevice::CPU;
  o.run.storage = a.storage == "float32" ? DType::Float32 : a.storage == "bfloat16" ? DType::BFloat16 : DType::Float16;
  o.run.threads = a.net_threads;
  const int hw = static_cast<int> (std::max (1u, std::thread::hardware_concurrency ()));
  o.data_threads = a.threads > 0 ? a.threads : std::max (1, hw - 1);
  o.queue_capacity = a.queue > 0 ? a.queue : 2 * o.data_threads + 2 * a.batch;
  const std::string checkpoint = a.checkpoint.empty () ? a.model_out + ".checkpoint.safetensors" : a.checkpoint;
  o.log_path = a.log.empty () ? a.model_out + ".log.jsonl" : a.log;
  if (a.resume.empty ())
    atomicWriteString (o.log_path, ""); // a fresh run starts a fresh log

  SyntheticSceneGenerator::Params gp;
  gp.seed = a.seed;
  gp.image_scale = a.image_scale;
  auto source = std::make_shared<SyntheticRPNSource> (gp, a.synthetic);
  RPNTrainer trainer (spec, source, o);
  nlohmann::json history = nlohmann::json::array ();
  if (!a.resume.empty ()) {
    const nlohmann::json extra = trainer.loadCheckpoint (a.resume);
    if (extra.contains ("commands") && extra["commands"].is_array ())
      history = extra["commands"];
  }
  history.push_back ({{"command", command}, {"from_iteration", trainer.iteration ()}});
  const std::int64_t start_it = trainer.iteration ();
  if (!a.quiet)
    std::cerr << "dss_train rpn: " << spec.value ("name", a.spec) << " on " << trainer.net ().backend ().name () << ", "
              << source->describe () << ", batch " << a.batch << ", " << o.data_threads << " data threads; iterations "
              << start_it << " -> " << a.iterations << "\n";

  g_trainer = &trainer;
  std::signal (SIGINT, onSignal);
  std::signal (SIGTERM, onSignal);
  const auto t0 = std::chrono::steady_clock::now ();
  double last_print = -1e9;
  bool timed_out = false;
  auto extra = [&] (std::int64_t it) {
    nlohmann::json h = history;
    h.back ()["to_iteration"] = it;
    return nlohmann::json{{"commands", h}};
  };
  trainer.train (a.iterations, [&] (const RPNIterationStats& s) {
    const double el = std::chrono::duration<double> (std::chrono::steady_clock::now () - t0).count ();
    const bool last = s.iteration >= a.iterations;
    if (a.checkpoint_every > 0 && s.iteration % a.checkpoint_every == 0 && !last)
      trainer.saveCheckpoint (checkpoint, extra (s.iteration));
    if (a.max_minutes > 0 && el > 60.0 * a.max_minutes && !last) {
      timed_out = true;
      trainer.requestStop ();
    }
    if (!a.quiet && (el - last_print >= a.progress_seconds || last || s.iteration == start_it + 1)) {
      last_print = el;
      const double rate = static_cast<double> (s.iteration - start_it) / std::max (el, 1e-9);
      const double busy = s.time_s > 0 ? 100.0 * (1.0 - s.total_wait_s / s.time_s) : 100.0;
      char line[320];
      std::snprintf (line, sizeof (line),
                     "iter %lld/%lld  loss %.4f (l1 %.3f+%.3f, l2 %.3f+%.3f)  lr %.1e  pos %d  %.2f it/s  ETA %s  "
                     "%s busy %.0f%%  empty %.1f%%",
                     static_cast<long long> (s.iteration), static_cast<long long> (a.iterations), s.loss, s.cls_loss[0],
                     s.reg_loss[0], s.cls_loss[1], s.reg_loss[1], s.lr, s.positives, rate,
                     formatDuration (static_cast<double> (a.iterations - s.iteration) / std::max (rate, 1e-9)).c_str (),
                     a.device == "cuda" ? "GPU" : "net", busy, 100.0 * s.removed_share);
      std::cerr << line << "\n";
    }
  });
  g_trainer = nullptr;
  std::signal (SIGINT, SIG_DFL);
  std::signal (SIGTERM, SIG_DFL);
  const std::int64_t it = trainer.iteration ();
  trainer.saveCheckpoint (checkpoint, extra (it));

  nlohmann::json training = {{"commands", extra (it)["commands"]},
                             {"log", "train_log.jsonl"},
                             {"checkpoint", checkpoint.substr (checkpoint.find_last_of ('/') + 1)},
                             {"iterations_target", a.iterations},
                             {"complete", it >= a.iterations}};
  trainer.saveModel (a.model_out, training);
  atomicWriteString (a.model_out + "/train_log.jsonl", readFileToString (o.log_path));
  if (plotAvailable ())
    writePlot (o.log_path, a.model_out + "/loss.png");
  if (!a.quiet) {
    std::cerr << "dss_train rpn: " << it << " iterations; model " << a.model_out << ", checkpoint " << checkpoint
              << ", log " << o.log_path << "\n";
    if (it < a.iterations)
      std::cerr << "dss_train rpn: stopped early (" << (timed_out ? "--max-minutes" : "signal")
                << "); continue with the same arguments and --resume " << checkpoint << "\n";
  }
  return 0;
}

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_train: train the Deep Sliding Shapes networks (rpn: the 3D Region Proposal Network) and evaluate "
               "them on held-out synthetic scenes (eval-rpn)"};
  app.require_subcommand (1);
  RpnArgs a;
  CLI::App* rpn = app.add_subcommand ("rpn", "train the RPN on synthetic scenes made in memory");
  rpn->add_option ("--synthetic", a.synthetic, "number of synthetic training scenes (scenes 0 .. N-1 of --seed)")
      ->required ()
      ->check (CLI::PositiveNumber);
  rpn->add_option ("--seed", a.seed, "seed of the scenes, the weights, the image order and the anchor sampling");
  rpn->add_option ("--model-out", a.model_out, "model folder to write (model.json, spec.json, weights, log)")
      ->required ();
  rpn->add_option ("--spec", a.spec, "net spec (models/rpn_compact.json, models/rpn_paper.json)")
      ->check (CLI::ExistingFile)
      ->capture_default_str ();
  rpn->add_option ("--iterations", a.iterations, "iterations to reach (counting those of --resume)")
      ->check (CLI::PositiveNumber)
      ->capture_default_str ();
  rpn->add_option ("--resume", a.resume, "checkpoint to continue from")->check (CLI::ExistingFile);
  rpn->add_option ("--checkpoint", a.checkpoint,
                   "checkpoint file to write (default <model-out>.checkpoint.safetensors)");
  rpn->add_option ("--log", a.log, "JSON-lines log (default <model-out>.log.jsonl)");
  rpn->add_option ("--checkpoint-every", a.checkpoint_every, "iterations between checkpoints (0: only at the end)")
      ->check (CLI::NonNegativeNumber)
      ->capture_default_str ();
  rpn->add_option ("--max-minutes", a.max_minutes, "stop (and checkpoint) after this many minutes (0: no limit)")
      ->check (CLI::NonNegativeNumber);
  rpn->add_option ("--device", a.device, "where the net and the TSDF run")
      ->check (CLI::IsMember ({"cpu", "cuda"}))
      ->capture_default_str ();
  rpn->add_option ("--storage", a.storage, "activation storage on CUDA")
      ->check (CLI::IsMember ({"float32", "float16", "bfloat16"}))
      ->capture_default_str ();
  rpn->add_option ("--threads", a.threads, "CPU threads preparing images (default: cores - 1)")
      ->check (CLI::NonNegativeNumber);
  rpn->add_option ("--net-threads", a.net_threads, "threads of the CPU backend (default: all cores)")
      ->check (CLI::NonNegativeNumber);
  rpn->add_option ("--queue", a.queue, "images prepared ahead (default 2 x threads + 2 x batch)")
      ->check (CLI::NonNegativeNumber);
  rpn->add_option ("--batch", a.batch, "images a batch")->check (CLI::PositiveNumber)->capture_default_str ();
  rpn->add_option ("--lr", a.lr, "base learning rate")->check (CLI::PositiveNumber)->capture_default_str ();
  rpn->add_option ("--lr-step", a.lr_step, "iterations between x0.1 steps (default: 2/3 of --iterations)")
      ->check (CLI::NonNegativeNumber);
  rpn->add_option ("--encoding", a.encoding, "TSDF encoding")
      ->check (CLI::IsMember ({"directional", "projective", "single"}))
      ->capture_default_str ();
  rpn->add_option ("--voxel-size", a.voxel_size, "scene voxel size in m (0.025: the paper's 208 x 208 x 100)")
      ->check (CLI::Range (0.01f, 1.f))
      ->capture_default_str ();
  rpn->add_option ("--image-scale", a.image_scale, "image scale of the synthetic scenes (1 = sensor size)")
      ->check (CLI::Range (0.1f, 2.f))
      ->capture_default_str ();
  rpn->add_option ("--min-density", a.min_density, "empty anchors: points per m^3 of the counted region")
      ->check (CLI::NonNegativeNumber)
      ->capture_default_str ();
  rpn->add_flag ("--keep-empty", a.keep_empty, "no empty-anchor removal (the ablation)");
  rpn->add_option ("--progress-seconds", a.progress_seconds, "seconds between progress lines")
      ->check (CLI::NonNegativeNumber);
  rpn->add_flag ("-q,--quiet", a.quiet, "no progress lines");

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

  CLI11_PARSE (app, argc, argv);
  try {
    if (*eval) {
      pcl::dss::tools::setToolName ("dss_train eval-rpn");
      pcl::dss::tools::setQuiet (ev.quiet);
      if (ev.device == "cuda" && !cudaBackendBuilt ())
        throw InvalidInput ("[dss_train eval-rpn] --device cuda: this build has no CUDA backend");
      return dss_train::runEvalRpn (ev);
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
