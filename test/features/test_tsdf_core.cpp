/*
 * pcl_dss: tests of the CPU TSDF core (pcl/dss/features/tsdf_core.h) against a float64 brute-force reference.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tsdf_test_utils.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_core.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pcl::dss;
using namespace pcl::dss::test;

namespace {

/** Brute force over every point (float64) for every voxel of every grid; returns the number of voxels checked. */
std::size_t
compareBruteForce (const SyntheticFrame& s, const TSDFVolume& vol, std::size_t& ambiguous, std::size_t& near)
{
  const TSDFFrame f = s.frame ();
  const std::vector<double> depth = refDepth (f);
  std::vector<Eigen::Vector3d> P;
  std::vector<int> pix;
  for (std::size_t i = 0; i < f.numPixels (); ++i) {
    const Eigen::Vector3f p (s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]);
    if (p.allFinite ()) {
      P.push_back (p.cast<double> ());
      pix.push_back (static_cast<int> (i));
    }
  }
  std::size_t checked = 0;
  ambiguous = near = 0;
  const bool projective = vol.encoding == TSDFEncoding::PROJECTIVE_DIRECTIONAL;
  for (std::size_t g = 0; g < vol.numGrids (); ++g) {
    const TSDFGrid& gr = vol.grids[g];
    const double mu = vol.truncation * static_cast<double> (gr.voxel_size.maxCoeff ());
    for (int i = 0; i < vol.dims.x (); ++i)
      for (int j = 0; j < vol.dims.y (); ++j)
        for (int k = 0; k < vol.dims.z (); ++k) {
          const Eigen::Vector3d v = refCenter (gr, i, j, k);
          VoxelRef r;
          refSign (v, f, depth, r);
          if (projective) {
            if (r.pixel >= 0 && depth[r.pixel] > 0) {
              const Eigen::Vector3d q (s.points[3 * r.pixel], s.points[3 * r.pixel + 1], s.points[3 * r.pixel + 2]);
              r.dmin = (q - v).norm ();
              r.candidates.push_back (q);
            }
            if (r.sign_ambiguous) // the pixel itself may differ
              r.ambiguous = true;
          } else {
            std::vector<double> d (P.size ());
            for (std::size_t p = 0; p < P.size (); ++p) {
              d[p] = (P[p] - v).norm ();
              r.dmin = std::min (r.dmin, d[p]);
            }
            for (std::size_t p = 0; p < P.size (); ++p)
              if (d[p] <= r.dmin + 1e-6)
                r.candidates.push_back (P[p]);
          }
          if (std::abs (r.dmin - mu) < 1e-6)
            r.ambiguous = true;
          if (r.ambiguous) {
            ++ambiguous;
            continue;
          }
          if (r.dmin <= mu)
            ++near;
          auto colour = [&] (const Eigen::Vector3d& q) {
            for (std::size_t p = 0; p < P.size (); ++p)
              if (P[p] == q)
                return Eigen::Vector3d (s.rgb[3 * pix[p]] / 255.0, s.rgb[3 * pix[p] + 1] / 255.0,
                                        s.rgb[3 * pix[p] + 2] / 255.0);
            return Eigen::Vector3d (-1, -1, -1);
          };
          const std::string err = checkVoxel (vol, g, i, j, k, r, mu, 1e-5, colour);
          EXPECT_TRUE (err.empty ()) << "grid " << g << " voxel (" << i << "," << j << "," << k << "): " << err;
          if (!err.empty ())
            return checked;
          ++checked;
        }
  }
  return checked;
}

TSDFGridVector
sceneGridAround (const SyntheticFrame& s, const Eigen::Vector3i& dims, float voxel, float yaw)
{
  const auto b = pointBounds (s.points);
  VoxelGrid g;
  g.voxel_size = voxel;
  g.dims = dims;
  // centre the grid on the points' bounds, in the room frame
  const Eigen::Matrix3f Rroom = TSDFGrid::fromVoxelGrid (g, yaw).axes;
  const Eigen::Vector3f c = Rroom * (0.5f * (b.first + b.second));
  g.origin = c - 0.5f * voxel * dims.cast<float> ();
  return {TSDFGrid::fromVoxelGrid (g, yaw)};
}

} // namespace

