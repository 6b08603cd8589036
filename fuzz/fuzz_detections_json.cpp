// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for readDetectionsJSON's buffer entry point (parseDetectionsJSON).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/writers.h>

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string text (reinterpret_cast<const char*> (data), size);
  try {
    const pcl::dss::DetectionsFile f = pcl::dss::parseDetectionsJSON (text, "detections.json");
    for (const auto& b : f.boxes)
      if (!b.isValid () || b.label < 0 || b.label > pcl::dss::kNumClasses)
        std::abort ();
    // round trip: what was read writes and reads back to the same boxes
    const pcl::dss::DetectionsFile g
        = pcl::dss::parseDetectionsJSON (pcl::dss::formatDetectionsJSON (f.frame, f.boxes, f.kind), "again.json");
    if (g.boxes.size () != f.boxes.size ())
      std::abort ();
    for (std::size_t i = 0; i < f.boxes.size (); ++i)
      if (g.boxes[i].centroid != f.boxes[i].centroid || g.boxes[i].half_size != f.boxes[i].half_size
          || g.boxes[i].label != f.boxes[i].label || g.boxes[i].score != f.boxes[i].score)
        std::abort ();
  } catch (const pcl::dss::IOError&) {
  }
  return 0;
}
