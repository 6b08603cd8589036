/*
 * pcl_dss: tests of pcl/dss/filters/gravity_core.h (the PCL-free core of gravity estimation and the floor finder),
 * with a plane fitter that fits by least squares instead of PCL's RANSAC.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/gravity_core.h>

#include <dss_test_utils.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace pcl::dss;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/** Fits the least-squares plane of all candidates (every candidate an inlier) and records what it was asked. */
class LeastSquaresFitter : public PlaneFitter
{
public:
  explicit LeastSquaresFitter (const std::vector<Eigen::Vector3f>& points) : points_ (points) {}

  int
  fitPlaneAlongAxis (const std::vector<int>& candidates, const Eigen::Vector3f& axis, float, float,
                     Eigen::Vector4f& plane) override
  {
    floor_candidates = candidates;
    if (candidates.size () < 3)
      return 0;
    plane = fit (candidates, axis);
    return static_cast<int> (candidates.size ());
  }

  std::vector<PlaneFit>
  fitParallelPlanes (const std::vector<int>& candidates, const Eigen::Vector3f&, float, float, int, int) override
  {
    parallel_calls++;
    vertical_candidates = candidates.size ();
    return {};
  }

  std::vector<int> floor_candidates;
  std::size_t vertical_candidates = 0;
  int parallel_calls = 0;

private:
  Eigen::Vector4f
  fit (const std::vector<int>& idx, const Eigen::Vector3f& axis) const
  {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero ();
    for (const int i : idx)
      mean += points_[static_cast<std::size_t> (i)].cast<double> ();
    mean /= static_cast<double> (idx.size ());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero ();
    for (const int i : idx) {
      const Eigen::Vector3d d = points_[static_cast<std::size_t> (i)].cast<double> () - mean;
      C += d * d.transpose ();
    }
    Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> (C).eigenvectors ().col (0);
    if (n.dot (axis.cast<double> ()) < 0.0)
      n = -n;
    return Eigen::Vector4f (static_cast<float> (n.x ()), static_cast<float> (n.y ()), static_cast<float> (n.z ()),
                            static_cast<float> (-n.dot (mean)));
  }

  const std::vector<Eigen::Vector3f>& points_;
};

/** A horizontal patch of \a count points at height \a z (normals up), around (0, 2) within +-\a half m. */
void
addPatch (std::vector<Eigen::Vector3f>& pts, std::vector<Eigen::Vector3f>& nrm, float z, int count, float half,
          std::mt19937& rng)
{
  std::uniform_real_distribution<float> u (-half, half);
  for (int k = 0; k < count; ++k) {
    const float x = u (rng);
    const float y = 2.f + u (rng);
    pts.emplace_back (x, y, z);
    nrm.emplace_back (0.f, 0.f, 1.f);
  }
}

/** A vertical wall y = 4 of \a count points (normals facing the camera, -y). */
void
addWall (std::vector<Eigen::Vector3f>& pts, std::vector<Eigen::Vector3f>& nrm, int count, std::mt19937& rng)
{
  std::uniform_real_distribution<float> u (-1.f, 1.f);
  for (int k = 0; k < count; ++k) {
    const float x = 2.f * u (rng);
    const float z = u (rng);
    pts.emplace_back (x, 4.f, z);
    nrm.emplace_back (0.f, -1.f, 0.f);
  }
}

} // namespace

TEST (FloorFinder, FitsTheLowestLevelOnly)
{
  std::mt19937 rng (pcl::dss::test::testSeed (5));
  std::vector<Eigen::Vector3f> pts, nrm;
  addPatch (pts, nrm, -0.5f, 400, 0.4f, rng); // a table top: higher, more points
  const std::size_t first_floor = pts.size ();
  addPatch (pts, nrm, -1.3f, 300, 1.5f, rng); // the floor
  addPatch (pts, nrm, -0.1f, 300, 0.4f, rng); // too close below the camera to be a floor
  addWall (pts, nrm, 500, rng);
  LeastSquaresFitter fitter (pts);
  FloorSearchParams fp;
  fp.min_count = 150;
  Eigen::Vector4f plane = Eigen::Vector4f::Zero ();
  const int inliers = findFloorPlane (pts, nrm, Eigen::Vector3f::UnitZ (), fp, fitter, plane);
  EXPECT_EQ (inliers, 300);
  ASSERT_EQ (fitter.floor_candidates.size (), 300u);
  for (const int i : fitter.floor_candidates) {
    EXPECT_GE (static_cast<std::size_t> (i), first_floor);
    EXPECT_LT (static_cast<std::size_t> (i), first_floor + 300);
  }
  EXPECT_NEAR (plane (2), 1.f, 1e-5f);
  EXPECT_NEAR (plane (3), 1.3f, 1e-4f); // z = -1.3: 0 x + 0 y + z + 1.3 = 0
}