class TSDFCoreEncodings : public ::testing::TestWithParam<TSDFEncoding>
{
};

TEST_P (TSDFCoreEncodings, SceneGridMatchesBruteForce)
{
  const unsigned seed = testSeed (101);
  const SyntheticFrame s = makeSyntheticFrame (48, 36, seed);
  std::mt19937 rng (seed);
  const float yaw = std::uniform_real_distribution<float> (-0.5f, 0.5f) (rng);
  const Eigen::Vector3i dims (28, 30, 18);
  const TSDFGridVector grids = sceneGridAround (s, dims, 0.12f, yaw); // coarse so the grid covers the frame
  TSDFOptions opt;
  opt.encoding = GetParam ();
  TSDFVolume vol;
  computeTSDF (s.frame (), grids, dims, opt, vol);
  ASSERT_EQ (vol.channels, numChannels (opt.encoding));
  ASSERT_EQ (vol.size (), vol.data.size ());
  std::size_t amb = 0, near = 0;
  const std::size_t checked = compareBruteForce (s, vol, amb, near);
  EXPECT_EQ (checked + amb, vol.voxelsPerGrid ()) << "seed " << seed;
  EXPECT_LT (amb, vol.voxelsPerGrid () / 200) << "too many voxels on a decision boundary";
  EXPECT_GT (near, vol.voxelsPerGrid () / 50) << "the test grid should cross the surfaces";
}

TEST_P (TSDFCoreEncodings, BoxGridsMatchBruteForce)
{
  const unsigned seed = testSeed (202);
  const SyntheticFrame s = makeSyntheticFrame (40, 30, seed);
  std::mt19937 rng (seed);
  const OrientedBox3DVector boxes = randomBoxes (s.points, 6, rng);
  const Eigen::Vector3i dims (12, 12, 12);
  TSDFOptions opt;
  opt.encoding = GetParam ();
  TSDFVolume vol;
  computeTSDF (s.frame (), gridsFromBoxes (boxes, 1.25f, dims), dims, opt, vol);
  ASSERT_EQ (vol.numGrids (), boxes.size ());
  std::size_t amb = 0, near = 0;
  const std::size_t checked = compareBruteForce (s, vol, amb, near);
  EXPECT_EQ (checked + amb, vol.numGrids () * vol.voxelsPerGrid ()) << "seed " << seed;
  EXPECT_GT (near, 0u);
}

INSTANTIATE_TEST_SUITE_P (All, TSDFCoreEncodings,
                          ::testing::Values (TSDFEncoding::DIRECTIONAL, TSDFEncoding::PROJECTIVE_DIRECTIONAL,
                                             TSDFEncoding::SINGLE, TSDFEncoding::DIRECTIONAL_RGB),
                          [] (const ::testing::TestParamInfo<TSDFEncoding>& i) { return encodingName (i.param); });

TEST (TSDFCore, HalfIsRoundedFloat)
{
  const SyntheticFrame s = makeSyntheticFrame (40, 30, testSeed (303));
  std::mt19937 rng (testSeed (303));
  const Eigen::Vector3i dims (10, 10, 10);
  const TSDFGridVector grids = gridsFromBoxes (randomBoxes (s.points, 4, rng), 1.25f, dims);
  TSDFOptions opt;
  TSDFVolume f32, f16;
  computeTSDF (s.frame (), grids, dims, opt, f32);
  opt.half = true;
  computeTSDF (s.frame (), grids, dims, opt, f16);
  ASSERT_TRUE (f16.half);
  ASSERT_EQ (f16.half_data.size (), f32.data.size ());
  for (std::size_t i = 0; i < f32.data.size (); ++i)
    ASSERT_EQ (f16.half_data[i], floatToHalf (f32.data[i])) << i;
}

TEST (TSDFCore, ThreadCountDoesNotChangeTheResult)
{
  const SyntheticFrame s = makeSyntheticFrame (40, 30, testSeed (404));
  std::mt19937 rng (testSeed (404));
  const Eigen::Vector3i dims (10, 10, 10);
  const TSDFGridVector grids = gridsFromBoxes (randomBoxes (s.points, 5, rng), 1.25f, dims);
  TSDFOptions opt;
  TSDFVolume a, b;
  opt.threads = 1;
  computeTSDF (s.frame (), grids, dims, opt, a);
  opt.threads = 2;
  computeTSDF (s.frame (), grids, dims, opt, b);
  EXPECT_EQ (a.data, b.data);
}

