/*
 * pcl_dss: helpers shared by the io tests.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace pcl {
namespace dss {
namespace test {

/** Write raw bytes to a file (test fixtures only, not atomic). */
inline void
writeBytes (const std::filesystem::path& p, const std::string& data)
{
  std::filesystem::create_directories (p.parent_path ());
  std::ofstream f (p, std::ios::binary | std::ios::trunc);
  f.write (data.data (), static_cast<std::streamsize> (data.size ()));
}

inline std::string
readBytes (const std::filesystem::path& p)
{
  std::ifstream f (p, std::ios::binary);
  return std::string ((std::istreambuf_iterator<char> (f)), std::istreambuf_iterator<char> ());
}

/** Expect \a fn to throw an IOError whose message names \a file and contains \a problem. */
inline void
expectIOError (const std::function<void ()>& fn, const std::string& file, const std::string& problem)
{
  try {
    fn ();
    ADD_FAILURE () << "no IOError thrown (expected '" << problem << "' for " << file << ")";
  }
  catch (const IOError& e) {
    const std::string msg = e.what ();
    EXPECT_NE (msg.find (file), std::string::npos) << "message does not name the file: " << msg;
    EXPECT_NE (msg.find (problem), std::string::npos) << "message does not say '" << problem << "': " << msg;
    EXPECT_EQ (msg.find ('\n'), std::string::npos) << "message is not one line: " << msg;
  }
  catch (const std::exception& e) {
    ADD_FAILURE () << "wrong exception type: " << e.what ();
  }
}

/** Files in \a dir whose name contains ".tmp-" or ".old-" (left-overs of atomic writers). */
inline int
countTemporaries (const std::filesystem::path& dir)
{
  int n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator (dir)) {
    const std::string name = e.path ().filename ().string ();
    if (name.find (".tmp-") != std::string::npos || name.find (".old-") != std::string::npos)
      ++n;
  }
  return n;
}

} // namespace test
} // namespace dss
} // namespace pcl
