/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * ContextOptions::fromEnvironment: the DSS_* overrides for benchmarks and experiments.
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/options.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace pcl {
namespace dss {
namespace gpu {

namespace {

const char* const kWhere = "pcl::dss::gpu::ContextOptions::fromEnvironment";

const char*
env (const char* name)
{
  const char* e = std::getenv (name);
  return e && *e ? e : nullptr;
}

int
intIn (const char* name, const char* text, int lo, int hi)
{
  char* end = nullptr;
  const long v = std::strtol (text, &end, 10);
  if (end == text || *end != '\0' || v < lo || v > hi)
    DSS_THROW (InvalidInput, kWhere,
               std::string (name) + "=" + text + ": expected an integer in " + std::to_string (lo) + ".."
                   + std::to_string (hi));
  return static_cast<int> (v);
}

} // namespace

ContextOptions
ContextOptions::fromEnvironment (ContextOptions base)
{
  if (const char* e = env ("DSS_CUDNN_AUTOTUNE"))
    base.conv.autotune_candidates = std::max (1, intIn ("DSS_CUDNN_AUTOTUNE", e, 0, 32));
  if (const char* e = env ("DSS_CUDNN_VERBOSE"))
    base.conv.verbose = std::string (e) != "0";
  if (const char* e = env ("DSS_CUDA_CONV_LAYOUT")) {
    const std::string v (e);
    if (v == "auto")
      base.conv.layout = ConvLayout::AUTO;
    else if (v == "ncdhw")
      base.conv.layout = ConvLayout::CHANNELS_FIRST;
    else if (v == "ndhwc")
      base.conv.layout = ConvLayout::CHANNELS_LAST;
    else
      DSS_THROW (InvalidInput, kWhere, "DSS_CUDA_CONV_LAYOUT=" + v + ": expected auto, ncdhw or ndhwc");
  }
  if (const char* e = env ("DSS_CUDA_CONV_PAD"))
    base.conv.channel_alignment = std::max (1, intIn ("DSS_CUDA_CONV_PAD", e, 0, 64));
  if (const char* e = env ("DSS_CUDA_CONV_FOLD"))
    base.conv.fold_level = intIn ("DSS_CUDA_CONV_FOLD", e, 0, 2);
  if (const char* e = env ("DSS_CUDA_DEVICE"))
    base.device = intIn ("DSS_CUDA_DEVICE", e, 0, 1023);
  return base;
}

ContextOptions
ContextOptions::fromEnvironment ()
{
  return fromEnvironment (ContextOptions ());
}

} // namespace gpu
} // namespace dss
} // namespace pcl
