/*
 * pcl_dss: tests of pcl/dss/gpu/options.h (no GPU needed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/options.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace pcl::dss;
using namespace pcl::dss::gpu;

namespace {

/** Sets an environment variable for the scope of the object. */
class ScopedEnv
{
public:
  ScopedEnv (const char* name, const char* value) : name_ (name) { ::setenv (name, value, 1); }
  ~ScopedEnv () { ::unsetenv (name_); }

private:
  const char* name_;
};

} // namespace

TEST (ContextOptions, DefaultsWithoutEnvironment)
{
  for (const char* v : {"DSS_CUDNN_AUTOTUNE", "DSS_CUDNN_VERBOSE", "DSS_CUDA_CONV_LAYOUT", "DSS_CUDA_CONV_PAD",
                        "DSS_CUDA_CONV_FOLD", "DSS_CUDA_DEVICE"})
    ::unsetenv (v);
  const ContextOptions o = ContextOptions::fromEnvironment ();
  const ContextOptions d;
  EXPECT_EQ (o.device, d.device);
  EXPECT_EQ (o.conv.autotune_candidates, 1);
  EXPECT_FALSE (o.conv.verbose);
  EXPECT_EQ (o.conv.layout, ConvLayout::AUTO);
  EXPECT_EQ (o.conv.channel_alignment, 8);
  EXPECT_EQ (o.conv.fold_level, 2);
}

TEST (ContextOptions, EnvironmentOverridesTheGivenOptions)
{
  ContextOptions base;
  base.device = 3;
  base.conv.fold_level = 1;
  ScopedEnv a ("DSS_CUDNN_AUTOTUNE", "12");
  ScopedEnv l ("DSS_CUDA_CONV_LAYOUT", "ncdhw");
  ScopedEnv p ("DSS_CUDA_CONV_PAD", "0");
  ScopedEnv v ("DSS_CUDNN_VERBOSE", "1");
  const ContextOptions o = ContextOptions::fromEnvironment (base);
  EXPECT_EQ (o.device, 3);          // not overridden
  EXPECT_EQ (o.conv.fold_level, 1); // not overridden
  EXPECT_EQ (o.conv.autotune_candidates, 12);
  EXPECT_EQ (o.conv.layout, ConvLayout::CHANNELS_FIRST);
  EXPECT_EQ (o.conv.channel_alignment, 1); // 0 means no padding, as before
  EXPECT_TRUE (o.conv.verbose);
  {
    ScopedEnv l2 ("DSS_CUDA_CONV_LAYOUT", "ndhwc");
    ScopedEnv f ("DSS_CUDA_CONV_FOLD", "0");
    ScopedEnv d ("DSS_CUDA_DEVICE", "1");
    const ContextOptions o2 = ContextOptions::fromEnvironment ();
    EXPECT_EQ (o2.conv.layout, ConvLayout::CHANNELS_LAST);
    EXPECT_EQ (o2.conv.fold_level, 0);
    EXPECT_EQ (o2.device, 1);
  }
}

TEST (ContextOptions, BadEnvironmentValuesNameTheVariable)
{
  const std::pair<const char*, const char*> bad[]
      = {{"DSS_CUDNN_AUTOTUNE", "lots"}, {"DSS_CUDNN_AUTOTUNE", "33"}, {"DSS_CUDA_CONV_LAYOUT", "nhwc"},
         {"DSS_CUDA_CONV_PAD", "8x"},    {"DSS_CUDA_CONV_FOLD", "3"},  {"DSS_CUDA_DEVICE", "-1"}};
  for (const auto& [name, value] : bad) {
    ScopedEnv e (name, value);
    try {
      (void)ContextOptions::fromEnvironment ();
      ADD_FAILURE () << name << "=" << value << " was accepted";
    } catch (const InvalidInput& ex) {
      EXPECT_NE (std::string (ex.what ()).find (name), std::string::npos) << ex.what ();
    }
  }
}