TEST (TSDFCore, CellSizeDoesNotChangeTheResult)
{
  // the cell grid only prunes the search: any cell edge gives the same nearest point, bit for bit (ties included:
  // lowest pixel index), for the scene grid and for boxes of mixed sizes
  const unsigned seed = testSeed (405);
  const SyntheticFrame s = makeSyntheticFrame (80, 60, seed);
  std::mt19937 rng (seed);
  const Eigen::Vector3i dims (12, 12, 12);
  const TSDFGridVector boxes = gridsFromBoxes (randomBoxes (s.points, 12, rng), 1.25f, dims);
  VoxelGrid vg;
  vg.voxel_size = 0.06f;
  vg.dims = Eigen::Vector3i (40, 40, 24);
  vg.origin = Eigen::Vector3f (-1.2f, 0.5f, -1.3f);
  const TSDFGridVector scene = {TSDFGrid::fromVoxelGrid (vg, 0.3f)};
  for (const TSDFEncoding enc : {TSDFEncoding::DIRECTIONAL_RGB}) { // distances and the nearest point's colour
    for (int which = 0; which < 2; ++which) {
      const TSDFGridVector& grids = which ? boxes : scene;
      const Eigen::Vector3i d = which ? dims : vg.dims;
      TSDFOptions opt;
      opt.encoding = enc;
      TSDFVolume ref;
      computeTSDF (s.frame (), grids, d, opt, ref);
      std::size_t near = 0;
      for (std::size_t i = 0; i < ref.size (); ++i)
        near += std::abs (ref.data[i]) < ref.truncation && std::abs (ref.data[i]) > 0.f;
      EXPECT_GT (near, 100u);
      for (const float f : {0.13f, 0.f, 0.5f, 1.7f, 4.f}) {
        opt.cell_fraction = f;
        TSDFVolume v;
        computeTSDF (s.frame (), grids, d, opt, v);
        EXPECT_EQ (v.data, ref.data) << "cell_fraction " << f << (which ? " boxes" : " scene") << " seed " << seed;
      }
    }
  }
  TSDFOptions bad;
  TSDFVolume v;
  for (const float f : {-0.5f, 0.01f, 5.f, std::numeric_limits<float>::quiet_NaN ()}) {
    bad.cell_fraction = f;
    EXPECT_THROW (computeTSDF (s.frame (), scene, vg.dims, bad, v), InvalidInput) << f;
  }
}

