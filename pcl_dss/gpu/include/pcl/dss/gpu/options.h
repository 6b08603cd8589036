/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstddef>
#include <string>

namespace pcl {
namespace dss {
namespace gpu {

/** \brief Layout of the activations a convolution runs on (ConvTuning::layout). */
enum class ConvLayout
{
  AUTO,           ///< channels last for half and bf16 (the tensor-core engines), NC[D]HW for float
  CHANNELS_FIRST, ///< NC[D]HW throughout
  CHANNELS_LAST   ///< N[D]HWC copies around every convolution
};

/** \brief How the cuDNN convolutions of a context are planned. The defaults are what the benchmarks chose
 * (bench/NOTES.md); the environment can override them for experiments (ContextOptions::fromEnvironment). */
struct ConvTuning
{
  /** \brief Engine configurations timed on the first call of each new problem, the fastest kept (a bounded
   * first-call cost); 1 takes the heuristics' first choice that finalises. DSS_CUDNN_AUTOTUNE=N (1..32). */
  int autotune_candidates = 1;
  /** \brief Print each plan chosen (DSS_CUDNN_VERBOSE=1). */
  bool verbose = false;
  /** \brief Activation layout of the convolutions (DSS_CUDA_CONV_LAYOUT=auto|ncdhw|ndhwc). */
  ConvLayout layout = ConvLayout::AUTO;
  /** \brief Channel multiple of 16-bit convolutions: cuDNN's tensor-core engines want C and K multiples of 8, so
   * a 3-channel input is zero-padded to 8 (1: no padding). DSS_CUDA_CONV_PAD=N (1..64). */
  int channel_alignment = 8;
  /** \brief Tap folding of convolutions with few input channels on the channels-last path: 0 off, 1 the last
   * spatial axis, 2 the last two (DSS_CUDA_CONV_FOLD=0|1|2). */
  int fold_level = 2;
};

/** \brief Options of a GPU context. */
struct ContextOptions
{
  /** \brief CUDA device index. */
  int device = 0;
  /** \brief Convolution planning. */
  ConvTuning conv;

  /** \brief \a base with the DSS_* environment overrides applied (for benchmarks and experiments only; libraries
   * read the struct). \throw pcl::dss::InvalidInput naming the variable when a value is not understood. */
  static ContextOptions
  fromEnvironment (ContextOptions base);
  /** \brief The defaults with the environment overrides applied. */
  static ContextOptions
  fromEnvironment ();
};

} // namespace gpu
} // namespace dss
} // namespace pcl
