/*
 * pcl_dss: tests of pcl/dss/features/tsdf_estimation.h: TSDFEstimation<PointT> against a brute-force
 * pcl::KdTreeFLANN reference (float64 distances), on random clouds and on real ones (PCL's organised PCD, a SUN
 * RGB-D frame).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tsdf_test_utils.h"

#include <dss_test_utils.h>

#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_estimation.h>

#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#ifdef DSS_TEST_HAVE_OPENCV
#include <opencv2/imgcodecs.hpp>
#endif

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

using namespace pcl::dss;
using namespace pcl::dss::test;
namespace fs = std::filesystem;

namespace {

/** The float64 kd-tree reference for every voxel of \a vol. \a up: upright points (organised, NaN = missing). */
void
checkAgainstKdTree (const std::vector<Eigen::Vector3d>& up, const std::vector<Eigen::Vector3d>& colour,
                    const CameraModel& cam, const TSDFVolume& vol, std::size_t& near, std::size_t& ambiguous)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr valid (new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> pixel_of;
  std::vector<float> flat (3 * up.size ());
  for (std::size_t i = 0; i < up.size (); ++i) {
    for (int a = 0; a < 3; ++a)
      flat[3 * i + a] = static_cast<float> (up[i][a]);
    if (up[i].allFinite ()) {
      valid->push_back (pcl::PointXYZ (static_cast<float> (up[i].x ()), static_cast<float> (up[i].y ()),
                                       static_cast<float> (up[i].z ())));
      pixel_of.push_back (static_cast<int> (i));
    }
  }
  ASSERT_FALSE (valid->empty ());
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (valid);
  TSDFFrame f;
  f.points = flat.data ();
  f.camera = cam;
  f.world_to_camera = cam.cameraToUpright ().transpose ();
  const std::vector<double> depth = refDepth (f);
  near = ambiguous = 0;
  std::vector<int> idx;
  std::vector<float> d2;
  const bool projective = vol.encoding == TSDFEncoding::PROJECTIVE_DIRECTIONAL;
  std::size_t failures = 0;
  for (std::size_t g = 0; g < vol.numGrids (); ++g) {
    const TSDFGrid& gr = vol.grids[g];
    const double mu = vol.truncation * static_cast<double> (gr.voxel_size.maxCoeff ());
    for (int i = 0; i < vol.dims.x (); ++i)
      for (int j = 0; j < vol.dims.y (); ++j)
        for (int k = 0; k < vol.dims.z (); ++k) {
          const Eigen::Vector3d v = refCenter (gr, i, j, k);
          VoxelRef r;
          refSign (v, f, depth, r);
          std::vector<int> cand_pix;
          if (projective) {
            if (r.pixel >= 0 && depth[r.pixel] > 0) {
              r.dmin = (up[r.pixel] - v).norm ();
              r.candidates.push_back (up[r.pixel]);
              cand_pix.push_back (r.pixel);
            }
            r.ambiguous = r.sign_ambiguous;
          } else {
            tree.radiusSearch (
                pcl::PointXYZ (static_cast<float> (v.x ()), static_cast<float> (v.y ()), static_cast<float> (v.z ())),
                mu + 1e-5, idx, d2);
            for (int n : idx)
              r.dmin = std::min (r.dmin, (up[pixel_of[n]] - v).norm ());
            for (int n : idx)
              if ((up[pixel_of[n]] - v).norm () <= r.dmin + 1e-6) {
                r.candidates.push_back (up[pixel_of[n]]);
                cand_pix.push_back (pixel_of[n]);
              }
          }
          if (std::abs (r.dmin - mu) < 1e-6)
            r.ambiguous = true;
          if (r.ambiguous) {
            ++ambiguous;
            continue;
          }
          near += r.dmin <= mu;
          auto col = [&] (const Eigen::Vector3d& q) {
            for (std::size_t c = 0; c < r.candidates.size (); ++c)
              if (r.candidates[c] == q)
                return colour[cand_pix[c]];
            return Eigen::Vector3d (-1, -1, -1);
          };
          const std::string err = checkVoxel (vol, g, i, j, k, r, mu, 1e-5, col);
          if (!err.empty () && ++failures <= 5)
            ADD_FAILURE () << "grid " << g << " voxel (" << i << "," << j << "," << k << "): " << err;
        }
  }
  EXPECT_EQ (failures, 0u);
}

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr
cloudFromSynthetic (const SyntheticFrame& s)
{
  typename pcl::PointCloud<PointT>::Ptr c (new pcl::PointCloud<PointT> (s.camera.width, s.camera.height));
  for (std::size_t i = 0; i < c->size (); ++i) {
    (*c)[i].x = s.points[3 * i];
    (*c)[i].y = s.points[3 * i + 1];
    (*c)[i].z = s.points[3 * i + 2];
    if constexpr (pcl::traits::has_color_v<PointT>) {
      (*c)[i].r = s.rgb[3 * i];
      (*c)[i].g = s.rgb[3 * i + 1];
      (*c)[i].b = s.rgb[3 * i + 2];
    }
  }
  c->is_dense = false;
  return c;
}

