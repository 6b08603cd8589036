/*
 * pcl_dss: the CI training test of `dss_train orn` (samples/dss_train/ci_train_orn_test.sh): a tiny CPU
 * configuration trained 8 iterations straight and 4 + resume + 4; the loss must fall and the weights of both runs
 * must be byte for byte the same; then 2 iterations on an RPN's proposals. The tool is found next to this test
 * binary in the build tree (<build>/samples/dss_train); skipped when the samples are not built.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "train_tool_utils.h"

#include <gtest/gtest.h>

namespace {

TEST (DssTrainTool, TinyORNRunFallsAndResumesExactly)
{
  const auto tool = pcl::dss::test::dssTrainTool ();
  if (tool.empty ())
    GTEST_SKIP () << "dss_train is not built";
  pcl::dss::test::runTrainScript (tool, "ci_train_orn_test.sh", "dss_orn_test_ci_train");
}

} // namespace
