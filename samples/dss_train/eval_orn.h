/*
 * pcl_dss: dss_train eval-orn, the held-out evaluation of a trained RPN + ORN on synthetic scenes made in memory.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace dss_train {

/** \brief Arguments of `dss_train eval-orn`. */
struct EvalOrnArgs
{
  std::string model, rpn, output, device = "cpu", storage = "float16";
  std::size_t synthetic = 500; ///< held-out (test split) scenes evaluated
  std::uint64_t seed = 1000;   ///< a seed the models were not trained on
  std::string class_mix = "balanced";
  int top = 2000;  ///< RPN proposals a frame handed to the ORN
  int threads = 0; ///< scene generation threads (0: all cores)
  float image_scale = 1.f;
  bool no_box_regression = false; ///< the paper's ablation: each detection keeps its proposal's box
  bool no_size_pruning = false;   ///< the paper's ablation: no size pruning
  bool quiet = false;
};

/** \brief Register the `eval-orn` subcommand on \a app. */
CLI::App*
addEvalOrnCommand (CLI::App& app, EvalOrnArgs& args);

/** \brief Runs the evaluation and writes the JSON report to args.output (atomically); prints the AP tables. */
int
runEvalOrn (const EvalOrnArgs& args);

} // namespace dss_train
