/*
 * pcl_dss: running dss_train's CI training scripts (samples/dss_train/ci_*.sh) from the tests: the tool is found
 * next to the test binary in the build tree (<build>/samples/dss_train/dss_train).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace pcl {
namespace dss {
namespace test {

/** The built dss_train, or an empty path when the samples are not built. */
inline std::filesystem::path
dssTrainTool ()
{
  // <build>/test/nets/test_nets -> <build>/samples/dss_train/dss_train
  const std::filesystem::path self = std::filesystem::read_symlink ("/proc/self/exe");
  const std::filesystem::path tool
      = self.parent_path ().parent_path ().parent_path () / "samples" / "dss_train" / "dss_train";
  return std::filesystem::exists (tool) ? tool : std::filesystem::path ();
}

/** Run samples/dss_train/\a script with the tool, the source folder and a fresh work folder \a work (under the temp
 * folder); expects exit 0 and the line "<script stem>: ok". Prints the script's output. */
inline void
runTrainScript (const std::filesystem::path& tool, const std::string& script, const std::string& work)
{
  const char* src = std::getenv ("DSS_SOURCE_DIR");
  const std::string source = src && *src ? src : DSS_SOURCE_DIR;
  const std::filesystem::path dir = std::filesystem::temp_directory_path () / work;
  const std::string cmd = "sh '" + source + "/samples/dss_train/" + script + "' '" + tool.string () + "' '" + source
                          + "' '" + dir.string () + "' 2>&1";
  FILE* p = popen (cmd.c_str (), "r");
  ASSERT_NE (p, nullptr);
  std::string out;
  char buf[512];
  while (fgets (buf, sizeof (buf), p))
    out += buf;
  const int rc = pclose (p);
  EXPECT_EQ (rc, 0) << out;
  const std::string ok = std::filesystem::path (script).stem ().string () + ": ok";
  EXPECT_NE (out.find (ok), std::string::npos) << out;
  std::printf ("%s", out.c_str ());
}

} // namespace test
} // namespace dss
} // namespace pcl