std::vector<Eigen::Vector3d>
uprightOf (const SyntheticFrame& s)
{
  std::vector<Eigen::Vector3d> up (s.depth.size ());
  for (std::size_t i = 0; i < up.size (); ++i)
    up[i] = Eigen::Vector3f (s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]).cast<double> ();
  return up;
}

std::vector<Eigen::Vector3d>
colourOf (const std::vector<std::uint8_t>& rgb)
{
  std::vector<Eigen::Vector3d> c (rgb.size () / 3);
  for (std::size_t i = 0; i < c.size (); ++i)
    c[i] = Eigen::Vector3d (rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]) / 255.0;
  return c;
}

/** A scene grid of \a dims voxels of \a voxel m centred at the median of the valid points. */
VoxelGrid
gridAtMedian (const std::vector<Eigen::Vector3d>& up, const Eigen::Vector3i& dims, float voxel)
{
  std::vector<double> c[3];
  for (const auto& p : up)
    if (p.allFinite ())
      for (int a = 0; a < 3; ++a)
        c[a].push_back (p[a]);
  VoxelGrid g;
  g.voxel_size = voxel;
  g.dims = dims;
  for (int a = 0; a < 3; ++a) {
    std::nth_element (c[a].begin (), c[a].begin () + c[a].size () / 2, c[a].end ());
    g.origin[a] = static_cast<float> (c[a][c[a].size () / 2]) - 0.5f * voxel * dims[a];
  }
  return g;
}

} // namespace

TEST (TSDFEstimation, RandomCloudsMatchKdTree)
{
  for (int trial = 0; trial < 3; ++trial) {
    const unsigned seed = testSeed (900 + trial);
    const SyntheticFrame s = makeSyntheticFrame (96, 72, seed);
    const auto up = uprightOf (s);
    const TSDFEncoding enc = trial == 0   ? TSDFEncoding::DIRECTIONAL
                             : trial == 1 ? TSDFEncoding::DIRECTIONAL_RGB
                                          : TSDFEncoding::PROJECTIVE_DIRECTIONAL;
    TSDFEstimation<pcl::PointXYZRGB> est;
    est.setInputCloud (cloudFromSynthetic<pcl::PointXYZRGB> (s));
    est.setCameraModel (s.camera);
    est.setEncoding (enc);
    est.setSceneGrid (gridAtMedian (up, Eigen::Vector3i (40, 36, 30), 0.04f));
    TSDFVolume vol;
    est.compute (vol);
    std::size_t near = 0, amb = 0;
    checkAgainstKdTree (up, colourOf (s.rgb), s.camera, vol, near, amb);
    EXPECT_GT (near, 500u) << "seed " << seed;
    EXPECT_LT (amb, vol.voxelsPerGrid () / 200);

    std::mt19937 rng (seed);
    est.setBoxes (randomBoxes (s.points, 4, rng), 1.25f, 16);
    est.compute (vol);
    EXPECT_EQ (vol.numGrids (), 4u);
    checkAgainstKdTree (up, colourOf (s.rgb), s.camera, vol, near, amb);
  }
}