TEST (FloorFinder, NoLevelNoFit)
{
  std::mt19937 rng (pcl::dss::test::testSeed (6));
  std::vector<Eigen::Vector3f> pts, nrm;
  addPatch (pts, nrm, -1.3f, 100, 1.5f, rng); // under the minimum count
  addWall (pts, nrm, 500, rng);
  LeastSquaresFitter fitter (pts);
  FloorSearchParams fp;
  fp.min_count = 150;
  Eigen::Vector4f plane = Eigen::Vector4f::Constant (7.f);
  EXPECT_EQ (findFloorPlane (pts, nrm, Eigen::Vector3f::UnitZ (), fp, fitter, plane), 0);
  EXPECT_TRUE (fitter.floor_candidates.empty ()); // the fitter was not asked
  EXPECT_TRUE (plane == Eigen::Vector4f::Constant (7.f));
  // candidates face up within normal_deg: a level of normals tilted beyond it is no floor
  std::vector<Eigen::Vector3f> pts2, nrm2;
  addPatch (pts2, nrm2, -1.3f, 300, 1.5f, rng);
  for (auto& n : nrm2)
    n = Eigen::Vector3f (static_cast<float> (std::sin (20 * kDeg)), 0.f, static_cast<float> (std::cos (20 * kDeg)));
  LeastSquaresFitter fitter2 (pts2);
  EXPECT_EQ (findFloorPlane (pts2, nrm2, Eigen::Vector3f::UnitZ (), fp, fitter2, plane), 0);
  EXPECT_TRUE (fitter2.floor_candidates.empty ());
}

TEST (FloorFinder, ParamsOfBothStages)
{
  GravityEstimationParams g;
  g.floor_min_points = 10;
  g.floor_min_fraction = 0.1f;
  g.floor_band = 0.2f;
  const FloorSearchParams fg = floorSearchParams (g, 3.f, 1000);
  EXPECT_EQ (fg.min_count, 100); // max (10, 0.1 x 1000)
  EXPECT_EQ (fg.band, 0.2f);
  EXPECT_EQ (fg.max_deviation_deg, 3.f);
  EXPECT_EQ (fg.normal_deg, g.floor_normal_deg);
  EXPECT_EQ (floorSearchParams (g, 3.f, 50).min_count, 10);
}

TEST (GravityCore, FloorGivesTheTilt)
{
  // a floor and a wall seen by a camera pitched down 12 degrees: in the (x, z, -y) frame, up is tilted about x
  std::mt19937 rng (pcl::dss::test::testSeed (7));
  std::vector<Eigen::Vector3f> pts, nrm;
  addPatch (pts, nrm, -1.3f, 3000, 1.5f, rng);
  addWall (pts, nrm, 1500, rng);
  const Eigen::Matrix3f tilt = Eigen::AngleAxisf (static_cast<float> (12 * kDeg), Eigen::Vector3f::UnitX ()).matrix ();
  for (auto& p : pts)
    p = tilt * p;
  for (auto& n : nrm)
    n = tilt * n;
  LeastSquaresFitter fitter (pts);
  const GravityEstimate e = estimateGravityFromNormals (5000, pts, nrm, fitter);
  EXPECT_EQ (e.status, GravityStatus::FLOOR) << e.message;
  EXPECT_EQ (e.num_points, 5000);
  EXPECT_EQ (e.num_normals, 4500);
  EXPECT_EQ (e.floor_inliers, 3000);
  EXPECT_LT ((e.up - tilt * Eigen::Vector3f::UnitZ ()).norm (), 1e-4f);
  EXPECT_LT ((e.Rtilt * e.up - Eigen::Vector3f::UnitZ ()).norm (), 1e-5f);
  EXPECT_GE (e.confidence, 0.5f);
  EXPECT_EQ (fitter.parallel_calls, 0); // a large floor is not refined with walls
}

TEST (GravityCore, TooFewNormalsFallBack)
{
  std::vector<Eigen::Vector3f> pts (10, Eigen::Vector3f (0.f, 2.f, -1.f)), nrm (10, Eigen::Vector3f::UnitZ ());
  LeastSquaresFitter fitter (pts);
  const GravityEstimate e = estimateGravityFromNormals (1000, pts, nrm, fitter);
  EXPECT_EQ (e.status, GravityStatus::FALLBACK);
  EXPECT_TRUE (e.Rtilt == Eigen::Matrix3f::Identity ());
  EXPECT_NE (e.message.find ("only 10 surface normals"), std::string::npos) << e.message;
  EXPECT_TRUE (fitter.floor_candidates.empty ());
}
