// fuzz-module: features_core common
/*
 * pcl_dss: libFuzzer target for the .tsdf volume parser (pcl::dss::parseTSDFVolume). Any input must either parse
 * into a consistent volume or throw pcl::dss::IOError; nothing else (crash, other exception, huge allocation).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_volume.h>

#include <cstdint>
#include <cstdlib>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  try {
    const pcl::dss::TSDFVolume v = pcl::dss::parseTSDFVolume (data, size, "fuzz.tsdf");
    if (v.channels != pcl::dss::numChannels (v.encoding) || (v.half ? v.half_data.size () : v.data.size ()) != v.size ())
      std::abort ();
    if (v.size () > 0)
      (void)v.at (v.size () - 1);
  }
  catch (const pcl::dss::IOError&) {
  }
  return 0;
}