TEST (TSDFEstimation, OneEstimatorOverAStreamOfFramesMatchesKdTree)
{
  // the estimator keeps its CPU scratch memory between calls: a frame, then the same frame with every other pixel
  // missing on the same grid (stale points of the first call would be found), then a copy of the estimator
  const unsigned seed = testSeed (905);
  const SyntheticFrame s = makeSyntheticFrame (80, 60, seed);
  const SyntheticFrame sparse = everyOtherPixelMissing (s);
  const auto up = uprightOf (s);
  TSDFEstimation<pcl::PointXYZRGB> est;
  est.setCameraModel (s.camera);
  est.setEncoding (TSDFEncoding::DIRECTIONAL_RGB);
  est.setSceneGrid (gridAtMedian (up, Eigen::Vector3i (32, 30, 24), 0.05f));
  for (const SyntheticFrame* f : {&s, &sparse, &s}) {
    est.setInputCloud (cloudFromSynthetic<pcl::PointXYZRGB> (*f));
    TSDFVolume vol;
    est.compute (vol);
    std::size_t near = 0, amb = 0;
    checkAgainstKdTree (uprightOf (*f), colourOf (f->rgb), f->camera, vol, near, amb);
    EXPECT_GT (near, 200u) << "seed " << seed;
  }
  TSDFEstimation<pcl::PointXYZRGB> copy = est;
  copy.setInputCloud (cloudFromSynthetic<pcl::PointXYZRGB> (sparse));
  TSDFVolume a, b;
  copy.compute (a);
  est.setInputCloud (cloudFromSynthetic<pcl::PointXYZRGB> (sparse));
  est.compute (b);
  EXPECT_EQ (a.data, b.data);
}

TEST (TSDFEstimation, IndicesSelectThePointsThatFeedTheTSDF)
{
  // setIndices: only the indexed points count, the pixel grid stays (other pixels are missing depth). Checked
  // against the kd-tree reference on the indexed subset, and against the same cloud with the other points NaN
  const unsigned seed = testSeed (907);
  const SyntheticFrame s = makeSyntheticFrame (96, 72, seed);
  const auto up = uprightOf (s);
  std::mt19937 rng (seed);
  std::bernoulli_distribution keep (0.6);
  pcl::IndicesPtr indices (new pcl::Indices);
  std::vector<Eigen::Vector3d> up_sub (up.size (), Eigen::Vector3d::Constant (std::nan ("")));
  const auto full = cloudFromSynthetic<pcl::PointXYZRGB> (s);
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr masked (new pcl::PointCloud<pcl::PointXYZRGB> (*full));
  for (int v = 0; v < s.camera.height; ++v)
    for (int u = 0; u < s.camera.width; ++u) {
      const int i = v * s.camera.width + u;
      if (u < 60 && keep (rng)) { // the right part of the image and 40 % of the rest are left out
        indices->push_back (i);
        up_sub[i] = up[i];
      } else
        (*masked)[i].x = (*masked)[i].y = (*masked)[i].z = std::numeric_limits<float>::quiet_NaN ();
    }
  const VoxelGrid grid = gridAtMedian (up, Eigen::Vector3i (40, 36, 30), 0.04f);
  for (const TSDFEncoding enc : {TSDFEncoding::DIRECTIONAL_RGB, TSDFEncoding::PROJECTIVE_DIRECTIONAL}) {
    auto estimator = [&] (const pcl::PointCloud<pcl::PointXYZRGB>::Ptr& cloud) {
      TSDFEstimation<pcl::PointXYZRGB> e;
      e.setCameraModel (s.camera);
      e.setEncoding (enc);
      e.setSceneGrid (grid);
      e.setInputCloud (cloud);
      return e;
    };
    TSDFEstimation<pcl::PointXYZRGB> est = estimator (full);
    TSDFVolume all;
    est.compute (all);
    est.setIndices (indices);
    TSDFVolume sub;
    est.compute (sub);
    std::size_t near = 0, amb = 0;
    checkAgainstKdTree (up_sub, colourOf (s.rgb), s.camera, sub, near, amb);
    EXPECT_GT (near, 200u) << encodingName (enc) << " seed " << seed;
    EXPECT_LT (amb, sub.voxelsPerGrid () / 200);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < sub.size (); ++i)
      differ += sub.data[i] != all.data[i];
    EXPECT_GT (differ, sub.size () / 50) << encodingName (enc) << ": the indices changed too little to tell";
    TSDFVolume want;
    estimator (masked).compute (want);
    EXPECT_EQ (sub.data, want.data) << encodingName (enc);
    // boxes over the indexed subset too
    std::mt19937 brng (seed);
    est.setBoxes (randomBoxes (s.points, 4, brng), 1.25f, 16);
    est.compute (sub);
    ASSERT_EQ (sub.numGrids (), 4u);
    checkAgainstKdTree (up_sub, colourOf (s.rgb), s.camera, sub, near, amb);
    // back to every point: the same as without indices
    est.setIndices (pcl::IndicesPtr ());
    est.setSceneGrid (grid);
    TSDFVolume again;
    est.compute (again);
    EXPECT_EQ (again.data, all.data) << encodingName (enc);
  }
}

