/*
 * pcl_dss: tests of pcl/dss/gpu/memory.h (skip without a GPU).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/gpu/device.h>
#include <pcl/dss/gpu/memory.h>

#include <gtest/gtest.h>

#include <string>
#include <utility>

using namespace pcl::dss;
using namespace pcl::dss::gpu;

#define SKIP_WITHOUT_GPU()                                                                                             \
  if (!deviceAvailable ())                                                                                             \
  GTEST_SKIP () << "no CUDA device"

TEST (GpuMemory, AllocatorCountsCurrentAndPeakBytes)
{
  SKIP_WITHOUT_GPU ();
  const MemoryStats before = memoryStats ();
  resetPeakMemory ();
  void* a = deviceMalloc (3 << 20, "test a");
  void* b = deviceMalloc (5 << 20, "test b");
  EXPECT_EQ (memoryStats ().in_use, before.in_use + (8u << 20));
  deviceFree (a);
  EXPECT_EQ (memoryStats ().in_use, before.in_use + (5u << 20));
  EXPECT_EQ (memoryStats ().peak, before.in_use + (8u << 20));
  deviceFree (b);
  deviceFree (nullptr);
  EXPECT_EQ (memoryStats ().in_use, before.in_use);
  resetPeakMemory ();
  EXPECT_EQ (memoryStats ().peak, before.in_use);
}

TEST (GpuMemory, AnImpossibleAllocationNamesTheBufferAndTheSize)
{
  SKIP_WITHOUT_GPU ();
  const std::size_t huge = std::size_t (1) << 52; // 4 PiB
  try {
    (void)deviceMalloc (huge, "the test's huge buffer");
    FAIL () << "4 PiB allocated";
  } catch (const CudaError& e) {
    const std::string m = e.what ();
    EXPECT_NE (m.find ("the test's huge buffer"), std::string::npos) << m;
    EXPECT_NE (m.find (std::to_string (huge)), std::string::npos) << m;
  }
  void* p = deviceMalloc (1024, "after a failure"); // the sticky error was cleared
  deviceFree (p);
}

TEST (GpuMemory, DeviceBufferGrowsMovesAndFrees)
{
  SKIP_WITHOUT_GPU ();
  const std::size_t base = memoryStats ().in_use;
  DeviceBuffer a;
  EXPECT_EQ (a.data (), nullptr);
  a.reserve (1000);
  void* p = a.data ();
  ASSERT_NE (p, nullptr);
  a.reserve (500); // never shrinks
  EXPECT_EQ (a.data (), p);
  EXPECT_EQ (a.bytes (), 1000u);
  a.reserve (2000);
  EXPECT_EQ (a.bytes (), 2000u);
  EXPECT_EQ (memoryStats ().in_use, base + 2000);
  DeviceBuffer b (std::move (a));
  EXPECT_EQ (a.data (), nullptr);
  EXPECT_EQ (b.bytes (), 2000u);
  DeviceBuffer c (64);
  c = std::move (b);
  EXPECT_EQ (c.bytes (), 2000u);
  EXPECT_EQ (memoryStats ().in_use, base + 2000);
  c.release ();
  EXPECT_EQ (memoryStats ().in_use, base);
}
