/*
 * pcl_dss: dss_train eval-rpn, the held-out evaluation of a trained RPN on synthetic scenes made in memory.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dss_train {

/** \brief Arguments of `dss_train eval-rpn`. */
struct EvalRpnArgs
{
  std::string model, output, device = "cpu", storage = "float16";
  std::size_t synthetic = 500; ///< held-out (test split) scenes evaluated
  std::uint64_t seed = 1000;   ///< a seed the model was not trained on
  std::string class_mix = "balanced";
  std::vector<int> tops{2000, 300}; ///< proposal budgets evaluated (the first is decoded; the others are its prefixes)
  int threads = 0;                  ///< scene generation threads (0: all cores)
  float image_scale = 1.f;
  bool keep_empty = false; ///< decode every anchor (the empty-anchor ablation)
  bool quiet = false;
};

/** \brief Runs the evaluation and writes the JSON report to args.output (atomically); prints a summary. */
int
runEvalRpn (const EvalRpnArgs& args);

} // namespace dss_train