TEST (TSDFEstimation, BadIndicesAreRejected)
{
  const SyntheticFrame s = makeSyntheticFrame (32, 24, testSeed (908));
  TSDFEstimation<pcl::PointXYZ> est;
  est.setInputCloud (cloudFromSynthetic<pcl::PointXYZ> (s));
  est.setCameraModel (s.camera);
  est.setSceneGrid (gridAtMedian (uprightOf (s), Eigen::Vector3i (8, 8, 8), 0.1f));
  TSDFVolume vol;
  auto expectError = [&] (const pcl::Indices& idx, const std::string& what) {
    est.setIndices (pcl::IndicesPtr (new pcl::Indices (idx)));
    try {
      est.compute (vol);
      ADD_FAILURE () << "indices accepted: " << what;
    } catch (const InvalidInput& e) {
      EXPECT_NE (std::string (e.what ()).find (what), std::string::npos) << e.what ();
    }
  };
  expectError ({}, "select no point");
  expectError ({0, 5, 32 * 24}, "index 768 (entry 2 of setIndices) is outside the 768 points");
  expectError ({3, -1}, "index -1 (entry 1");
  // indices that select only missing points: the cloud has no valid point
  pcl::Indices missing;
  for (std::size_t i = 0; i < s.depth.size (); ++i)
    if (!(s.depth[i] > 0.f))
      missing.push_back (static_cast<int> (i));
  ASSERT_FALSE (missing.empty ());
  expectError (missing, "no valid point");
  pcl::Indices valid;
  for (std::size_t i = 0; i < s.depth.size () && valid.size () < 3; ++i)
    if (s.depth[i] > 0.f)
      valid.push_back (static_cast<int> (i));
  est.setIndices (pcl::IndicesPtr (new pcl::Indices (valid)));
  EXPECT_NO_THROW (est.compute (vol));
}

TEST (TSDFEstimation, RoomYawTurnsTheGrid)
{
  // a grid turned by the room yaw equals the unturned grid over points turned by -yaw (channels along room axes)
  const SyntheticFrame s = makeSyntheticFrame (64, 48, testSeed (910));
  const auto up = uprightOf (s);
  const VoxelGrid g = gridAtMedian (up, Eigen::Vector3i (24, 24, 20), 0.06f);
  TSDFEstimation<pcl::PointXYZ> est;
  est.setInputCloud (cloudFromSynthetic<pcl::PointXYZ> (s));
  est.setCameraModel (s.camera);
  est.setRoomYaw (0.4f);
  est.setSceneGrid (g);
  TSDFVolume vol;
  est.compute (vol);
  ASSERT_EQ (vol.numGrids (), 1u);
  const Eigen::Matrix3f R = vol.grids[0].axes;
  EXPECT_NEAR (R (0, 0), std::cos (0.4f), 1e-6f);
  EXPECT_NEAR (R (0, 1), std::sin (0.4f), 1e-6f);
  std::size_t near = 0, amb = 0;
  checkAgainstKdTree (up, colourOf (s.rgb), s.camera, vol, near, amb);
  EXPECT_GT (near, 100u);
}

