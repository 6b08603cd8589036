/*
 * pcl_dss: the JSON spec parser of Net (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/layer.h>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief A net spec checked and put in execution order. */
struct NetSpec
{
  std::string name;      ///< "name" of the spec
  bool has_name = false; ///< whether the spec had one
  /** \brief The layers in execution order (topological, ties broken by spec order), with a Split layer after every
   *  blob that feeds several layers ("<blob>_split", tops "<blob>_split_<i>") and the readers' bottoms rewired. */
  std::vector<LayerSpec> layers;
};

/** \brief Parse \a spec ({"name": ..., "layers": [...]}): layer specs, unique names and tops, every bottom produced,
 *  no cycle, no bottoms on input layers. \throw InvalidInput "[pcl::dss::Net::build] ..." naming the layer. */
NetSpec
parseNetSpec (const nlohmann::json& spec);

} // namespace dss
} // namespace pcl
