// fuzz-module: nets
/*
 * pcl_dss: libFuzzer target for the Marvin weights parser (pcl::dss::parseMarvin, from a buffer).
 * Accepted files must account for every byte and re-serialize to the same bytes.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/weights.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  pcl::dss::WeightFile f;
  try {
    f = pcl::dss::parseMarvin (data, size, "fuzz.marvin");
  }
  catch (const pcl::dss::IOError&) {
    return 0;
  }
  for (const auto& t : f.tensors) {
    if (static_cast<std::size_t> (t.numel ()) * pcl::dss::dtypeSize (t.dtype) != t.bytes.size ())
      std::abort ();
    (void)t.toFloat ();
  }
  const auto bytes = pcl::dss::serializeMarvin (f);
  if (bytes.size () != size || (size && std::memcmp (bytes.data (), data, size) != 0))
    std::abort ();
  return 0;
}
