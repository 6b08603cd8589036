/*
 * pcl_dss: helpers of the RPN tests (test_rpn_*.cpp, test_cuda_rpn.cpp): a down-scaled model and small scenes.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/rpn/rpn_model.h>
#include <pcl/dss/nets/rpn/rpn_trainer.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace test {

/** models/<name> of the source tree. */
inline nlohmann::json
rpnModelSpec (const std::string& name = "rpn_tiny.json")
{
  const char* src = std::getenv ("DSS_SOURCE_DIR");
  const std::string path = std::string (src && *src ? src : DSS_SOURCE_DIR) + "/models/" + name;
  std::ifstream in (path);
  if (!in)
    throw IOError (path, "cannot open the net spec");
  return nlohmann::json::parse (in);
}

/** The paper's scene volume at 0.2 m voxels: 26 x 26 x 12, anchors at 0.8 m on 7 x 7 x 4 positions; the
 * empty-anchor density scaled down by 16 for the quarter-size images of smallScenes (1/16 of the points). */
inline RPNModelConfig
tinyRPNConfig ()
{
  RPNModelConfig c;
  c.grid.voxel_size = 0.2f;
  c.grid.dims = Eigen::Vector3i (26, 26, 12);
  c.empty.min_density = 5000.0 / 16;
  return c;
}

/** Synthetic scenes at a quarter of the sensor's size. */
inline SyntheticSceneGenerator::Params
smallScenes (std::uint64_t seed = 3)
{
  SyntheticSceneGenerator::Params p;
  p.seed = seed;
  p.image_scale = 0.25f;
  return p;
}

/** Scene \a index of \a params as a training image (the upright cloud, the boxes, the room yaw). */
inline RPNTrainingImage
sceneImage (std::uint64_t index, const SyntheticSceneGenerator::Params& params = smallScenes ())
{
  SyntheticSceneGenerator gen (params);
  SyntheticSceneInfo info;
  const RGBDFrame f = gen.generate (index, &info);
  return rpnTrainingImage (f, info.room_yaw);
}

/** A fresh empty folder under the temp directory. */
inline std::string
freshFolder (const std::string& name)
{
  const std::filesystem::path p = std::filesystem::temp_directory_path () / ("dss_rpn_test_" + name);
  std::filesystem::remove_all (p);
  std::filesystem::create_directories (p);
  return p.string ();
}

/** The "iteration" of each line of the JSON-lines training log \a path, in order. */
inline std::vector<std::int64_t>
logIterations (const std::string& path)
{
  std::ifstream log (path);
  std::string line;
  std::vector<std::int64_t> its;
  while (std::getline (log, line))
    its.push_back (nlohmann::json::parse (line).at ("iteration").get<std::int64_t> ());
  return its;
}

/** The summed loss of the first and of the last four iterations of \a st (a trainer's iteration statistics). */
template <typename Stats>
std::pair<double, double>
firstAndLastFourLosses (const std::vector<Stats>& st)
{
  double first = 0, last = 0;
  for (int i = 0; i < 4; ++i) {
    first += st[static_cast<std::size_t> (i)].loss;
    last += st[st.size () - 1 - static_cast<std::size_t> (i)].loss;
  }
  return {first, last};
}

} // namespace test
} // namespace dss
} // namespace pcl
