// fuzz-module: io common
/*
 * pcl_dss: libFuzzer target for the SUN RGB-D annotation3Dfinal/index.json parser.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/sunrgbd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  const std::string text (reinterpret_cast<const char*> (data), size);
  try {
    const pcl::dss::OrientedBox3DVector boxes = pcl::dss::parseSUNRGBDAnnotation (text, "index.json");
    for (const auto& b : boxes)
      if (!b.isValid ())
        std::abort (); // every box returned must be usable
    // what parses must also serialise and parse again to as many boxes
    const std::string again = pcl::dss::formatSUNRGBDAnnotation (boxes, "fuzz");
    if (pcl::dss::parseSUNRGBDAnnotation (again, "again.json").size () != boxes.size ())
      std::abort ();
  } catch (const pcl::dss::IOError&) {
  }
  return 0;
}
