// fuzz-module: nets
/*
 * pcl_dss: libFuzzer target for net specs: JSON text -> pcl::dss::Net on the CPU backend (shape inference,
 * topological sort, parameter creation), then one forward pass. Any failure must be a pcl::dss::Exception.
 * Specs with numbers above 16 (16 channels reach oneDNN's blocked layouts and the test phase's native-layout path)
 * or nets over 5e7 FLOPs are skipped, so that the fuzzer explores structure, not out-of-memory or slow convolutions.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/net.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>

namespace {

/** True when every number is small and the document is small enough to build and run in microseconds. */
bool
small (const nlohmann::json& j, int depth, int& nodes)
{
  if (++nodes > 400 || depth > 12)
    return false;
  if (j.is_number ()) {
    const double v = j.get<double> ();
    return std::isfinite (v) && std::fabs (v) <= 16.0;
  }
  if (j.is_array () || j.is_object ()) {
    for (const auto& e : j)
      if (!small (e, depth + 1, nodes))
        return false;
  }
  return true;
}

} // namespace

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  nlohmann::json spec;
  try {
    spec = nlohmann::json::parse (data, data + size);
  }
  catch (const nlohmann::json::exception&) {
    return 0;
  }
  int nodes = 0;
  if (!small (spec, 0, nodes))
    return 0;
  static const pcl::dss::Backend::Ptr backend = pcl::dss::makeCPUBackend (1);
  try {
    pcl::dss::Net net (spec, backend, pcl::dss::Phase::Test, 1);
    if (net.flops () > 5e7)
      return 0;
    net.forward ();
  }
  catch (const pcl::dss::Exception&) {
  }
  return 0;
}
