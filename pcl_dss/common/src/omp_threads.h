/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Private to pcl_dss_common: the thread count of an options struct's `threads` field. Not installed.
 */
#pragma once

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl {
namespace dss {
namespace detail {

/** \brief OpenMP threads for \a threads (<= 0: all cores); 1 without OpenMP. */
inline int
ompThreads (int threads)
{
#ifdef _OPENMP
  return threads > 0 ? threads : omp_get_max_threads ();
#else
  (void)threads;
  return 1;
#endif
}

} // namespace detail
} // namespace dss
} // namespace pcl