TEST (TSDFEstimation, CameraFrameInputEqualsUprightInput)
{
  const SyntheticFrame s = makeSyntheticFrame (64, 48, testSeed (920));
  pcl::PointCloud<pcl::PointXYZ>::Ptr cam (new pcl::PointCloud<pcl::PointXYZ> (64, 48));
  std::vector<float> xyz (3 * cam->size ());
  depthToPoints (s.depth.data (), s.camera, PointFrame::CAMERA, xyz.data ());
  for (std::size_t i = 0; i < cam->size (); ++i)
    (*cam)[i] = pcl::PointXYZ (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  const auto up = uprightOf (s);
  TSDFEstimation<pcl::PointXYZ> est;
  est.setInputCloud (cam);
  est.setCloudFrame (PointFrame::CAMERA);
  est.setCameraModel (s.camera);
  est.setSceneGrid (gridAtMedian (up, Eigen::Vector3i (20, 20, 16), 0.05f));
  TSDFVolume vol;
  est.compute (vol);
  // reference on the float64-rotated camera points
  std::vector<Eigen::Vector3d> up2 (up.size ());
  const Eigen::Matrix3d c2u = s.camera.cameraToUpright ().cast<double> ();
  for (std::size_t i = 0; i < up2.size (); ++i)
    up2[i] = c2u * Eigen::Vector3f (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]).cast<double> ();
  std::size_t near = 0, amb = 0;
  checkAgainstKdTree (up2, colourOf (s.rgb), s.camera, vol, near, amb);
  EXPECT_GT (near, 50u);
}

TEST (TSDFEstimation, RealPCDMatchesKdTree)
{
  const fs::path p = dataDir () / "pcd" / "table_scene_mug_stereo_textured.pcd";
  if (!fs::exists (p))
    GTEST_SKIP () << "no " << p;
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZRGB>);
  ASSERT_EQ (pcl::io::loadPCDFile (p.string (), *cloud), 0);
  ASSERT_TRUE (cloud->isOrganized ());
  std::vector<float> xyz (3 * cloud->size ());
  for (std::size_t i = 0; i < cloud->size (); ++i) {
    const auto& q = (*cloud)[i];
    xyz[3 * i] = q.x, xyz[3 * i + 1] = q.y, xyz[3 * i + 2] = q.z;
  }
  const CameraModel cam = estimateCameraFromOrganized (xyz.data (), cloud->width, cloud->height);
  TSDFEstimation<pcl::PointXYZRGB> est;
  est.setInputCloud (cloud);
  est.setCloudFrame (PointFrame::CAMERA);
  est.setCameraModel (cam);
  std::vector<Eigen::Vector3d> up (cloud->size ()), col (cloud->size ());
  const Eigen::Matrix3d c2u = cam.cameraToUpright ().cast<double> ();
  for (std::size_t i = 0; i < up.size (); ++i) {
    const auto& q = (*cloud)[i];
    up[i] = std::isfinite (q.x) && std::isfinite (q.y) && std::isfinite (q.z)
                ? Eigen::Vector3d (c2u * Eigen::Vector3f (q.x, q.y, q.z).cast<double> ())
                : Eigen::Vector3d::Constant (std::numeric_limits<double>::quiet_NaN ());
    col[i] = Eigen::Vector3d (q.r, q.g, q.b) / 255.0;
  }
  est.setEncoding (TSDFEncoding::DIRECTIONAL_RGB);
  est.setSceneGrid (gridAtMedian (up, Eigen::Vector3i (40, 40, 32), 0.01f));
  TSDFVolume vol;
  est.compute (vol);
  std::size_t near = 0, amb = 0;
  checkAgainstKdTree (up, col, cam, vol, near, amb);
  EXPECT_GT (near, 1000u);
  EXPECT_LT (amb, vol.voxelsPerGrid () / 200);
}

