/*
 * pcl_dss: small string helpers shared by the parsers and command lines (class names, file extensions, option
 * values).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <string>

namespace pcl {
namespace dss {

/** \brief \a s with 'A'..'Z' turned into 'a'..'z' and every other byte (UTF-8 included) unchanged, whatever the
 * C locale (std::tolower depends on it). For case-insensitive names: classes, extensions, colour spaces. */
std::string
toLowerAscii (std::string s);

} // namespace dss
} // namespace pcl
