/*
 * pcl_dss: shared helpers of the test suites.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

namespace pcl {
namespace dss {
namespace test {

/** \brief Folder with the real RGB-D samples: $DSS_TEST_DATA_DIR, else <source>/../shared/data. */
inline std::filesystem::path
dataDir ()
{
  if (const char* e = std::getenv ("DSS_TEST_DATA_DIR"))
    return e;
  return std::filesystem::path (DSS_SOURCE_DIR) / ".." / "shared" / "data";
}

/** \brief Skips the calling test (GTEST_SKIP) when the real-data path \a p does not exist, like every data test: a
 * checkout without ../shared/data runs the rest of the suite. */
#define DSS_SKIP_WITHOUT_DATA(p)                                                                                     \
  do {                                                                                                               \
    if (!std::filesystem::exists (p))                                                                                \
      GTEST_SKIP () << "no test data at " << (p);                                                                   \
  } while (0)

/** \brief The source tree (for models/ and fuzz corpora). */
inline std::filesystem::path
sourceDir ()
{
  return DSS_SOURCE_DIR;
}

/** \brief A fresh empty temporary folder for one test, removed by the caller or left in /tmp. */
inline std::filesystem::path
tempDir (const std::string& tag)
{
  static std::random_device rd;
  auto p = std::filesystem::temp_directory_path () / ("pcl_dss_" + tag + "_" + std::to_string (rd ()));
  std::filesystem::remove_all (p);
  std::filesystem::create_directories (p);
  return p;
}

/** \brief Seed for random tests: $DSS_TEST_SEED if set, else a fixed value (printed by tests on failure). */
inline unsigned
testSeed (unsigned fallback = 12345u)
{
  if (const char* e = std::getenv ("DSS_TEST_SEED"))
    return static_cast<unsigned> (std::strtoul (e, nullptr, 10));
  return fallback;
}

} // namespace test
} // namespace dss
} // namespace pcl

/** Skip a GPU test cleanly when no CUDA device is present (include <cuda_runtime_api.h> before using it). */
#define DSS_SKIP_WITHOUT_GPU()                                                                                     \
  do {                                                                                                             \
    int dss_ndev_ = 0;                                                                                             \
    if (cudaGetDeviceCount (&dss_ndev_) != cudaSuccess || dss_ndev_ == 0) {                                        \
      (void)cudaGetLastError ();                                                                                   \
      GTEST_SKIP () << "no CUDA device";                                                                           \
    }                                                                                                              \
  } while (0)
