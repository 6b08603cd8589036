/*
 * pcl_dss: tests of pcl/dss/segmentation/selective_search_core.h (the PCL-free core of 3D Selective Search): the
 * hole filling and plane growing the PCL layer calls, the input checks.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/segmentation/selective_search_core.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace pcl::dss;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN ();

/** A w x h grid of points on the plane z = depth (camera-like frame: z forward), x, y from the pixel. */
std::vector<float>
planeGrid (int w, int h, float depth)
{
  std::vector<float> xyz (3 * static_cast<std::size_t> (w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float* p = xyz.data () + 3 * (static_cast<std::size_t> (v) * w + u);
      p[0] = 0.01f * u;
      p[1] = 0.01f * v;
      p[2] = depth;
    }
  return xyz;
}

void
makeHole (std::vector<float>& xyz, int w, int u, int v)
{
  float* p = xyz.data () + 3 * (static_cast<std::size_t> (v) * w + u);
  p[0] = p[1] = p[2] = kNaN;
}

} // namespace

TEST (SelectiveSearchCore, FillSmallHolesTakesTheMeanOfTheWindow)
{
  const int w = 9, h = 7;
  std::vector<float> xyz = planeGrid (w, h, 2.f);
  makeHole (xyz, w, 4, 3);
  std::vector<float> filled = xyz;
  fillSmallHoles (xyz.data (), w, h, 1, filled.data ());
  const float* p = filled.data () + 3 * (3 * w + 4);
  // the mean of the 8 neighbours of (4, 3): the pixel's own position on the plane
  EXPECT_NEAR (p[0], 0.04f, 1e-6f);
  EXPECT_NEAR (p[1], 0.03f, 1e-6f);
  EXPECT_NEAR (p[2], 2.f, 1e-6f);
  // every other pixel is as it was
  for (std::size_t i = 0; i < xyz.size (); ++i) {
    if (i / 3 != static_cast<std::size_t> (3 * w + 4)) {
      EXPECT_EQ (filled[i], xyz[i]) << i;
    }
  }
}

TEST (SelectiveSearchCore, FillSmallHolesKeepsLargeHolesAndDepthEdges)
{
  const int w = 9, h = 7;
  std::vector<float> xyz = planeGrid (w, h, 2.f);
  // a 3 x 3 hole: its centre has no valid neighbour within radius 1
  for (int v = 2; v <= 4; ++v)
    for (int u = 3; u <= 5; ++u)
      makeHole (xyz, w, u, v);
  std::vector<float> filled = xyz;
  fillSmallHoles (xyz.data (), w, h, 1, filled.data ());
  EXPECT_TRUE (std::isnan (filled[3 * (3 * w + 4) + 2]));
  // a corner pixel of the hole has 5 valid pixels in its window (a third, 3, are needed): filled
  EXPECT_FALSE (std::isnan (filled[3 * (2 * w + 3) + 2]));
  // next to a depth edge only the points near the median depth count
  std::vector<float> edge = planeGrid (w, h, 2.f);
  for (int v = 0; v < h; ++v)
    for (int u = 5; u < w; ++u)
      edge[3 * (static_cast<std::size_t> (v) * w + u) + 2] = 4.f;
  makeHole (edge, w, 4, 3); // window: 5 points at 2 m (u = 3; u = 4 above and below), 3 at 4 m (u = 5)
  std::vector<float> out = edge;
  fillSmallHoles (edge.data (), w, h, 1, out.data ());
  EXPECT_NEAR (out[3 * (3 * w + 4) + 2], 2.f, 1e-6f);
  EXPECT_NEAR (out[3 * (3 * w + 4)], 0.034f, 1e-6f); // mean x of those at 2 m: (3 x 0.03 + 2 x 0.04) / 5
}

