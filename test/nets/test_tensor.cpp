/*
 * pcl_dss: Tensor (shapes, shared storage, lazy allocation, views, dtype conversion). The half / bfloat16
 * conversions themselves are tested in test/common/test_half.cpp.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/device_memory.h>
#include <pcl/dss/nets/tensor.h>

#include <gtest/gtest.h>

#include <dss_test_utils.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {

TEST (Tensor, ShapesAndTypes)
{
  Tensor e;
  EXPECT_TRUE (e.empty ());
  EXPECT_EQ (e.numel (), 0);
  EXPECT_EQ (e.raw (), nullptr);
  Tensor t ({2, 3, 4});
  EXPECT_EQ (t.numel (), 24);
  EXPECT_EQ (t.bytes (), 96u);
  EXPECT_EQ (t.rank (), 3);
  EXPECT_EQ (t.dim (-1), 4);
  EXPECT_THROW (t.dim (3), InvalidInput);
  EXPECT_FALSE (t.allocated ()); // lazy
  EXPECT_NE (t.data<float> (), nullptr);
  EXPECT_TRUE (t.allocated ());
  EXPECT_EQ (reinterpret_cast<std::uintptr_t> (t.raw ()) % 64, 0u);
  EXPECT_THROW (t.data<std::uint16_t> (), InvalidInput);
  Tensor h ({5}, DType::Float16);
  EXPECT_EQ (h.bytes (), 10u);
  EXPECT_THROW (h.data<float> (), InvalidInput);
  EXPECT_NE (h.data<std::uint16_t> (), nullptr);
  EXPECT_THROW (Tensor ({2, -1}), InvalidInput);
  EXPECT_THROW (Tensor ({1ll << 40, 1ll << 40}), InvalidInput);
  EXPECT_EQ (shapeToString ({1, 3, 208}), "[1, 3, 208]");
  EXPECT_EQ (t.toString (), "[2, 3, 4] float32 cpu");
  EXPECT_EQ (dtypeSize (DType::BFloat16), 2u);
  EXPECT_STREQ (toString (DType::Float16), "float16");
  EXPECT_STREQ (toString (Device::CUDA), "cuda");
}

TEST (Tensor, SharedStorageCloneViewResize)
{
  Tensor a = Tensor::fromVector ({2, 3}, {1, 2, 3, 4, 5, 6});
  Tensor b = a; // shallow
  b.data<float> ()[0] = 9;
  EXPECT_EQ (a.data<float> ()[0], 9);
  Tensor c = a.clone (); // deep
  c.data<float> ()[1] = -1;
  EXPECT_EQ (a.data<float> ()[1], 2);
  Tensor v = a.view ({3, 2});
  EXPECT_EQ (v.shape (), (Shape{3, 2}));
  EXPECT_EQ (v.raw (), a.raw ());
  EXPECT_THROW (a.view ({4}), InvalidInput);
  const void* p = a.raw ();
  a.resize ({3}); // smaller: keeps the storage
  EXPECT_EQ (a.raw (), p);
  a.resize ({100}); // larger: reallocated lazily
  EXPECT_FALSE (a.allocated ());
  EXPECT_NE (a.raw (), nullptr);
  a.release ();
  EXPECT_FALSE (a.allocated ());
  EXPECT_EQ (a.numel (), 100);
  EXPECT_THROW (a.setStorage (std::make_shared<Storage> (8, Device::CPU)), InvalidInput); // too small
  auto big = std::make_shared<Storage> (1024, Device::CPU);
  a.setStorage (big);
  EXPECT_EQ (a.raw (), big->ptr ());
  EXPECT_THROW (Tensor::fromVector ({2, 2}, {1, 2, 3}), InvalidInput);
}

TEST (Tensor, FillZeroCopyFromAndCasts)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 2);
  std::normal_distribution<float> nd (0, 100);
  std::vector<float> vals (1000);
  for (auto& x : vals)
    x = nd (rng);
  const Tensor f = Tensor::fromVector ({10, 100}, vals);
  for (DType d : {DType::Float16, DType::BFloat16}) {
    const Tensor h = f.cast (d);
    EXPECT_EQ (h.dtype (), d);
    EXPECT_EQ (h.shape (), f.shape ());
    const auto back = h.toVector ();
    const std::uint16_t* raw = h.data<std::uint16_t> ();
    for (std::size_t i = 0; i < vals.size (); ++i) {
      const std::uint16_t want = d == DType::Float16 ? floatToHalf (vals[i]) : floatToBFloat16 (vals[i]);
      ASSERT_EQ (raw[i], want);
      ASSERT_EQ (back[i], d == DType::Float16 ? halfToFloat (want) : bfloat16ToFloat (want));
    }
    // 16 -> 16 conversion goes through float
    const Tensor o = h.cast (d == DType::Float16 ? DType::BFloat16 : DType::Float16);
    const auto ov = o.toVector ();
    for (std::size_t i = 0; i < vals.size (); ++i) {
      const float x = back[i];
      ASSERT_EQ (ov[i], d == DType::Float16 ? bfloat16ToFloat (floatToBFloat16 (x)) : halfToFloat (floatToHalf (x)));
    }
  }
  Tensor g ({1000});
  g.copyFrom (f); // shapes may differ, numel must match
  EXPECT_EQ (g.toVector (), vals);
  Tensor wrong ({999});
  EXPECT_THROW (wrong.copyFrom (f), InvalidInput);
  g.fill (2.5f);
  for (float x : g.toVector ())
    ASSERT_EQ (x, 2.5f);
  Tensor hz ({7}, DType::Float16);
  hz.fill (1.f / 3.f);
  for (float x : hz.toVector ())
    ASSERT_EQ (x, halfToFloat (floatToHalf (1.f / 3.f)));
  hz.zero ();
  for (float x : hz.toVector ())
    ASSERT_EQ (x, 0.f);
  const Tensor z = Tensor::zeros ({3, 3}, DType::BFloat16);
  for (float x : z.toVector ())
    ASSERT_EQ (x, 0.f);
  EXPECT_EQ (f.to (Device::CPU).raw (), f.raw ()); // same device: shallow
}

TEST (Tensor, CudaWithoutCudaThrowsCleanly)
{
  if (device::available ())
    GTEST_SKIP () << "a CUDA device is present (covered by test_nets_cuda)";
  Tensor t ({4}, DType::Float32, Device::CUDA);
  EXPECT_THROW (t.raw (), InvalidInput);
  const Tensor h = Tensor::fromVector ({4}, {1, 2, 3, 4});
  EXPECT_THROW (h.to (Device::CUDA), InvalidInput);
  try {
    t.zero ();
    FAIL ();
  }
  catch (const InvalidInput& e) {
    // built without CUDA: "... without CUDA"; built with CUDA on a machine without a GPU: "... no CUDA device ..."
    const std::string m = e.what ();
    EXPECT_TRUE (m.find ("without CUDA") != std::string::npos || m.find ("no CUDA device") != std::string::npos) << m;
  }
}

} // namespace
