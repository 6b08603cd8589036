/*
 * pcl_dss: a small strict JSON reader for pcl_dss_common's own files (the library links Eigen only, see
 * cmake/DssDependencyRules.cmake). RFC 8259 values; not a public header.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace detail {

/** A parsed JSON value. Objects keep their members in file order (duplicate keys are rejected). */
struct JsonValue
{
  enum class Type
  {
    NUL,
    BOOLEAN,
    NUMBER,
    STRING,
    ARRAY,
    OBJECT
  };
  Type type = Type::NUL;
  bool boolean = false;
  double number = 0.0;
  bool integer = false; ///< a number written without fraction or exponent
  std::string string;
  std::vector<JsonValue> array;
  std::vector<std::pair<std::string, JsonValue>> object;

  /** The member \a key of an object, or nullptr (also for a value that is no object). */
  const JsonValue*
  find (const std::string& key) const;
};

/** Parses \a text (one JSON value, whitespace around it allowed; nesting at most 64 deep).
 * Throws IOError (source, "not valid JSON: line L, column C: problem"). */
JsonValue
parseJson (const std::string& text, const std::string& source);

} // namespace detail
} // namespace dss
} // namespace pcl
