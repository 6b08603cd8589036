/*
 * pcl_dss: helpers of the post-processing tests (test_class_size_stats, test_detection_postprocess).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/classes.h>

#include "common_test_utils.h"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <string>

namespace pcl {
namespace dss {
namespace test {

/** Expects \a f to throw \a E with \a needle in its message. */
template <typename E, typename F>
inline void
expectThrowContains (F f, const std::string& needle)
{
  try {
    f ();
    ADD_FAILURE () << "no exception, expected one with: " << needle;
  } catch (const E& e) {
    EXPECT_NE (std::string (e.what ()).find (needle), std::string::npos) << e.what ();
  }
}

/** Size features written out from the half sizes directly. */
inline std::array<double, 5>
referenceFeatures (const OrientedBox3D& b)
{
  const double a = 2.0 * b.half_size.x (), c = 2.0 * b.half_size.y (), h = 2.0 * b.half_size.z ();
  const double l = a > c ? a : c, s = a > c ? c : a;
  return {l, s, h, s / l, h / l};
}

/** \a per_class random boxes of every label 1..19. */
inline OrientedBox3DVector
trainingBoxes (std::mt19937& rng, int per_class)
{
  OrientedBox3DVector v;
  for (int c = 1; c <= kNumClasses; ++c)
    for (int i = 0; i < per_class; ++i) {
      OrientedBox3D b = randomBox (rng, 2.f, 1.f, 0.1f, 0.7f);
      b.label = c;
      v.push_back (b);
    }
  return v;
}

} // namespace test
} // namespace dss
} // namespace pcl
