/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_nets: the pieces of a model folder (model.json, spec.json, weights.safetensors) that the RPN
// and the ORN read and write alike.

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/tensor.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace nets_detail {

/** The parsed JSON file \a path; IOError naming it when it is missing or not JSON. */
nlohmann::json
readJsonFile (const std::string& path);

/** Throws IOError naming \a folder when it is not an existing folder. */
void
requireModelFolder (const std::string& folder);

/** The value of \a key of object \a j, or IOError "origin: model.json: key 'key' missing". */
const nlohmann::json&
member (const nlohmann::json& j, const char* key, const std::string& origin);

/** Three numbers under \a key of \a j (IOError naming the key otherwise). */
Eigen::Vector3f
readVec3 (const nlohmann::json& j, const char* key, const std::string& origin);

/** The "dims" of \a j (model.json's object \a what: "grid", "tsdf") as 3 integers; IOError "model.json: <what> dims
 * must be 3 integers" naming \a origin when it is not an array of 3. */
Eigen::Vector3i
readDims (const nlohmann::json& j, const char* what, const std::string& origin);

/** Runs \a parse, the reading of model.json of \a origin, turning a JSON error into IOError "model.json: <what>" and
 * an InvalidInput (a validate () of the result) into IOError, both naming \a origin. */
template <typename Parse>
void
parseModelJson (const std::string& origin, Parse&& parse)
{
  try {
    parse ();
  } catch (const nlohmann::json::exception& e) {
    throw IOError (origin, std::string ("model.json: ") + e.what ());
  } catch (const InvalidInput& e) {
    throw IOError (origin, e.what ());
  }
}

/** [x, y, z] as JSON. */
nlohmann::json
vec3Json (const Eigen::Vector3f& v);

/** The DType named \a s (float32, float16, bfloat16); IOError naming \a origin otherwise. */
DType
parseStorage (const std::string& s, const std::string& origin);

/** Checks that model.json \a j is an object of "format" \a format and "format_version" \a version (IOError naming
 * \a origin otherwise) and returns its "weights_storage". */
DType
checkModelHeader (const nlohmann::json& j, const char* format, int version, const std::string& origin);

/** A copy of \a spec whose Input layers named in \a inputs get those shapes; throws InvalidInput naming \a where
 * when the spec has no "layers" array, lacks one of the inputs, or no layer makes one of \a required_tops. */
nlohmann::json
specWithInputs (const nlohmann::json& spec, const std::map<std::string, Shape>& inputs,
                const std::vector<std::string>& required_tops, const char* where);

/** The shape the spec's Input layer with top \a name declares; empty when there is none. */
Shape
specInputShape (const nlohmann::json& spec, const std::string& name);

} // namespace nets_detail
} // namespace dss
} // namespace pcl