TEST (SelectiveSearchCore, GrowPlanesJoinsFittingNeighboursOnly)
{
  const int w = 10, h = 2;
  std::vector<float> xyz = planeGrid (w, h, 2.f);
  // pixels u >= 7 lie 10 cm off the plane z = 2, beyond 1.5 cm x max (1, depth^2) = 6.6 cm
  for (int v = 0; v < h; ++v)
    for (int u = 7; u < w; ++u)
      xyz[3 * (static_cast<std::size_t> (v) * w + u) + 2] = 2.1f;
  makeHole (xyz, w, 3, 0);
  std::vector<int> plane_of (static_cast<std::size_t> (w) * h, -1);
  plane_of[0] = 0; // the seed: pixel (0, 0)
  const std::vector<Eigen::Vector4f> planes{Eigen::Vector4f (0.f, 0.f, 1.f, -2.f)};
  // two steps: (1, 0), (0, 1), then (2, 0), (1, 1)
  std::vector<int> grown = plane_of;
  growPlanes (xyz.data (), w, h, planes, 2, 0.015f, grown);
  EXPECT_EQ (grown[1], 0);
  EXPECT_EQ (grown[w], 0);
  EXPECT_EQ (grown[2], 0);
  EXPECT_EQ (grown[w + 1], 0);
  EXPECT_EQ (grown[w + 2], -1); // three steps away
  // many steps: everything on the plane joins, not the hole and not the pixels off the plane
  grown = plane_of;
  growPlanes (xyz.data (), w, h, planes, 100, 0.015f, grown);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int expect = (u >= 7 || (u == 3 && v == 0)) ? -1 : 0;
      EXPECT_EQ (grown[static_cast<std::size_t> (v) * w + u], expect) << u << ", " << v;
    }
  // no steps, no planes: unchanged
  grown = plane_of;
  growPlanes (xyz.data (), w, h, planes, 0, 0.015f, grown);
  EXPECT_EQ (grown, plane_of);
  growPlanes (xyz.data (), w, h, {}, 5, 0.015f, grown);
  EXPECT_EQ (grown, plane_of);
}

TEST (SelectiveSearchCore, InputChecks)
{
  const int w = 20, h = 10;
  std::vector<float> xyz = planeGrid (w, h, 2.f);
  std::vector<std::uint8_t> rgb (xyz.size (), 100);
  SelectiveSearchFrame frame;
  frame.width = w;
  frame.height = h;
  frame.xyz = xyz.data ();
  frame.rgb = rgb.data ();
  SelectiveSearchParams params;
  params.min_valid_points = 10;
  EXPECT_EQ (validateSelectiveSearchInput (frame, 0.f, -1.f, params, "here"), static_cast<std::size_t> (w * h));
  auto expectError = [&] (const SelectiveSearchFrame& f, float yaw, const std::string& words) {
    try {
      validateSelectiveSearchInput (f, yaw, -1.f, params, "here");
      ADD_FAILURE () << "no error for " << words;
    } catch (const InvalidInput& e) {
      EXPECT_NE (std::string (e.what ()).find (words), std::string::npos) << e.what ();
      EXPECT_NE (std::string (e.what ()).find ("here"), std::string::npos) << e.what ();
    }
  };
  expectError (frame, kNaN, "finite");
  SelectiveSearchFrame row = frame;
  row.width = w * h;
  row.height = 1;
  expectError (row, 0.f, "not organised");
  SelectiveSearchFrame empty;
  expectError (empty, 0.f, "empty");
  SelectiveSearchFrame null_rgb = frame;
  null_rgb.rgb = nullptr;
  expectError (null_rgb, 0.f, "null");
  params.min_valid_points = w * h + 1;
  expectError (frame, 0.f, "finite points");
  // the core also checks that the planar segmentation belongs to the frame
  params.min_valid_points = 10;
  PlanarSegmentation planar;
  planar.plane_of.assign (5, -1);
  planar.cluster_of.assign (5, -1);
  EXPECT_THROW (selectiveSearch3D (frame, planar, 0.f, -1.f, params), InvalidInput);
}