TEST (TSDFCore, WorkspaceReuseGivesTheFreshResult)
{
  // one workspace through calls of growing and shrinking size (frames, cell grids, encodings, boxes and scene grids):
  // each result equals a call with fresh scratch memory, bit for bit, and the first one matches the brute force
  const unsigned seed = testSeed (406);
  std::mt19937 rng (seed);
  const SyntheticFrame big = makeSyntheticFrame (64, 48, seed), small = makeSyntheticFrame (24, 18, seed + 1);
  // the big frame with every other pixel missing: the same cell grid, so stale offsets or points of the call before
  // would be found as nearest points
  const SyntheticFrame sparse = everyOtherPixelMissing (big);
  const Eigen::Vector3i bdims (10, 10, 10), sdims (28, 30, 18);
  TSDFWorkspace ws;
  EXPECT_EQ (ws.capacityBytes (), 0u);
  struct Call
  {
    const SyntheticFrame* s;
    TSDFGridVector grids;
    Eigen::Vector3i dims;
    TSDFEncoding enc;
    float cell_fraction;
  };
  const std::vector<Call> calls
      = {{&big, sceneGridAround (big, sdims, 0.12f, 0.2f), sdims, TSDFEncoding::DIRECTIONAL_RGB, 0.5f},
         {&sparse, sceneGridAround (big, sdims, 0.12f, 0.2f), sdims, TSDFEncoding::DIRECTIONAL_RGB, 0.5f},
         {&small, gridsFromBoxes (randomBoxes (small.points, 3, rng), 1.25f, bdims), bdims, TSDFEncoding::DIRECTIONAL,
          1.7f},
         {&big, gridsFromBoxes (randomBoxes (big.points, 7, rng), 1.25f, bdims), bdims, TSDFEncoding::SINGLE, 0.13f},
         {&small, sceneGridAround (small, sdims, 0.12f, -0.3f), sdims, TSDFEncoding::PROJECTIVE_DIRECTIONAL, 0.5f},
         {&small, sceneGridAround (small, sdims, 0.12f, -0.3f), sdims, TSDFEncoding::DIRECTIONAL, 0.5f}};
  for (std::size_t c = 0; c < calls.size (); ++c) {
    TSDFOptions opt;
    opt.encoding = calls[c].enc;
    opt.cell_fraction = calls[c].cell_fraction;
    TSDFVolume reused, fresh;
    computeTSDF (calls[c].s->frame (), calls[c].grids, calls[c].dims, opt, reused, ws);
    computeTSDF (calls[c].s->frame (), calls[c].grids, calls[c].dims, opt, fresh);
    EXPECT_EQ (reused.data, fresh.data) << "call " << c << " seed " << seed;
    if (c == 0) {
      std::size_t amb = 0, near = 0;
      EXPECT_EQ (compareBruteForce (*calls[c].s, reused, amb, near) + amb, reused.voxelsPerGrid ());
      EXPECT_GT (near, 0u);
    }
  }
  EXPECT_GT (ws.capacityBytes (), 0u);
  const TSDFWorkspace copy (ws); // scratch, not state
  EXPECT_EQ (copy.capacityBytes (), 0u);
  ws.release ();
  EXPECT_EQ (ws.capacityBytes (), 0u);
}

TEST (TSDFCore, WorkspaceDeviceContextIsNotCopied)
{
  // the CUDA overloads keep their context in the workspace: a copy must not share it (two threads would use the same
  // device buffers), a move takes it, release frees it
  TSDFWorkspace ws;
  EXPECT_FALSE (ws.deviceContext ());
  auto alive = std::make_shared<int> (7);
  ws.deviceContext () = alive;
  EXPECT_EQ (alive.use_count (), 2);
  TSDFWorkspace copy (ws);
  EXPECT_FALSE (copy.deviceContext ());
  copy = ws;
  EXPECT_FALSE (copy.deviceContext ());
  TSDFWorkspace moved (std::move (ws));
  EXPECT_EQ (moved.deviceContext ().get (), alive.get ());
  TSDFWorkspace assigned;
  assigned = std::move (moved);
  EXPECT_EQ (assigned.deviceContext ().get (), alive.get ());
  assigned.release ();
  EXPECT_FALSE (assigned.deviceContext ());
  EXPECT_EQ (alive.use_count (), 1);
}

TEST (TSDFCore, KnownGeometrySinglePoint)
{
  // one point straight ahead of the camera at 1 m; a voxel just in front of it and one just behind
  CameraModel cam (100.f, 100.f, 2.f, 2.f, 5, 5, 0.f);
  std::vector<float> pts (3 * 25, std::numeric_limits<float>::quiet_NaN ());
  // upright frame with Rtilt = I: camera (0, 0, 1) -> upright (0, 1, 0)
  pts[3 * 12] = 0.f, pts[3 * 12 + 1] = 1.f, pts[3 * 12 + 2] = 0.f;
  TSDFFrame f;
  f.points = pts.data ();
  f.camera = cam;
  f.world_to_camera = cam.cameraToUpright ().transpose ();
  TSDFGrid g;
  g.voxel_size.setConstant (0.01f);
  g.origin = Eigen::Vector3f (-0.005f, 0.98f, -0.005f); // voxel j: centre y = 0.985 + 0.01 j
  const Eigen::Vector3i dims (1, 4, 1);
  TSDFOptions opt;
  TSDFVolume vol;
  computeTSDF (f, {g}, dims, opt, vol);
  // j = 0: y 0.985, 1.5 voxels in front: (0, +1.5, 0)
  EXPECT_NEAR (vol.value (0, 1, 0, 0, 0), 1.5f, 1e-4f);
  EXPECT_NEAR (vol.value (0, 0, 0, 0, 0), 0.f, 1e-6f);
  // j = 1: 0.5 voxel in front
  EXPECT_NEAR (vol.value (0, 1, 0, 1, 0), 0.5f, 1e-4f);
  // j = 2: 0.5 voxel behind -> negative
  EXPECT_NEAR (vol.value (0, 1, 0, 2, 0), -0.5f, 1e-4f);
  // j = 3: 1.5 behind
  EXPECT_NEAR (vol.value (0, 1, 0, 3, 0), -1.5f, 1e-4f);
  // behind, x channel carries the sign on a zero magnitude: -0
  EXPECT_TRUE (std::signbit (vol.value (0, 0, 0, 3, 0)));
}

