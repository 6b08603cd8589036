/*
 * pcl_dss: tests of pcl/dss/common/frame.h.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/frame.h>

#include <gtest/gtest.h>

#include <set>

using namespace pcl::dss;

// DESIGN.md: x in [-2.6, 2.6], y in [0.4, 5.6], z in [-1.5, 1.0] at 2.5 cm -> 208 x 208 x 100.
TEST (VoxelGrid, SceneDefaultCoversThePaperVolume)
{
  const VoxelGrid g = VoxelGrid::sceneDefault ();
  EXPECT_TRUE (g.isValid ());
  EXPECT_EQ (g.dims, Eigen::Vector3i (208, 208, 100));
  EXPECT_EQ (g.numVoxels (), 208u * 208u * 100u);
  const Eigen::Vector3f hi = g.origin + g.voxel_size * g.dims.cast<float> ();
  EXPECT_TRUE (g.origin.isApprox (Eigen::Vector3f (-2.6f, 0.4f, -1.5f)));
  EXPECT_TRUE (hi.isApprox (Eigen::Vector3f (2.6f, 5.6f, 1.0f), 1e-5f));
  EXPECT_TRUE (g.center (0, 0, 0).isApprox (g.origin + Eigen::Vector3f::Constant (0.0125f)));
}

TEST (VoxelGrid, IndexIsZFastestAndBijective)
{
  VoxelGrid g;
  g.dims = Eigen::Vector3i (3, 4, 5);
  std::set<std::size_t> seen;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 5; ++k) {
        const std::size_t idx = g.index (i, j, k);
        EXPECT_LT (idx, g.numVoxels ());
        seen.insert (idx);
        if (k + 1 < 5) {
          EXPECT_EQ (g.index (i, j, k + 1), idx + 1);
        }
      }
  EXPECT_EQ (seen.size (), g.numVoxels ());
  EXPECT_EQ (g.index (1, 0, 0), 20u);
  EXPECT_FALSE (VoxelGrid ().isValid ()); // zero dims
  g.voxel_size = 0.f;
  EXPECT_FALSE (g.isValid ());
}

TEST (RGBDFrame, DepthAtAndColorRegistration)
{
  RGBDFrame f;
  f.camera.width = 4;
  f.camera.height = 3;
  f.depth.resize (12);
  for (int i = 0; i < 12; ++i)
    f.depth[i] = static_cast<float> (i);
  EXPECT_EQ (f.depthAt (1, 2), 9.f);
  EXPECT_EQ (f.depthAt (3, 0), 3.f);
  EXPECT_FALSE (f.colorRegistered ());
  f.color_width = 4;
  f.color_height = 3;
  f.rgb.assign (36, 0);
  EXPECT_TRUE (f.colorRegistered ());
  f.color_width = 8;
  EXPECT_FALSE (f.colorRegistered ());
}
