/*
 * pcl_dss: tests of pcl/dss/common/error.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>

#include <gtest/gtest.h>

using namespace pcl::dss;

TEST (Error, IOErrorNamesFileAndProblem)
{
  const IOError e ("/data/frame/intrinsics.txt", "expected 9 numbers, found 4");
  EXPECT_STREQ (e.what (), "/data/frame/intrinsics.txt: expected 9 numbers, found 4");
  EXPECT_EQ (e.file (), "/data/frame/intrinsics.txt");
  const Exception& base = e;
  EXPECT_NE (std::string (base.what ()).find ("intrinsics.txt"), std::string::npos);
}

TEST (Error, HierarchyAndThrowMacro)
{
  try {
    DSS_THROW (InvalidInput, "pcl::dss::Thing::compute", "empty cloud");
    FAIL () << "no exception";
  }
  catch (const Exception& e) {
    EXPECT_STREQ (e.what (), "[pcl::dss::Thing::compute] empty cloud");
    EXPECT_NE (dynamic_cast<const InvalidInput*> (&e), nullptr);
    EXPECT_EQ (dynamic_cast<const IOError*> (&e), nullptr);
  }
  EXPECT_THROW (throw IOError ("f", "p"), std::runtime_error);
}