TEST (TSDFCore, EstimateCameraRecoversIntrinsics)
{
  SyntheticFrame s = makeSyntheticFrame (64, 48, testSeed (505), 0.05f);
  std::vector<float> cam (s.depth.size () * 3);
  depthToPoints (s.depth.data (), s.camera, PointFrame::CAMERA, cam.data ());
  const CameraModel c = estimateCameraFromOrganized (cam.data (), 64, 48);
  EXPECT_NEAR (c.fx, s.camera.fx, 1e-2f);
  EXPECT_NEAR (c.fy, s.camera.fy, 1e-2f);
  EXPECT_NEAR (c.cx - c.pixel_offset, s.camera.cx - s.camera.pixel_offset, 1e-2f);
  EXPECT_NEAR (c.cy - c.pixel_offset, s.camera.cy - s.camera.pixel_offset, 1e-2f);
  std::vector<float> nan (cam.size (), std::numeric_limits<float>::quiet_NaN ());
  EXPECT_THROW (estimateCameraFromOrganized (nan.data (), 64, 48), InvalidInput);
}

TEST (TSDFCore, InvalidInputsThrow)
{
  const SyntheticFrame s = makeSyntheticFrame (20, 15, 7);
  const Eigen::Vector3i dims (4, 4, 4);
  TSDFGrid ok;
  ok.origin = Eigen::Vector3f (0.f, 1.f, -1.f);
  TSDFOptions opt;
  TSDFVolume vol;
  EXPECT_NO_THROW (computeTSDF (s.frame (), {ok}, dims, opt, vol));

  // empty cloud (all NaN) and no points at all
  std::vector<float> nan (s.points.size (), std::numeric_limits<float>::quiet_NaN ());
  TSDFFrame f = s.frame ();
  f.points = nan.data ();
  EXPECT_THROW (computeTSDF (f, {ok}, dims, opt, vol), InvalidInput);
  f.points = nullptr;
  EXPECT_THROW (computeTSDF (f, {ok}, dims, opt, vol), InvalidInput);
  // bad camera
  f = s.frame ();
  f.camera.fx = 0.f;
  EXPECT_THROW (computeTSDF (f, {ok}, dims, opt, vol), InvalidInput);
  // no grids, bad dims, bad voxel size, NaN origin, far origin, non-orthonormal axes
  EXPECT_THROW (computeTSDF (s.frame (), {}, dims, opt, vol), InvalidInput);
  EXPECT_THROW (computeTSDF (s.frame (), {ok}, Eigen::Vector3i (0, 4, 4), opt, vol), InvalidInput);
  EXPECT_THROW (computeTSDF (s.frame (), {ok}, Eigen::Vector3i (4, -1, 4), opt, vol), InvalidInput);
  EXPECT_THROW (computeTSDF (s.frame (), {ok}, Eigen::Vector3i (4, 4, kMaxTSDFDim + 1), opt, vol), InvalidInput);
  TSDFGrid bad = ok;
  bad.voxel_size.y () = 0.f;
  EXPECT_THROW (computeTSDF (s.frame (), {bad}, dims, opt, vol), InvalidInput);
  bad = ok;
  bad.voxel_size.x () = -0.1f;
  EXPECT_THROW (computeTSDF (s.frame (), {bad}, dims, opt, vol), InvalidInput);
  bad = ok;
  bad.origin.z () = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (computeTSDF (s.frame (), {bad}, dims, opt, vol), InvalidInput);
  bad = ok;
  bad.origin.x () = 1e6f;
  EXPECT_THROW (computeTSDF (s.frame (), {bad}, dims, opt, vol), InvalidInput);
  bad = ok;
  bad.axes (0, 1) = 0.5f;
  EXPECT_THROW (computeTSDF (s.frame (), {bad}, dims, opt, vol), InvalidInput);
  // bad truncation; colour encoding without colour
  opt.truncation = 0.f;
  EXPECT_THROW (computeTSDF (s.frame (), {ok}, dims, opt, vol), InvalidInput);
  opt.truncation = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (computeTSDF (s.frame (), {ok}, dims, opt, vol), InvalidInput);
  opt = TSDFOptions ();
  opt.encoding = TSDFEncoding::DIRECTIONAL_RGB;
  f = s.frame ();
  f.rgb = nullptr;
  EXPECT_THROW (computeTSDF (f, {ok}, dims, opt, vol), InvalidInput);
  // the message names the problem
  try {
    computeTSDF (s.frame (), {bad}, dims, TSDFOptions (), vol);
    FAIL ();
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("pcl::dss::computeTSDF"), std::string::npos);
    EXPECT_NE (std::string (e.what ()).find ("grid 0"), std::string::npos);
  }
}

