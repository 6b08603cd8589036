/*
 * pcl_dss: dss_train's training loop shared by `rpn` and `orn`: one resumable chunk of a trainer's run (resume,
 * checkpoints every N iterations and on stop: --max-minutes, SIGINT, SIGTERM; progress lines; the model folder with
 * the log and the loss plot at the end; every chunk's command recorded).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/nets/tensor.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

namespace dss_train {

/** Set by SIGINT / SIGTERM during a chunk; the loop stops the trainer after the iteration in progress. */
inline std::atomic<bool>&
stopRequested ()
{
  static std::atomic<bool> flag{false};
  return flag;
}

extern "C" inline void
onStopSignal (int)
{
  stopRequested () = true;
}

inline std::string
formatDuration (double s)
{
  char b[32];
  const long t = static_cast<long> (std::max (0.0, s));
  std::snprintf (b, sizeof (b), t >= 3600 ? "%ldh%02ldm%02lds" : "%ldm%02lds", t >= 3600 ? t / 3600 : t / 60,
                 t >= 3600 ? (t / 60) % 60 : t % 60, t % 60);
  return b;
}

/** The options `dss_train rpn` and `dss_train orn` share (addTrainOptions registers them). */
struct TrainArgs
{
  std::size_t synthetic = 0;
  std::uint64_t seed = 1;
  std::string model_out, spec, resume, checkpoint, log;
  std::int64_t iterations = 1000, checkpoint_every = 500, lr_step = 0;
  std::string device = "cpu", storage = "float16", encoding = "directional";
  int threads = 0, net_threads = 0, batch = 2, queue = 0;
  float lr = 1e-3f, image_scale = 1.f;
  double max_minutes = 0, progress_seconds = 10;
  bool quiet = false;

  /** --checkpoint, default <model-out>.checkpoint.safetensors. */
  std::string
  checkpointPath () const;
  /** --log, default <model-out>.log.jsonl. */
  std::string
  logPath () const;
  /** --threads, default cores - 1 (at least 1). */
  int
  dataThreads () const;
  /** --queue, default 2 x data threads + 2 x batch. */
  int
  queueCapacity () const;
  /** --lr-step, default 2/3 of --iterations (at least 1). */
  std::int64_t
  lrStep () const;
  /** --storage as a DType. */
  pcl::dss::DType
  storageType () const;
  /** --device as a TSDFDevice. */
  pcl::dss::TSDFDevice
  deviceType () const;
};

/** --storage's value \a storage ("float32", "bfloat16", else float16) as a DType. */
pcl::dss::DType
storageTypeOf (const std::string& storage);

/** --device's value \a device ("cuda", else the CPU) as a TSDFDevice. */
pcl::dss::TSDFDevice
deviceTypeOf (const std::string& device);

/** Set what the RPN and ORN trainer options (\a Options: RPNTrainerOptions, ORNTrainerOptions) take from the shared
 * options: seed, batch, learning rate and its step, device, storage, net threads, data threads, queue, log. */
template <typename Options>
void
applyTrainArgs (const TrainArgs& a, Options& o)
{
  o.seed = a.seed;
  o.images_per_batch = a.batch;
  o.solver.base_lr = a.lr;
  o.solver.step_size = a.lrStep ();
  o.run.device = a.deviceType ();
  o.run.storage = a.storageType ();
  o.run.threads = a.net_threads;
  o.data_threads = a.dataThreads ();
  o.queue_capacity = a.queueCapacity ();
  o.log_path = a.logPath ();
}

/** Register the shared options on \a c (\a spec_help names the specs, \a encodings the TSDF encodings allowed). */
void
addTrainOptions (CLI::App* c, TrainArgs& a, const std::string& spec_help, const std::vector<std::string>& encodings);

/** What a chunk does besides the trainer's own settings. */
struct ChunkSettings
{
  std::string tool;       ///< "dss_train rpn" (messages)
  std::string model_out;  ///< model folder written at the end
  std::string checkpoint; ///< checkpoint written every checkpoint_every iterations and at the end
  std::string resume;     ///< checkpoint to continue from ("": a fresh run)
  std::string log;        ///< the trainer's JSON-lines log
  std::string command;    ///< this chunk's command line
  std::int64_t iterations = 0, checkpoint_every = 0;
  double max_minutes = 0, progress_seconds = 10;
  bool quiet = false;
};

