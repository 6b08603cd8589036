/*
 * pcl_dss: dss_train orn, the training of the Object Recognition Network on synthetic scenes made in memory.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "training_run.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <string>

namespace dss_train {

/** \brief Arguments of `dss_train orn`: the shared options and the ORN's own. */
struct OrnArgs : TrainArgs
{
  std::string rpn;
  int proposals = 384, stats_images = 100;
  OrnArgs ()
  {
    spec = "models/orn_compact.json";
    lr = 0.01f;
  }
};

/** \brief Register the `orn` subcommand and its options on \a app. */
CLI::App*
addOrnCommand (CLI::App& app, OrnArgs& args);

/** \brief Train one chunk; \a write_plot (log, png) draws the loss curve (null: none). */
int
runOrn (const OrnArgs& args, const std::string& command,
        const std::function<void (const std::string&, const std::string&)>& write_plot);

} // namespace dss_train