#ifdef DSS_TEST_HAVE_OPENCV
TEST (TSDFEstimation, RealSUNFrameMatchesKdTree)
{
  const fs::path dir = dataDir () / "sunrgbd" / "b3do_img_0063";
  if (!fs::exists (dir / "intrinsics.txt"))
    GTEST_SKIP () << "no " << dir;
  // read the frame the SUN RGB-D way (DESIGN.md): 3-bit rotated depth, K row-major, Rtilt from the extrinsics
  fs::path depth_png, ext_txt;
  for (auto& e : fs::directory_iterator (dir / "depth"))
    depth_png = e.path ();
  for (auto& e : fs::directory_iterator (dir / "extrinsics"))
    ext_txt = e.path ();
  const cv::Mat D = cv::imread (depth_png.string (), cv::IMREAD_UNCHANGED);
  ASSERT_EQ (D.type (), CV_16UC1);
  Eigen::Matrix3f K, E;
  std::ifstream fk (dir / "intrinsics.txt"), fe (ext_txt);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      fk >> K (r, c);
  float t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      fe >> E (r, c);
    fe >> t;
  }
  ASSERT_TRUE (fk && fe);
  CameraModel cam = CameraModel::fromK (K, D.cols, D.rows, 1.f);
  cam.Rtilt = CameraModel::rtiltFromExtrinsics (E);
  std::vector<float> depth (static_cast<std::size_t> (D.rows) * D.cols);
  for (int v = 0; v < D.rows; ++v)
    for (int u = 0; u < D.cols; ++u) {
      const std::uint16_t d = D.at<std::uint16_t> (v, u);
      const std::uint16_t r = static_cast<std::uint16_t> ((d >> 3) | (d << 13));
      depth[static_cast<std::size_t> (v) * D.cols + u] = r / 1000.f;
    }
  std::vector<float> xyz (3 * depth.size ());
  ASSERT_GT (depthToPoints (depth.data (), cam, PointFrame::UPRIGHT, xyz.data ()), 1000u);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ> (D.cols, D.rows));
  std::vector<Eigen::Vector3d> up (cloud->size ());
  for (std::size_t i = 0; i < cloud->size (); ++i) {
    (*cloud)[i] = pcl::PointXYZ (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    up[i] = Eigen::Vector3f (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]).cast<double> ();
  }
  TSDFEstimation<pcl::PointXYZ> est;
  est.setInputCloud (cloud);
  est.setCameraModel (cam);
  est.setSceneGrid (gridAtMedian (up, Eigen::Vector3i (48, 48, 32), 0.025f)); // the paper's voxel
  TSDFVolume vol;
  est.compute (vol);
  std::size_t near = 0, amb = 0;
  checkAgainstKdTree (up, std::vector<Eigen::Vector3d> (up.size ()), cam, vol, near, amb);
  EXPECT_GT (near, 1000u);
  EXPECT_LT (amb, vol.voxelsPerGrid () / 200);
  // boxes of the paper's size over the real cloud
  std::mt19937 rng (testSeed (930));
  est.setBoxes (randomBoxes (xyz, 3, rng));
  est.setEncoding (TSDFEncoding::SINGLE);
  est.compute (vol);
  ASSERT_EQ (vol.dims, Eigen::Vector3i (30, 30, 30));
  checkAgainstKdTree (up, std::vector<Eigen::Vector3d> (up.size ()), cam, vol, near, amb);
}
#endif

