/*
 * pcl_dss: the device-memory hooks (pcl/dss/nets/device_memory.h) as Tensor uses them: round trips, fills and
 * dtype conversions on the GPU must equal the host's conversions bit for bit. Skips without a GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/device_memory.h>
#include <pcl/dss/nets/tensor.h>

#include <cuda_runtime_api.h>
#include <gtest/gtest.h>

#include "dss_test_utils.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace pcl::dss;

namespace {

std::vector<float>
randomValues (std::size_t n, unsigned seed)
{
  std::mt19937 rng (seed);
  std::normal_distribution<float> nd (0.f, 3.f);
  std::vector<float> v (n);
  for (auto& x : v)
    x = nd (rng);
  // edge values: zero, negative zero, large, tiny, infinities, half overflow
  const float edge[] = {0.f, -0.f, 65504.f, 70000.f, 1e-8f, -1e-30f, std::numeric_limits<float>::infinity (),
                        -std::numeric_limits<float>::infinity (), 3.3895314e38f};
  for (std::size_t i = 0; i < sizeof (edge) / sizeof (edge[0]) && i < n; ++i)
    v[i] = edge[i];
  return v;
}

std::vector<std::uint16_t>
bits16 (const Tensor& t)
{
  Tensor h = t.to (Device::CPU);
  std::vector<std::uint16_t> b (static_cast<std::size_t> (h.numel ()));
  std::memcpy (b.data (), h.raw (), b.size () * 2);
  return b;
}

} // namespace

TEST (CudaDeviceMemory, AvailableMatchesRuntime)
{
  int n = 0;
  const bool rt = cudaGetDeviceCount (&n) == cudaSuccess && n > 0;
  (void)cudaGetLastError ();
  EXPECT_EQ (device::available (), rt);
}

TEST (CudaDeviceMemory, RoundTripAndDeviceCopy)
{
  DSS_SKIP_WITHOUT_GPU ();
  const auto v = randomValues (10007, pcl::dss::test::testSeed ());
  Tensor h = Tensor::fromVector ({10007}, v);
  Tensor d = h.to (Device::CUDA);
  EXPECT_EQ (d.device (), Device::CUDA);
  EXPECT_EQ (d.toVector (), v);
  Tensor d2 = d.clone (); // device -> device
  EXPECT_NE (d2.raw (), d.raw ());
  EXPECT_EQ (d2.toVector (), v);
  EXPECT_EQ (d2.to (Device::CPU).toVector (), v);
}

TEST (CudaDeviceMemory, CastsEqualHostConversion)
{
  DSS_SKIP_WITHOUT_GPU ();
  const auto v = randomValues (4099, pcl::dss::test::testSeed () + 1);
  Tensor h = Tensor::fromVector ({4099}, v);
  for (DType t : {DType::Float16, DType::BFloat16}) {
    SCOPED_TRACE (toString (t));
    const Tensor host16 = h.cast (t);
    const Tensor dev16 = h.to (Device::CUDA).cast (t);
    EXPECT_EQ (dev16.device (), Device::CUDA);
    EXPECT_EQ (bits16 (dev16), bits16 (host16)); // round to nearest even on both
    // back to float32 on the device: exact
    EXPECT_EQ (dev16.cast (DType::Float32).toVector (), host16.cast (DType::Float32).toVector ());
    // 16 -> 16 bit across formats
    const DType other = t == DType::Float16 ? DType::BFloat16 : DType::Float16;
    EXPECT_EQ (bits16 (dev16.cast (other)), bits16 (host16.cast (other)));
  }
}

TEST (CudaDeviceMemory, FillAndZero)
{
  DSS_SKIP_WITHOUT_GPU ();
  for (DType t : {DType::Float32, DType::Float16, DType::BFloat16}) {
    Tensor d ({3, 1001}, t, Device::CUDA);
    d.fill (-2.5f);
    for (float x : d.toVector ())
      ASSERT_EQ (x, -2.5f);
    d.fill (0.1f);
    const float want = Tensor::fromVector ({1}, {0.1f}).cast (t).toVector ()[0];
    for (float x : d.toVector ())
      ASSERT_EQ (x, want);
    d.zero ();
    for (float x : d.toVector ())
      ASSERT_EQ (x, 0.f);
  }
}

TEST (CudaDeviceMemory, HugeAllocationFailsCleanly)
{
  DSS_SKIP_WITHOUT_GPU ();
  EXPECT_THROW (device::allocate (std::size_t (1) << 52), Exception);
  void* p = device::allocate (256);
  EXPECT_NE (p, nullptr);
  device::free (p);
  device::free (nullptr);
}
