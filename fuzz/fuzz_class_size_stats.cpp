// fuzz-module: nets
/*
 * pcl_dss: libFuzzer target for classSizeStatsFromJSON (nlohmann::json under it, with its duplicate-member and
 * nesting checks): whatever it accepts is valid and writes and reads back to the same ranges.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/class_size_stats_json.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string text (reinterpret_cast<const char*> (data), size);
  try {
    const pcl::dss::ClassSizeStats s = pcl::dss::classSizeStatsFromJSON (text, "sizes.json");
    // what was read is valid and writes and reads back to the same ranges
    const pcl::dss::ClassSizeStats t
        = pcl::dss::classSizeStatsFromJSON (pcl::dss::classSizeStatsToJSON (s), "again.json");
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
