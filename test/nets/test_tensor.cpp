/*
 * pcl_dss: Tensor (shapes, shared storage, lazy allocation, views, dtype conversion) and the half / bfloat16
 * conversions (exhaustive over all 16-bit patterns, nearest-even rounding checked against neighbours in float64).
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

/** Value of a binary16 pattern computed from its fields in float64 (independent of halfToFloat). */
double
halfValue (std::uint16_t h)
{
  const int s = h >> 15, e = (h >> 10) & 31, m = h & 1023;
  double v;
  if (e == 0)
    v = std::ldexp (m, -24);
  else if (e == 31)
    v = m ? std::numeric_limits<double>::quiet_NaN () : std::numeric_limits<double>::infinity ();
  else
    v = std::ldexp (1024 + m, e - 25);
  return s ? -v : v;
}

TEST (Half, AllPatternsRoundTrip)
{
  for (std::uint32_t i = 0; i < 65536; ++i) {
    const auto h = static_cast<std::uint16_t> (i);
    const float f = halfToFloat (h);
    const double v = halfValue (h);
    if (std::isnan (v)) {
      EXPECT_TRUE (std::isnan (f));
      EXPECT_TRUE (std::isnan (halfToFloat (floatToHalf (f))));
      continue;
    }
    ASSERT_EQ (static_cast<double> (f), v) << i;
    ASSERT_EQ (floatToHalf (f), h) << i;
  }
}

TEST (Half, RoundsToNearestEven)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  std::uniform_int_distribution<std::uint32_t> bits;
  std::uniform_real_distribution<double> mag (-30, 17);
  for (int t = 0; t < 200000; ++t) {
    float f;
    if (t % 2) {
      const std::uint32_t u = bits (rng);
      std::memcpy (&f, &u, 4);
    }
    else
      f = static_cast<float> (std::pow (2.0, mag (rng)) * (t % 4 == 0 ? -1 : 1));
    if (std::isnan (f))
      continue;
    const std::uint16_t h = floatToHalf (f);
    const double v = halfValue (h);
    if (std::abs (static_cast<double> (f)) >= 65520.0) {
      EXPECT_TRUE (std::isinf (v)) << f;
      continue;
    }
    // no other finite half is closer; at a tie the mantissa is even
    const double err = std::abs (v - f);
    for (int d : {-1, 1}) {
      const auto n = static_cast<std::uint16_t> (h + d);
      if ((n & 0x7c00) == 0x7c00 || ((h ^ n) & 0x8000))
        continue;
      const double en = std::abs (halfValue (n) - f);
      ASSERT_LE (err, en) << f;
      if (err == en) {
        ASSERT_EQ (h & 1, 0) << f;
      }
    }
  }
}

TEST (BFloat16, RoundTripAndNearestEven)
{
  for (std::uint32_t i = 0; i < 65536; ++i) {
    const auto b = static_cast<std::uint16_t> (i);
    const float f = bfloat16ToFloat (b);
    std::uint32_t u;
    std::memcpy (&u, &f, 4);
    ASSERT_EQ (u, i << 16);
    if (!std::isnan (f)) {
      ASSERT_EQ (floatToBFloat16 (f), b);
    }
    else {
      ASSERT_TRUE (std::isnan (bfloat16ToFloat (floatToBFloat16 (f))));
    }
  }
  std::mt19937_64 rng (pcl::dss::test::testSeed () + 1);
  std::uniform_int_distribution<std::uint32_t> bits;
  for (int t = 0; t < 100000; ++t) {
    const std::uint32_t u = bits (rng);
    float f;
    std::memcpy (&f, &u, 4);
    if (!std::isfinite (f) || std::abs (f) > 3.3e38f)
      continue;
    const std::uint16_t b = floatToBFloat16 (f);
    const double err = std::abs (static_cast<double> (bfloat16ToFloat (b)) - f);
    for (int d : {-1, 1}) {
      const auto n = static_cast<std::uint16_t> (b + d);
      if (((n >> 7) & 0xff) == 0xff || ((b ^ n) & 0x8000))
        continue;
      const double en = std::abs (static_cast<double> (bfloat16ToFloat (n)) - f);
      ASSERT_LE (err, en) << f;
      if (err == en) {
        ASSERT_EQ (b & 1, 0) << f;
      }
    }
  }
}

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
