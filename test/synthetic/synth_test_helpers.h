/*
 * pcl_dss: helpers of the dss_synth tests (test_dss_synth.cpp, test_dss_synth_faults.cpp).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/atomic_file.h>

#include <filesystem>
#include <map>
#include <string>

namespace pcl {
namespace dss {
namespace test {

/** relative path -> content of every file below \a root (hidden ones too) */
inline std::map<std::string, std::string>
treeOf (const std::filesystem::path& root)
{
  std::map<std::string, std::string> t;
  for (const auto& e : std::filesystem::recursive_directory_iterator (root))
    if (e.is_regular_file ())
      t[std::filesystem::relative (e.path (), root).string ()] = readFileToString (e.path ().string ());
  return t;
}

} // namespace test
} // namespace dss
} // namespace pcl
