// fuzz-module: common
/*
 * pcl_dss: libFuzzer target for ClassSizeStats::fromJson (and pcl_dss_common's JSON reader under it).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/class_size_stats.h>
#include <pcl/dss/common/error.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string text (reinterpret_cast<const char*> (data), size);
  try {
    const pcl::dss::ClassSizeStats s = pcl::dss::ClassSizeStats::fromJson (text, "sizes.json");
    // what was read is valid and writes and reads back to the same ranges
    const pcl::dss::ClassSizeStats t = pcl::dss::ClassSizeStats::fromJson (s.toJson (), "again.json");
    if (t.lowPercentile () != s.lowPercentile () || t.highPercentile () != s.highPercentile ())
      std::abort ();
    for (int c = 1; c <= pcl::dss::kNumClasses; ++c) {
      const pcl::dss::ClassSizeRange &a = s.range (c), &b = t.range (c);
      if (a.count < 0 || a.count != b.count)
        std::abort ();
      for (int k = 0; k < pcl::dss::kNumSizeFeatures; ++k)
        if (!std::isfinite (a.low[k]) || a.low[k] > a.high[k] || a.low[k] != b.low[k] || a.high[k] != b.high[k])
          std::abort ();
    }
  } catch (const pcl::dss::IOError&) {
  }
  return 0;
}
