/*
 * pcl_dss: the device-memory hooks. Without CUDA every hook but free() throws InvalidInput naming the build;
 * with CUDA (test_nets_cuda covers the device) available() only reports.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/device_memory.h>

#include <gtest/gtest.h>

using namespace pcl::dss;

TEST (DeviceMemory, WithoutCudaEveryHookThrows)
{
  if (cudaBackendBuilt ())
    GTEST_SKIP () << "built with CUDA: the hooks are tested in test_nets_cuda";
  EXPECT_FALSE (device::available ());
  float host[4] = {1, 2, 3, 4};
  EXPECT_THROW (device::allocate (16), InvalidInput);
  EXPECT_THROW (device::copyToDevice (host, host, 16), InvalidInput);
  EXPECT_THROW (device::copyToHost (host, host, 16), InvalidInput);
  EXPECT_THROW (device::copyDeviceToDevice (host, host, 16), InvalidInput);
  EXPECT_THROW (device::fill (host, DType::Float32, 4, 0.f), InvalidInput);
  EXPECT_THROW (device::convert (host, DType::Float32, host, DType::Float16, 4), InvalidInput);
  EXPECT_NO_THROW (device::free (nullptr));
  EXPECT_EQ (host[2], 3.f); // nothing was written
  try {
    device::allocate (1);
  }
  catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("built without CUDA"), std::string::npos) << e.what ();
    EXPECT_EQ (std::string (e.what ()).rfind ("[pcl::dss::device::allocate]", 0), 0u) << e.what ();
  }
}
