/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/io/sunrgbd.h>
#include <pcl/dss/io/writers.h>
#include <pcl/dss/synthetic/dataset.h>

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

namespace pcl {
namespace dss {

/** \brief The synthetic dataset's codec (pcl_dss_synthetic's dataset::DatasetCodec) on pcl_dss_io's SUN RGB-D
 * layout: saveSUNRGBDFrame, loadSUNRGBDFrame (without colour) and 16-bit PNGs. Header-only, so that pcl_dss_io
 * does not link pcl_dss_synthetic; a user of it links both. */
inline dataset::DatasetCodec
sunrgbdDatasetCodec ()
{
  dataset::DatasetCodec c;
  c.write_frame = [] (const RGBDFrame& frame, const std::string& folder, bool color_png) {
    SUNRGBDWriteOptions wo;
    wo.color_png = color_png;
    saveSUNRGBDFrame (frame, folder, wo);
  };
  c.read_frame = [] (const std::string& folder) {
    SUNRGBDReadOptions ro;
    ro.load_color = false;
    return loadSUNRGBDFrame (folder, ro);
  };
  c.write_uint16_png = [] (const std::string& path, int width, int height, const std::uint16_t* data) {
    const cv::Mat image (height, width, CV_16UC1, const_cast<std::uint16_t*> (data));
    writePNG (path, image);
  };
  return c;
}

} // namespace dss
} // namespace pcl
