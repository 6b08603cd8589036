/*
 * pcl_dss: the CI training test of `dss_train orn` (samples/dss_train/ci_train_orn_test.sh): a tiny CPU
 * configuration trained 8 iterations straight and 4 + resume + 4; the loss must fall and the weights of both runs
 * must be byte for byte the same; then 2 iterations on an RPN's proposals. The tool is found next to this test
 * binary in the build tree (<build>/samples/dss_train); skipped when the samples are not built.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

namespace fs = std::filesystem;

TEST (DssTrainTool, TinyORNRunFallsAndResumesExactly)
{
  const fs::path self = fs::read_symlink ("/proc/self/exe");
  const fs::path tool = self.parent_path ().parent_path ().parent_path () / "samples" / "dss_train" / "dss_train";
  if (!fs::exists (tool))
    GTEST_SKIP () << "dss_train is not built (" << tool << ")";
  const char* src = std::getenv ("DSS_SOURCE_DIR");
  const std::string source = src && *src ? src : DSS_SOURCE_DIR;
  const fs::path work = fs::temp_directory_path () / "dss_orn_test_ci_train";
  const std::string cmd = "sh '" + source + "/samples/dss_train/ci_train_orn_test.sh' '" + tool.string () + "' '"
                          + source + "' '" + work.string () + "' 2>&1";
  FILE* p = popen (cmd.c_str (), "r");
  ASSERT_NE (p, nullptr);
  std::string out;
  char buf[512];
  while (fgets (buf, sizeof (buf), p))
    out += buf;
  const int rc = pclose (p);
  EXPECT_EQ (rc, 0) << out;
  EXPECT_NE (out.find ("ci_train_orn_test: ok"), std::string::npos) << out;
  std::printf ("%s", out.c_str ());
}

} // namespace
