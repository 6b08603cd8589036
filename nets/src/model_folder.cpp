/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "model_folder.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>

#include <algorithm>
#include <sys/stat.h>

namespace pcl {
namespace dss {
namespace nets_detail {

nlohmann::json
readJsonFile (const std::string& path)
{
  const std::string text = readFileToString (path);
  try {
    return nlohmann::json::parse (text);
  } catch (const nlohmann::json::exception& e) {
    throw IOError (path, std::string ("not valid JSON: ") + e.what ());
  }
}

void
requireModelFolder (const std::string& folder)
{
  struct stat st
  {
  };
  if (folder.empty () || ::stat (folder.c_str (), &st) != 0 || !S_ISDIR (st.st_mode))
    throw IOError (folder, "not a model folder (missing or not a folder)");
}

const nlohmann::json&
member (const nlohmann::json& j, const char* key, const std::string& origin)
{
  if (!j.is_object () || !j.contains (key))
    throw IOError (origin, std::string ("model.json: key '") + key + "' missing");
  return j.at (key);
}

Eigen::Vector3f
readVec3 (const nlohmann::json& j, const char* key, const std::string& origin)
{
  const nlohmann::json& v = member (j, key, origin);
  if (!v.is_array () || v.size () != 3 || !v[0].is_number () || !v[1].is_number () || !v[2].is_number ())
    throw IOError (origin, std::string ("model.json: '") + key + "' must be 3 numbers");
  return Eigen::Vector3f (v[0].get<float> (), v[1].get<float> (), v[2].get<float> ());
}

Eigen::Vector3i
readDims (const nlohmann::json& j, const char* what, const std::string& origin)
{
  const nlohmann::json& d = member (j, "dims", origin);
  if (!d.is_array () || d.size () != 3)
    throw IOError (origin, std::string ("model.json: ") + what + " dims must be 3 integers");
  return Eigen::Vector3i (d[0].get<int> (), d[1].get<int> (), d[2].get<int> ());
}

nlohmann::json
vec3Json (const Eigen::Vector3f& v)
{
  return {v.x (), v.y (), v.z ()};
}

DType
parseStorage (const std::string& s, const std::string& origin)
{
  for (DType t : {DType::Float32, DType::Float16, DType::BFloat16})
    if (s == toString (t))
      return t;
  throw IOError (origin, "unknown weights_storage '" + s + "' (float32, float16, bfloat16)");
}

DType
checkModelHeader (const nlohmann::json& j, const char* format, int version, const std::string& origin)
{
  if (!j.is_object ())
    throw IOError (origin, "model.json is not a JSON object");
  if (member (j, "format", origin) != format)
    throw IOError (origin, std::string ("model.json: format is not '") + format + "'");
  const nlohmann::json& v = member (j, "format_version", origin);
  if (!v.is_number_integer () || v.get<int> () != version)
    throw IOError (origin, "model.json: format_version " + v.dump () + " is not supported (this library reads "
                               + std::to_string (version) + ")");
  return parseStorage (member (j, "weights_storage", origin).get<std::string> (), origin);
}

nlohmann::json
specWithInputs (const nlohmann::json& spec, const std::map<std::string, Shape>& inputs,
                const std::vector<std::string>& required_tops, const char* where)
{
  if (!spec.is_object () || !spec.contains ("layers") || !spec["layers"].is_array ())
    DSS_THROW (InvalidInput, where, "the spec has no \"layers\" array");
  nlohmann::json s = spec;
  std::vector<std::string> tops, found;
  for (auto& l : s["layers"]) {
    if (l.value ("type", "") == "Input" && l.contains ("tops") && l["tops"].size () == 1) {
      const std::string t = l["tops"][0].get<std::string> ();
      const auto it = inputs.find (t);
      if (it != inputs.end ()) {
        l["params"]["shape"] = it->second;
        found.push_back (t);
      }
    }
    if (l.contains ("tops"))
      for (const auto& t : l["tops"])
        tops.push_back (t.get<std::string> ());
  }
  for (const auto& in : inputs)
    if (std::find (found.begin (), found.end (), in.first) == found.end ())
      DSS_THROW (InvalidInput, where, "the spec has no Input layer with top '" + in.first + "'");
  for (const std::string& b : required_tops)
    if (std::find (tops.begin (), tops.end (), b) == tops.end ())
      DSS_THROW (InvalidInput, where, "the spec has no head blob '" + b + "'");
  return s;
}

Shape
specInputShape (const nlohmann::json& spec, const std::string& name)
{
  if (!spec.is_object () || !spec.contains ("layers") || !spec["layers"].is_array ())
    return {};
  for (const auto& l : spec["layers"])
    if (l.value ("type", "") == "Input" && l.contains ("tops") && l["tops"].size () == 1 && l["tops"][0] == name
        && l.contains ("params") && l["params"].contains ("shape"))
      return l["params"]["shape"].get<Shape> ();
  return {};
}

} // namespace nets_detail
} // namespace dss
} // namespace pcl
