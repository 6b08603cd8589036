/*
 * pcl_dss: dss_train orn, the training of the Object Recognition Network on synthetic scenes made in memory.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <string>

namespace dss_train {

/** \brief Arguments of `dss_train orn`. */
struct OrnArgs
{
  std::size_t synthetic = 0;
  std::uint64_t seed = 1;
  std::string model_out, spec = "models/orn_compact.json", rpn, resume, checkpoint, log;
  std::int64_t iterations = 1000, checkpoint_every = 500, lr_step = 0;
  std::string device = "cpu", storage = "float16", encoding = "directional";
  int threads = 0, net_threads = 0, batch = 2, proposals = 384, queue = 0, stats_images = 100;
  float lr = 0.01f, image_scale = 1.f;
  double max_minutes = 0, progress_seconds = 10;
  bool quiet = false;
};

/** \brief Register the `orn` subcommand and its options on \a app. */
CLI::App*
addOrnCommand (CLI::App& app, OrnArgs& args);

/** \brief Train one chunk; \a write_plot (log, png) draws the loss curve (null: none). */
int
runOrn (const OrnArgs& args, const std::string& command,
        const std::function<void (const std::string&, const std::string&)>& write_plot);

} // namespace dss_train