TEST (TSDFCore, InvalidBoxesThrow)
{
  const Eigen::Vector3i dims (30, 30, 30);
  OrientedBox3D b = OrientedBox3D::fromYaw (Eigen::Vector3f (0, 2, 0), 0.3f, Eigen::Vector3f (0.2f, 0.3f, 0.4f));
  EXPECT_EQ (gridsFromBoxes ({b}, 1.25f, dims).size (), 1u);
  OrientedBox3D z = b;
  z.half_size.y () = 0.f;
  EXPECT_THROW (gridsFromBoxes ({b, z}, 1.25f, dims), InvalidInput);
  OrientedBox3D n = b;
  n.half_size.x () = -0.1f;
  EXPECT_THROW (gridsFromBoxes ({n}, 1.25f, dims), InvalidInput);
  OrientedBox3D q = b;
  q.centroid.x () = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (gridsFromBoxes ({q}, 1.25f, dims), InvalidInput);
  OrientedBox3D r = b;
  r.basis (0, 0) = 2.f;
  EXPECT_THROW (gridsFromBoxes ({r}, 1.25f, dims), InvalidInput);
  EXPECT_THROW (gridsFromBoxes ({b}, 0.f, dims), InvalidInput);
  EXPECT_THROW (gridsFromBoxes ({b}, 1.25f, Eigen::Vector3i (30, 0, 30)), InvalidInput);
  try {
    gridsFromBoxes ({b, b, z}, 1.25f, dims);
    FAIL ();
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("box 2"), std::string::npos) << e.what ();
  }
}

TEST (TSDFCore, BoxGridGeometry)
{
  std::mt19937 rng (testSeed (606));
  std::uniform_real_distribution<float> U (-1.f, 1.f);
  for (int t = 0; t < 20; ++t) {
    const OrientedBox3D b = OrientedBox3D::fromYaw (Eigen::Vector3f (U (rng), U (rng), U (rng)), 3.f * U (rng),
                                                    Eigen::Vector3f (0.3f + 0.2f * U (rng), 0.5f, 0.2f));
    const TSDFGrid g = TSDFGrid::fromBox (b, 1.25f, Eigen::Vector3i (30, 30, 30));
    // the padded box spans the grid: corner voxels' centres lie half a voxel inside the padded box's corners
    const Eigen::Vector3f c0 = g.center (0, 0, 0), c1 = g.center (29, 29, 29);
    EXPECT_TRUE ((b.toLocal (c0) + 1.25f * b.half_size - 0.5f * g.voxel_size).cwiseAbs ().maxCoeff () < 1e-5f);
    EXPECT_TRUE ((b.toLocal (c1) - 1.25f * b.half_size + 0.5f * g.voxel_size).cwiseAbs ().maxCoeff () < 1e-5f);
  }
}
