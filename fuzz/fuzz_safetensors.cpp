// fuzz-module: nets
/*
 * pcl_dss: libFuzzer target for the safetensors parser (pcl::dss::parseSafetensors, from a buffer).
 * Accepted files must survive a serialize / parse round trip unchanged.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/weights.h>

#include <cstdint>
#include <cstdlib>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  pcl::dss::WeightFile f;
  try {
    f = pcl::dss::parseSafetensors (data, size, "fuzz.safetensors");
  }
  catch (const pcl::dss::IOError&) {
    return 0;
  }
  std::size_t total = 0;
  for (const auto& t : f.tensors) {
    if (static_cast<std::size_t> (t.numel ()) * pcl::dss::dtypeSize (t.dtype) != t.bytes.size ())
      std::abort ();
    total += t.bytes.size ();
    (void)t.toFloat ();
  }
  if (total > size)
    std::abort ();
  const auto bytes = pcl::dss::serializeSafetensors (f);
  const auto g = pcl::dss::parseSafetensors (bytes.data (), bytes.size (), "again");
  if (g.tensors.size () != f.tensors.size () || g.metadata != f.metadata)
    std::abort ();
  for (std::size_t i = 0; i < f.tensors.size (); ++i)
    if (g.tensors[i].name != f.tensors[i].name || g.tensors[i].shape != f.tensors[i].shape ||
        g.tensors[i].dtype != f.tensors[i].dtype || g.tensors[i].bytes != f.tensors[i].bytes)
      std::abort ();
  return 0;
}