TEST (TSDFEstimation, InvalidInputGivesClearErrors)
{
  const SyntheticFrame s = makeSyntheticFrame (32, 24, 3);
  TSDFEstimation<pcl::PointXYZ> est;
  TSDFVolume vol;
  EXPECT_THROW (est.compute (vol), InvalidInput); // no cloud
  est.setInputCloud (cloudFromSynthetic<pcl::PointXYZ> (s));
  EXPECT_THROW (est.compute (vol), InvalidInput); // no camera
  est.setCameraModel (s.camera);
  est.setSceneGrid (gridAtMedian (uprightOf (s), Eigen::Vector3i (8, 8, 8), 0.1f));
  EXPECT_NO_THROW (est.compute (vol));
  // empty cloud, all-NaN cloud, unorganised cloud, wrong size
  est.setInputCloud (pcl::PointCloud<pcl::PointXYZ>::Ptr (new pcl::PointCloud<pcl::PointXYZ>));
  EXPECT_THROW (est.compute (vol), InvalidInput);
  pcl::PointCloud<pcl::PointXYZ>::Ptr nan (new pcl::PointCloud<pcl::PointXYZ> (32, 24));
  for (auto& p : *nan)
    p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN ();
  est.setInputCloud (nan);
  EXPECT_THROW (est.compute (vol), InvalidInput);
  pcl::PointCloud<pcl::PointXYZ>::Ptr flat (new pcl::PointCloud<pcl::PointXYZ>);
  *flat = *cloudFromSynthetic<pcl::PointXYZ> (s);
  flat->width = static_cast<std::uint32_t> (flat->size ());
  flat->height = 1;
  est.setInputCloud (flat);
  EXPECT_THROW (est.compute (vol), InvalidInput);
  est.setInputCloud (cloudFromSynthetic<pcl::PointXYZ> (s));
  CameraModel wrong = s.camera;
  wrong.width = 33;
  est.setCameraModel (wrong);
  EXPECT_THROW (est.compute (vol), InvalidInput);
  est.setCameraModel (s.camera);
  // bad scene grid, bad yaw, bad boxes; an empty box batch is an empty volume
  VoxelGrid g = VoxelGrid::sceneDefault ();
  g.voxel_size = -1.f;
  est.setSceneGrid (g);
  EXPECT_THROW (est.compute (vol), InvalidInput);
  est.setSceneGrid (VoxelGrid::sceneDefault ());
  est.setRoomYaw (std::numeric_limits<float>::quiet_NaN ());
  EXPECT_THROW (est.compute (vol), InvalidInput);
  est.setRoomYaw (0.f);
  OrientedBox3D b = OrientedBox3D::fromYaw (Eigen::Vector3f (0, 2, 0), 0.f, Eigen::Vector3f (0.2f, 0.f, 0.3f));
  est.setBoxes ({b});
  EXPECT_THROW (est.compute (vol), InvalidInput);
  b.half_size.y () = std::numeric_limits<float>::quiet_NaN ();
  est.setBoxes ({b});
  EXPECT_THROW (est.compute (vol), InvalidInput);
  est.setBoxes ({});
  EXPECT_NO_THROW (est.compute (vol));
  EXPECT_EQ (vol.numGrids (), 0u);
  EXPECT_EQ (vol.size (), 0u);
  // colour encoding on a cloud without colour
  est.setSceneGrid (gridAtMedian (uprightOf (s), Eigen::Vector3i (8, 8, 8), 0.1f));
  est.setEncoding (TSDFEncoding::DIRECTIONAL_RGB);
  EXPECT_THROW (est.compute (vol), InvalidInput);
  // CUDA: without CUDA in the build, or without a device, a clear error (never a crash)
  est.setEncoding (TSDFEncoding::DIRECTIONAL);
  est.setDevice (TSDFDevice::CUDA);
  if (!tsdfCudaCompiledIn ())
    EXPECT_THROW (est.compute (vol), InvalidInput);
  else {
    try {
      est.compute (vol);
    } catch (const pcl::dss::Exception& e) {
      EXPECT_NE (std::string (e.what ()).find ("CUDA"), std::string::npos) << e.what ();
    }
  }
}
