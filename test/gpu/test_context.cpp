/*
 * pcl_dss: tests of pcl/dss/gpu/context.h and device.h (the device tests skip without a GPU).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/gpu/device.h>

#include <cuda_runtime_api.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

using namespace pcl::dss;
using namespace pcl::dss::gpu;

#define SKIP_WITHOUT_GPU()                                                                                             \
  if (!deviceAvailable ())                                                                                             \
  GTEST_SKIP () << "no CUDA device"

TEST (GpuDevice, ProbeIsConsistent)
{
  EXPECT_EQ (deviceAvailable (), deviceCount () > 0);
  EXPECT_THROW (deviceProperties (deviceCount ()), InvalidInput);
  EXPECT_THROW (deviceProperties (-1), InvalidInput);
}

TEST (GpuContext, MissingDeviceIsInvalidInput)
{
  ContextOptions o;
  o.device = deviceCount (); // one past the last
  try {
    (void)Context::create (o);
    FAIL () << "a context on a missing device was created";
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("no CUDA device"), std::string::npos) << e.what ();
  }
}

TEST (GpuContext, CheckCudaNamesTheCallAndTheError)
{
  EXPECT_NO_THROW (checkCuda (cudaSuccess, "here", "nothing"));
  try {
    checkCuda (cudaErrorInvalidValue, "pcl::dss::test", "cudaMemcpy(x)");
    FAIL ();
  } catch (const CudaError& e) {
    const std::string m = e.what ();
    EXPECT_NE (m.find ("[pcl::dss::test] cudaMemcpy(x)"), std::string::npos) << m;
    EXPECT_NE (m.find ("cudaErrorInvalidValue"), std::string::npos) << m;
    EXPECT_EQ (e.code (), static_cast<int> (cudaErrorInvalidValue));
  }
}

TEST (GpuContext, OwnsItsStreamAndHandles)
{
  SKIP_WITHOUT_GPU ();
  const DeviceProperties p = deviceProperties (0);
  EXPECT_FALSE (p.name.empty ());
  EXPECT_GT (p.total_memory, 0u);
  auto a = Context::create ();
  auto b = Context::create ();
  ASSERT_NE (a->stream (), nullptr);
  EXPECT_NE (a->stream (), b->stream ());
  EXPECT_NE (a->cudnn (), nullptr);
  EXPECT_EQ (a->cudnn (), a->cudnn ()); // created once
  EXPECT_NE (a->cudnn (), b->cudnn ());
  EXPECT_NE (a->cublasLt (), nullptr);
  EXPECT_EQ (a->cublasLt (), a->cublasLt ());
  EXPECT_EQ (b->cublasLt (), a->cublasLt ()); // one per device and process (see Context::cublasLt)
}

TEST (GpuContext, WorkspacesGrowOnlyAndAreReleased)
{
  SKIP_WITHOUT_GPU ();
  auto c = Context::create ();
  EXPECT_EQ (c->workspaceBytes (), 0u);
  void* w = c->workspace (1 << 20, 1);
  ASSERT_NE (w, nullptr);
  EXPECT_EQ (c->workspace (1000, 1), w); // a smaller request keeps the buffer
  EXPECT_EQ (c->workspace (0, 1), w);
  void* other = c->workspace (4096, 2);
  EXPECT_NE (other, w);
  EXPECT_EQ (c->workspaceBytes (), (1u << 20) + 4096u);
  void* bigger = c->workspace (4 << 20, 1);
  ASSERT_NE (bigger, nullptr);
  EXPECT_EQ (c->workspaceBytes (), (4u << 20) + 4096u);
  c->releaseWorkspaces ();
  EXPECT_EQ (c->workspaceBytes (), 0u);
  EXPECT_THROW (c->workspace (16, Context::kWorkspaceSlots), InvalidInput);
  EXPECT_THROW (c->workspace (16, -1), InvalidInput);
}

namespace {
struct Counter
{
  int value = 0;
  static int live;
  Counter () { ++live; }
  ~Counter () { --live; }
};
int Counter::live = 0;
} // namespace

TEST (GpuContext, StateIsPerContextAndDiesWithIt)
{
  SKIP_WITHOUT_GPU ();
  {
    auto a = Context::create ();
    auto b = Context::create ();
    a->state<Counter> ().value = 7;
    EXPECT_EQ (a->state<Counter> ().value, 7); // the same instance
    EXPECT_EQ (b->state<Counter> ().value, 0); // another context's own
    EXPECT_EQ (Counter::live, 2);
  }
  EXPECT_EQ (Counter::live, 0);
}

TEST (GpuContext, WaitForOrdersWorkAcrossContexts)
{
  SKIP_WITHOUT_GPU ();
  auto producer = Context::create ();
  auto consumer = Context::create ();
  const std::size_t n = std::size_t (64) << 20; // large enough that the copy cannot finish before the wait
  std::mt19937 rng (42);
  for (int round = 0; round < 4; ++round) {
    const int value = 1 + static_cast<int> (rng () % 200);
    void* buf = producer->workspace (n, 0);
    void* dst = consumer->workspace (n, 0);
    checkCuda (cudaMemsetAsync (buf, 0, n, consumer->stream ()), "test", "memset");
    consumer->synchronize ("test");
    checkCuda (cudaMemsetAsync (buf, value, n, producer->stream ()), "test", "memset");
    consumer->waitFor (*producer);
    checkCuda (cudaMemcpyAsync (dst, buf, n, cudaMemcpyDeviceToDevice, consumer->stream ()), "test", "copy");
    std::vector<unsigned char> host (n);
    checkCuda (cudaMemcpyAsync (host.data (), dst, n, cudaMemcpyDeviceToHost, consumer->stream ()), "test", "copy");
    consumer->synchronize ("test");
    std::size_t wrong = 0;
    for (unsigned char v : host)
      wrong += v != value;
    EXPECT_EQ (wrong, 0u) << "round " << round;
  }
}
