/*
 * pcl_dss: helpers for the RPN benchmarks on the CPU backend, shared by dss_bench (bench_nets.cpp) and
 * dss_bench_torch (the same network in libtorch, side by side). No google-benchmark here: dss_bench_torch does not
 * link it.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/tensor.h>

#include <sys/resource.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace dss_bench {

/** Threads for the big CPU benchmarks: $DSS_BENCH_THREADS, else 2 (the 2-core machine). */
inline int
benchThreads ()
{
  if (const char* e = std::getenv ("DSS_BENCH_THREADS"))
    return std::max (1, std::atoi (e));
  return 2;
}

/** Peak resident set of this process so far, in MiB. */
inline double
peakRssMiB ()
{
  rusage ru{};
  getrusage (RUSAGE_SELF, &ru);
  return static_cast<double> (ru.ru_maxrss) / 1024.0;
}

/** User + system CPU seconds of this process so far (all threads). */
inline double
cpuSeconds ()
{
  rusage ru{};
  getrusage (RUSAGE_SELF, &ru);
  return static_cast<double> (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double> (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/** \a n random TSDF-like values in [-1, 1] from \a seed (the same on every side of a comparison). */
inline std::vector<float>
randomValues (std::size_t n, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<float> u (-1.f, 1.f);
  std::vector<float> v (n);
  for (auto& x : v)
    x = u (rng);
  return v;
}

/** Fills \a t with randomValues (numel, seed). */
inline void
fillInput (pcl::dss::Tensor& t, unsigned seed)
{
  t.copyFrom (pcl::dss::Tensor::fromVector (t.shape (), randomValues (static_cast<std::size_t> (t.numel ()), seed)));
}

/** models/rpn_paper.json of this source tree. */
inline std::string
rpnPaperSpec ()
{
  return std::string (DSS_SOURCE_DIR) + "/models/rpn_paper.json";
}

} // namespace dss_bench