/** The chunk settings of \a a for the tool \a tool and its command line \a command; a fresh run (no --resume)
 * empties the log first. */
ChunkSettings
chunkSettings (const TrainArgs& a, const std::string& tool, const std::string& command);

/** Run one chunk of \a trainer (RPNTrainer or ORNTrainer) to s.iterations. \a progress makes a progress line from
 * an iteration's stats, its rate (it/s) and the ETA; \a write_plot (log, png) draws the loss curve (null: none).
 * Prints \a banner first. Returns 0. */
template <typename Trainer, typename Stats>
int
runTrainingChunk (Trainer& trainer, const ChunkSettings& s, const std::string& banner,
                  const std::function<std::string (const Stats&, double, const std::string&)>& progress,
                  const std::function<void (const std::string&, const std::string&)>& write_plot)
{
  nlohmann::json history = nlohmann::json::array ();
  if (!s.resume.empty ()) {
    const nlohmann::json extra = trainer.loadCheckpoint (s.resume);
    if (extra.contains ("commands") && extra["commands"].is_array ())
      history = extra["commands"];
  }
  history.push_back ({{"command", s.command}, {"from_iteration", trainer.iteration ()}});
  const std::int64_t start_it = trainer.iteration ();
  if (!s.quiet)
    std::cerr << s.tool << ": " << banner << "; iterations " << start_it << " -> " << s.iterations << "\n";

  stopRequested () = false;
  std::signal (SIGINT, onStopSignal);
  std::signal (SIGTERM, onStopSignal);
  const auto t0 = std::chrono::steady_clock::now ();
  double last_print = -1e9;
  bool timed_out = false;
  auto extra = [&] (std::int64_t it) {
    nlohmann::json h = history;
    h.back ()["to_iteration"] = it;
    return nlohmann::json{{"commands", h}};
  };
  trainer.train (s.iterations, [&] (const Stats& st) {
    const double el = std::chrono::duration<double> (std::chrono::steady_clock::now () - t0).count ();
    const bool last = st.iteration >= s.iterations;
    if (s.checkpoint_every > 0 && st.iteration % s.checkpoint_every == 0 && !last)
      trainer.saveCheckpoint (s.checkpoint, extra (st.iteration));
    if (s.max_minutes > 0 && el > 60.0 * s.max_minutes && !last) {
      timed_out = true;
      trainer.requestStop ();
    }
    if (stopRequested ())
      trainer.requestStop ();
    if (!s.quiet && (el - last_print >= s.progress_seconds || last || st.iteration == start_it + 1)) {
      last_print = el;
      const double rate = static_cast<double> (st.iteration - start_it) / std::max (el, 1e-9);
      std::cerr << progress (st, rate,
                             formatDuration (static_cast<double> (s.iterations - st.iteration) / std::max (rate, 1e-9)))
                << "\n";
    }
  });
  std::signal (SIGINT, SIG_DFL);
  std::signal (SIGTERM, SIG_DFL);
  const std::int64_t it = trainer.iteration ();
  trainer.saveCheckpoint (s.checkpoint, extra (it));

  nlohmann::json training = {{"commands", extra (it)["commands"]},
                             {"log", "train_log.jsonl"},
                             {"checkpoint", s.checkpoint.substr (s.checkpoint.find_last_of ('/') + 1)},
                             {"iterations_target", s.iterations},
                             {"complete", it >= s.iterations}};
  trainer.saveModel (s.model_out, training);
  pcl::dss::atomicWriteString (s.model_out + "/train_log.jsonl", pcl::dss::readFileToString (s.log));
  if (write_plot)
    write_plot (s.log, s.model_out + "/loss.png");
  if (!s.quiet) {
    std::cerr << s.tool << ": " << it << " iterations; model " << s.model_out << ", checkpoint " << s.checkpoint
              << ", log " << s.log << "\n";
    if (it < s.iterations)
      std::cerr << s.tool << ": stopped early (" << (timed_out ? "--max-minutes" : "signal")
                << "); continue with the same arguments and --resume " << s.checkpoint << "\n";
  }
  return 0;
}

} // namespace dss_train
