/*
 * pcl_dss: what dss_train's evaluations (eval-rpn, eval-orn) share: the held-out synthetic scenes (the test split
 * of a seed, and how a report names them) and the median of the stage times.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/synthetic/scene_generator.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace dss_train {

/** Median of \a v (0 when empty). */
inline double
median (std::vector<double> v)
{
  if (v.empty ())
    return 0.0;
  std::sort (v.begin (), v.end ());
  return v.size () % 2 ? v[v.size () / 2] : 0.5 * (v[v.size () / 2 - 1] + v[v.size () / 2]);
}

/** The first \a count test-split scenes of the generator of \a seed, \a image_scale and \a class_mix ("natural" or
 * "balanced"). */
struct HeldOutScenes
{
  pcl::dss::SyntheticSceneGenerator generator;
  std::vector<std::uint64_t> scenes;

  HeldOutScenes (std::uint64_t seed, float image_scale, const std::string& class_mix, std::size_t count)
      : generator (params (seed, image_scale, class_mix)), seed_ (seed), image_scale_ (image_scale),
        class_mix_ (class_mix)
  {
    for (std::uint64_t k = 0; scenes.size () < count; ++k)
      if (generator.isTestScene (k))
        scenes.push_back (k);
  }

  /** The reports' "scenes": {seed, split "test", count, class_mix, image_scale}. */
  nlohmann::json
  describe () const
  {
    return {{"seed", seed_},
            {"split", "test"},
            {"count", scenes.size ()},
            {"class_mix", class_mix_},
            {"image_scale", image_scale_}};
  }

private:
  std::uint64_t seed_;
  float image_scale_;
  std::string class_mix_;

  static pcl::dss::SyntheticSceneGenerator::Params
  params (std::uint64_t seed, float image_scale, const std::string& class_mix)
  {
    pcl::dss::SyntheticSceneGenerator::Params gp;
    gp.seed = seed;
    gp.image_scale = image_scale;
    gp.class_mix = class_mix == "natural" ? pcl::dss::SyntheticSceneGenerator::ClassMix::NATURAL
                                          : pcl::dss::SyntheticSceneGenerator::ClassMix::BALANCED;
    return gp;
  }
};

} // namespace dss_train
