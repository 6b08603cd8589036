/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_synthetic: a small, fully specified random generator. std::uniform_real_distribution and
// std::normal_distribution are implementation-defined, so a scene drawn through them could differ between
// standard libraries; this one is bit-exact everywhere (xoshiro256** seeded by splitmix64, 24/53-bit
// mantissas).
//
// Callers: never take two draws among the arguments of one call or the operands of one expression
// (f (rng.uniform (), rng.uniform ()), make () + rng.uniform ()): C++ leaves their order to the compiler, and the
// scenes would differ between GCC and clang. Draw into named locals first (test_synthetic's
// SameScenesUnderEveryCompiler checks it).

#include <cmath>
#include <cstdint>

namespace pcl {
namespace dss {
namespace synth_detail {

/** \brief splitmix64 finaliser: a good 64-bit mix. */
inline std::uint64_t
mix64 (std::uint64_t z)
{
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/** \brief Hash of two keys (order matters). */
inline std::uint64_t
hash64 (std::uint64_t a, std::uint64_t b)
{
  return mix64 (mix64 (a) ^ (b * 0xd6e8feb86659fd93ull + 0x632be59bd9b4e019ull));
}

/** \brief Uniform float in [0, 1) from a hash. */
inline float
hashUniform (std::uint64_t h)
{
  return static_cast<float> (h >> 40) * (1.f / 16777216.f);
}

/** \brief xoshiro256** with helpers. */
class Rng
{
public:
  explicit Rng (std::uint64_t seed)
  {
    std::uint64_t x = seed;
    for (auto& v : s_) {
      x += 0x9e3779b97f4a7c15ull;
      v = mix64 (x);
    }
  }

  std::uint64_t
  next ()
  {
    const std::uint64_t result = rotl (s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl (s_[3], 45);
    return result;
  }

  /** \brief Uniform in [0, 1). */
  double
  uniform ()
  {
    return static_cast<double> (next () >> 11) * (1.0 / 9007199254740992.0);
  }

  /** \brief Uniform in [a, b). */
  float
  uniform (float a, float b)
  {
    return a + static_cast<float> (uniform ()) * (b - a);
  }

  /** \brief Uniform integer in [lo, hi] (inclusive). */
  int
  uniformInt (int lo, int hi)
  {
    if (hi <= lo)
      return lo;
    const std::uint64_t n = static_cast<std::uint64_t> (hi - lo) + 1u;
    return lo + static_cast<int> (next () % n);
  }

  /** \brief True with probability \a p. */
  bool
  bernoulli (double p)
  {
    return uniform () < p;
  }

  /** \brief Standard normal (Box-Muller, one value per call). */
  float
  normal ()
  {
    double u1 = uniform ();
    if (u1 < 1e-300)
      u1 = 1e-300;
    const double u2 = uniform ();
    return static_cast<float> (std::sqrt (-2.0 * std::log (u1)) * std::cos (6.283185307179586 * u2));
  }

  /** \brief Normal with mean \a m and deviation \a s, clipped to m +- 2.5 s. */
  float
  normal (float m, float s)
  {
    float z = normal ();
    z = z < -2.5f ? -2.5f : (z > 2.5f ? 2.5f : z);
    return m + s * z;
  }

  /** \brief Index drawn with probability proportional to \a w[i] (n entries, sum > 0). */
  template <typename Container>
  int
  pick (const Container& w)
  {
    double sum = 0.0;
    for (auto v : w)
      sum += v;
    double r = uniform () * sum;
    int i = 0;
    for (auto v : w) {
      if (r < v)
        return i;
      r -= v;
      ++i;
    }
    return i - 1;
  }

private:
  static std::uint64_t
  rotl (std::uint64_t x, int k)
  {
    return (x << k) | (x >> (64 - k));
  }
  std::uint64_t s_[4];
};

} // namespace synth_detail
} // namespace dss
} // namespace pcl
