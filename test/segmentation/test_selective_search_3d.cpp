/*
 * pcl_dss: tests of SelectiveSearch3D on small ray-cast rooms and on the real SUN RGB-D frame.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/common/io.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/segmentation/selective_search_3d.h>
#ifdef DSS_HAVE_IO
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/sunrgbd.h>
#endif
#if defined(DSS_HAVE_IO) && defined(DSS_HAVE_SYNTHETIC)
#include <pcl/dss/common/classes.h>
#include <pcl/dss/synthetic/scene_generator.h>
#endif

#include "dss_test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <set>

using namespace pcl::dss;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

namespace {

constexpr float kFloor = -1.2f;

/** A room-frame axis-aligned box with a colour. */
struct SolidBox
{
  Eigen::Vector3f lo, hi;
  Eigen::Vector3i rgb;
};

/** A small room (floor, three walls) with furniture boxes, ray-cast from a camera at the origin looking along
 * +y of the upright frame, the room turned by \a yaw about z. \a gt gets the boxes in the upright frame. */
Cloud::Ptr
renderRoom (int w, int h, float yaw, const std::vector<SolidBox>& solids, OrientedBox3DVector* gt, float noise = 0.f,
            unsigned seed = 1)
{
  const float f = 0.6f * w, cx = 0.5f * w, cy = 0.5f * h;
  const float c = std::cos (yaw), s = std::sin (yaw);
  std::mt19937 rng (seed);
  std::normal_distribution<float> gauss (0.f, 1.f);
  auto cloud = pcl::make_shared<Cloud> (w, h);
  cloud->is_dense = false;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3f d_up ((u + 0.5f - cx) / f, 1.f, -(v + 0.5f - cy) / f);
      const Eigen::Vector3f d (c * d_up.x () + s * d_up.y (), -s * d_up.x () + c * d_up.y (), d_up.z ()); // room
      float best = std::numeric_limits<float>::infinity ();
      Eigen::Vector3i col (0, 0, 0);
      auto plane = [&] (int axis, float value, const Eigen::Vector3i& rgb) {
        if (std::abs (d[axis]) < 1e-6f)
          return;
        const float t = value / d[axis];
        if (t > 0.f && t < best) {
          best = t;
          col = rgb;
        }
      };
      plane (2, kFloor, {90, 140, 90});  // floor
      plane (1, 4.0f, {230, 230, 220});  // back wall
      plane (0, -2.2f, {210, 190, 160}); // left wall
      plane (0, 2.4f, {200, 200, 230});  // right wall
      for (const SolidBox& b : solids) { // slab test
        float t0 = 0.f, t1 = std::numeric_limits<float>::infinity ();
        for (int k = 0; k < 3; ++k) {
          if (std::abs (d[k]) < 1e-9f) {
            if (0.f < b.lo[k] || 0.f > b.hi[k])
              t0 = t1 + 1.f;
            continue;
          }
          float a = b.lo[k] / d[k], e = b.hi[k] / d[k];
          if (a > e)
            std::swap (a, e);
          t0 = std::max (t0, a);
          t1 = std::min (t1, e);
        }
        if (t0 <= t1 && t0 > 0.f && t0 < best) {
          best = t0;
          col = b.rgb;
        }
      }
      auto& p = (*cloud) (u, v);
      if (!std::isfinite (best)) {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN ();
        continue;
      }
      const float t = best * (1.f + noise * gauss (rng));
      p.getVector3fMap () = t * d_up;
      p.r = static_cast<std::uint8_t> (col.x ());
      p.g = static_cast<std::uint8_t> (col.y ());
      p.b = static_cast<std::uint8_t> (col.z ());
    }
  if (gt) {
    gt->clear ();
    for (const SolidBox& b : solids) {
      const Eigen::Vector3f m = 0.5f * (b.lo + b.hi);
      const Eigen::Vector3f m_up (c * m.x () - s * m.y (), s * m.x () + c * m.y (), m.z ());
      gt->push_back (OrientedBox3D::fromYaw (m_up, yaw, 0.5f * (b.hi - b.lo), 5));
    }
  }
  return cloud;
}

std::vector<SolidBox>
furniture ()
{
  return {{{0.2f, 2.0f, kFloor}, {0.8f, 2.6f, kFloor + 0.6f}, {200, 40, 40}},
          {{-1.3f, 2.4f, kFloor}, {-0.4f, 3.2f, kFloor + 0.75f}, {40, 60, 200}}};
}

float
bestIoU (const OrientedBox3D& gt, const OrientedBox3DVector& boxes)
{
  float best = 0.f;
  for (const OrientedBox3D& b : boxes)
    best = std::max (best, iou3d (gt, b));
  return best;
}

} // namespace

TEST (SelectiveSearch3D, FindsTheFurnitureOfARayCastRoom)
{
  for (const float yaw : {0.f, 0.25f}) {
    OrientedBox3DVector gt;
    const auto cloud = renderRoom (160, 120, yaw, furniture (), &gt);
    SelectiveSearch3D<pcl::PointXYZRGB> ss;
    ss.setInputCloud (cloud);
    ss.setRoomYaw (yaw);
    ss.setFloorHeight (kFloor);
    OrientedBox3DVector props;
    ss.compute (props);
    ASSERT_FALSE (props.empty ());
    for (const OrientedBox3D& g : gt) {
      const float best = bestIoU (g, props);
      EXPECT_GT (best, 0.7f) << "yaw " << yaw << ", " << props.size () << " proposals, "
                             << ss.getResult ().segments.num_labels << " segments, " << ss.getResult ().num_planes
                             << " planes";
    }
    for (std::size_t k = 0; k < props.size (); ++k) {
      EXPECT_TRUE (props[k].isValid ());
      EXPECT_TRUE (props[k].isGravityAligned (1e-5f));
      EXPECT_NEAR (std::remainder (props[k].yaw () - yaw, 2.0 * M_PI), 0.0, 1e-5);
      EXPECT_EQ (props[k].label, 0);
      EXPECT_GT (props[k].score, 0.f);
      EXPECT_LE (props[k].score, 1.f);
      if (k > 0) {
        EXPECT_LT (props[k].score, props[k - 1].score);
      }
    }
  }
}

TEST (SelectiveSearch3D, BoxesContainTheirRegionsAndFloorBoxesReachTheFloor)
{
  const float yaw = 0.2f;
  const auto cloud = renderRoom (80, 60, yaw, furniture (), nullptr, 0.002f, 7);
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (cloud);
  ss.setRoomYaw (yaw);
  ss.setFloorHeight (kFloor);
  OrientedBox3DVector props;
  ss.compute (props);
  const SelectiveSearchResult& r = ss.getResult ();
  ASSERT_EQ (r.proposal_region.size (), props.size ());
  ASSERT_GT (r.segments.num_labels, 3);
  ASSERT_EQ (r.strategy_segments.size (), ss.getParams ().strategies.size ());
  ASSERT_EQ (r.hierarchy_strategy.size (), r.hierarchies.size ());
  ASSERT_EQ (r.hierarchy_weighting.size (), r.hierarchies.size ());
  EXPECT_EQ (r.segments.labels, r.strategy_segments.front ().labels);
  int floor_boxes = 0;
  for (std::size_t k = 0; k < props.size (); ++k) {
    const auto [hi, ri] = r.proposal_region[k];
    const GroupingRegion& reg = r.hierarchies[static_cast<std::size_t> (hi)][static_cast<std::size_t> (ri)];
    const std::set<int> segs (reg.segments.begin (), reg.segments.end ());
    // the region's segments are labels of its own strategy's segmentation
    const LabelImage& labels
        = r.strategy_segments[static_cast<std::size_t> (r.hierarchy_strategy[static_cast<std::size_t> (hi)])];
    float top = -1e30f, bottom = 1e30f;
    for (std::size_t i = 0; i < cloud->size (); ++i)
      if (segs.count (labels.labels[i])) {
        const Eigen::Vector3f p = (*cloud)[i].getVector3fMap ();
        ASSERT_TRUE (props[k].contains (p, 1e-4f)) << "proposal " << k;
        top = std::max (top, p.z ());
        bottom = std::min (bottom, p.z ());
      }
    const float zmin = props[k].centroid.z () - props[k].half_size.z ();
    const float zmax = props[k].centroid.z () + props[k].half_size.z ();
    const float want_min = r.proposal_floor[k] ? std::min (bottom, kFloor) : bottom;
    if (top - want_min >= 0.02f) { // not grown to the minimum size: the box is tight in z
      EXPECT_NEAR (zmax, top, 1e-4f) << "proposal " << k;
      EXPECT_NEAR (zmin, want_min, 1e-4f) << "proposal " << k << (r.proposal_floor[k] ? " (floor box)" : "");
    }
    if (r.proposal_floor[k] && bottom > kFloor + 0.02f)
      ++floor_boxes;
  }
  EXPECT_GT (floor_boxes, 0);
}

TEST (SelectiveSearch3D, NoTwoProposalsAboveTheDuplicateThreshold)
{
  const auto cloud = renderRoom (80, 60, 0.1f, furniture (), nullptr, 0.003f, 3);
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (cloud);
  ss.setRoomYaw (0.1f);
  ss.setFloorHeight (kFloor);
  OrientedBox3DVector props;
  ss.compute (props);
  ASSERT_GT (props.size (), 10u);
  const Eigen::MatrixXf m = iou3dMatrix (props, props);
  for (Eigen::Index a = 0; a < m.rows (); ++a)
    for (Eigen::Index b = a + 1; b < m.cols (); ++b)
      ASSERT_LE (m (a, b), 0.9f) << a << ", " << b;
  // with a lower threshold fewer survive, and still none above it
  SelectiveSearchParams p;
  p.duplicate_iou = 0.5f;
  ss.setParams (p);
  OrientedBox3DVector fewer;
  ss.compute (fewer);
  EXPECT_LT (fewer.size (), props.size ());
  for (std::size_t a = 0; a < fewer.size (); ++a)
    for (std::size_t b = a + 1; b < fewer.size (); ++b)
      ASSERT_LE (iou3d (fewer[a], fewer[b]), 0.5f);
}

TEST (SelectiveSearch3D, LimitKeepsTheBestRankedPrefix)
{
  const auto cloud = renderRoom (80, 60, 0.f, furniture (), nullptr, 0.002f, 5);
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (cloud);
  ss.setRoomYaw (0.f);
  ss.setFloorHeight (kFloor);
  ss.setMaxProposals (-1);
  OrientedBox3DVector all, few;
  ss.compute (all);
  ASSERT_GT (all.size (), 8u);
  ss.setMaxProposals (8);
  ss.compute (few);
  ASSERT_EQ (few.size (), 8u);
  for (std::size_t k = 0; k < few.size (); ++k) {
    EXPECT_TRUE (few[k].centroid.isApprox (all[k].centroid, 1e-6f)) << k;
    EXPECT_TRUE (few[k].half_size.isApprox (all[k].half_size, 1e-6f)) << k;
  }
  // the same seed gives the same ranking, another seed another one
  OrientedBox3DVector again;
  ss.compute (again);
  ASSERT_EQ (again.size (), few.size ());
  for (std::size_t k = 0; k < few.size (); ++k)
    EXPECT_EQ (again[k].centroid, few[k].centroid);
}

TEST (SelectiveSearch3D, EstimatesTheRoomWhenNotGiven)
{
  const auto cloud = renderRoom (120, 90, 0.f, furniture (), nullptr, 0.001f, 9);
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (cloud);
  OrientedBox3DVector props;
  ss.compute (props);
  EXPECT_FALSE (props.empty ());
  EXPECT_NEAR (ss.getResult ().floor_height, kFloor, 0.05f);
  EXPECT_NEAR (std::remainder (ss.getResult ().room_yaw, M_PI / 2), 0.0, 2.0 * M_PI / 180.0);
}

TEST (SelectiveSearch3D, BadInputGivesClearErrors)
{
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  OrientedBox3DVector props;
  ss.setRoomYaw (0.f);
  ss.setFloorHeight (kFloor);
  auto expectError = [&] (const Cloud::Ptr& c, const std::string& words) {
    ss.setInputCloud (c);
    try {
      ss.compute (props);
      ADD_FAILURE () << "no error for " << words;
    } catch (const InvalidInput& e) {
      EXPECT_NE (std::string (e.what ()).find (words), std::string::npos) << e.what ();
      EXPECT_NE (std::string (e.what ()).find ("SelectiveSearch3D"), std::string::npos) << e.what ();
    }
    EXPECT_TRUE (props.empty ());
  };
  expectError (pcl::make_shared<Cloud> (), "empty");
  auto flat = renderRoom (40, 30, 0.f, furniture (), nullptr);
  flat->width = static_cast<std::uint32_t> (flat->size ());
  flat->height = 1;
  expectError (flat, "not organised");
  auto nan = pcl::make_shared<Cloud> (40, 30);
  for (auto& p : *nan)
    p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN ();
  expectError (nan, "finite points");
  SelectiveSearch3D<pcl::PointXYZ> none;
  EXPECT_THROW (none.compute (props), InvalidInput);
  // bad parameters
  SelectiveSearchParams p;
  p.weightings.clear ();
  ss.setParams (p);
  ss.setInputCloud (renderRoom (40, 30, 0.f, furniture (), nullptr));
  EXPECT_THROW (ss.compute (props), InvalidInput);
}

TEST (SelectiveSearch3D, PointTypesWithoutColourWork)
{
  const auto rgb = renderRoom (64, 48, 0.f, furniture (), nullptr);
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  pcl::copyPointCloud (*rgb, *xyz);
  SelectiveSearch3D<pcl::PointXYZ> ss;
  ss.setInputCloud (xyz);
  ss.setRoomYaw (0.f);
  ss.setFloorHeight (kFloor);
  OrientedBox3DVector props;
  ss.compute (props);
  EXPECT_FALSE (props.empty ());
}

#ifdef DSS_HAVE_IO
TEST (SelectiveSearch3D, RealSUNRGBDFrame)
{
  const auto folder = test::dataDir () / "sunrgbd" / "b3do_img_0063";
  if (!std::filesystem::exists (folder))
    GTEST_SKIP () << folder << " missing";
  const RGBDFrame f = loadSUNRGBDFrame (folder.string ());
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (frameToCloud (f, PointFrame::UPRIGHT));
  OrientedBox3DVector props;
  ss.compute (props);
  ASSERT_FALSE (props.empty ());
  EXPECT_LE (props.size (), 2000u);
  const ProposalStats st = evaluateProposals ({props}, {f.boxes}, 0.25f);
  ASSERT_GT (st.num_gt, 0);
  EXPECT_GT (st.abo, 0.1f) << "the proposals should overlap the annotated furniture";
}
#endif

namespace {

/** Proposals of a SelectiveSearch3D run with the given strategies (room yaw and floor given). */
OrientedBox3DVector
runStrategies (const Cloud::Ptr& cloud, float yaw, const std::vector<SegmentationStrategy>& strategies,
               SelectiveSearchParams p = SelectiveSearchParams (), SelectiveSearchResult* result = nullptr)
{
  p.strategies = strategies;
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setParams (p);
  ss.setInputCloud (cloud);
  ss.setRoomYaw (yaw);
  ss.setFloorHeight (kFloor);
  OrientedBox3DVector props;
  ss.compute (props);
  if (result)
    *result = ss.getResult ();
  return props;
}

/** The boxes as exact (centroid, half size, yaw) keys. */
std::set<std::vector<float>>
boxKeys (const OrientedBox3DVector& boxes)
{
  std::set<std::vector<float>> keys;
  for (const OrientedBox3D& b : boxes)
    keys.insert ({b.centroid.x (), b.centroid.y (), b.centroid.z (), b.half_size.x (), b.half_size.y (),
                  b.half_size.z (), b.yaw ()});
  return keys;
}

/** The strategy that the defaults had before the diversification (RGB, k 300, planes over 10% split). */
std::vector<SegmentationStrategy>
singleStrategy ()
{
  return {{SegmentationColorSpace::RGB, 300.f, 0.1f, 1.f}};
}

} // namespace

TEST (SelectiveSearch3D, DoorInAWallIsRecalled)
{
  // a dark door in the right wall (x = 2.4), its front 2.5 cm proud of the wall: coplanar with the wall within the
  // plane tolerance, so only colour separates it. Ground truth: the whole 6 cm thick panel, as the generator
  // annotates doors.
  std::vector<SolidBox> solids = furniture ();
  solids.push_back ({{2.375f, 3.0f, kFloor}, {2.435f, 3.85f, kFloor + 2.0f}, {70, 50, 40}});
  struct Case
  {
    float noise, holes;
  };
  for (const Case c : {Case{0.f, 0.f}, Case{0.01f, 0.15f}}) {
    OrientedBox3DVector gt;
    const auto cloud = renderRoom (160, 120, 0.f, solids, &gt, c.noise, 3);
    std::mt19937 rng (5); // Kinect-like dropouts
    std::uniform_real_distribution<float> uni (0.f, 1.f);
    for (auto& p : *cloud)
      if (uni (rng) < c.holes)
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN ();
    const float now = bestIoU (gt.back (), runStrategies (cloud, 0.f, defaultSegmentationStrategies ()));
    EXPECT_GE (now, 0.35f) << "noise " << c.noise << ", holes " << c.holes;
    if (c.holes > 0.f) {
      // noisy depth with dropouts: the wall is no plane but one Euclidean cluster with the door in it, which the
      // single strategy of before never split (pinned: seeded scene)
      const float before = bestIoU (gt.back (), runStrategies (cloud, 0.f, singleStrategy ()));
      EXPECT_LT (before, 0.25f);
    }
  }
}

TEST (SelectiveSearch3D, MoreStrategiesNeverLoseABoxOfOneStrategy)
{
  const auto cloud = renderRoom (96, 72, 0.1f, furniture (), nullptr, 0.004f, 11);
  SelectiveSearchParams p;
  p.duplicate_iou = 1.f; // nothing is a duplicate: every box of every hierarchy comes out
  p.max_proposals = -1;
  const std::vector<SegmentationStrategy> all = defaultSegmentationStrategies ();
  ASSERT_GE (all.size (), 3u);
  SelectiveSearchResult r_all;
  const auto pooled = boxKeys (runStrategies (cloud, 0.1f, all, p, &r_all));
  EXPECT_LE (static_cast<int> (pooled.size ()), r_all.num_boxes_before_duplicates);
  std::size_t largest_single = 0;
  for (std::size_t s = 0; s < all.size (); ++s) {
    SelectiveSearchResult r_one;
    const auto one = boxKeys (runStrategies (cloud, 0.1f, {all[s]}, p, &r_one));
    ASSERT_FALSE (one.empty ());
    for (const auto& k : one)
      ASSERT_TRUE (pooled.count (k)) << "strategy " << s << " found a box that the pooled strategies lost";
    largest_single = std::max (largest_single, one.size ());
    EXPECT_LE (r_one.num_boxes_before_duplicates, r_all.num_boxes_before_duplicates);
  }
  EXPECT_GT (pooled.size (), largest_single) << "the strategies should add boxes to each other";
  // one hierarchy per (strategy, weighting) unless an exact repeat; each has 2 n - 1 regions for n segments of a
  // connected image at most
  ASSERT_EQ (r_all.hierarchy_strategy.size (), r_all.hierarchies.size ());
  EXPECT_LE (r_all.hierarchies.size (), all.size () * p.weightings.size ());
  EXPECT_GE (r_all.hierarchies.size (), p.weightings.size ());
  for (std::size_t h = 0; h < r_all.hierarchies.size (); ++h) {
    const int s = r_all.hierarchy_strategy[h];
    ASSERT_GE (s, 0);
    ASSERT_LT (s, static_cast<int> (all.size ()));
    EXPECT_LE (r_all.hierarchies[h].size (),
               2u * static_cast<std::size_t> (r_all.strategy_segments[static_cast<std::size_t> (s)].num_labels));
  }
}

TEST (SelectiveSearch3D, StrategiesAreDeterministicUnderASeed)
{
  const auto cloud = renderRoom (96, 72, 0.f, furniture (), nullptr, 0.004f, 13);
  SelectiveSearchParams p;
  p.seed = 42;
  const auto a = runStrategies (cloud, 0.f, defaultSegmentationStrategies (), p);
  const auto b = runStrategies (cloud, 0.f, defaultSegmentationStrategies (), p);
  ASSERT_FALSE (a.empty ());
  ASSERT_EQ (a.size (), b.size ());
  for (std::size_t k = 0; k < a.size (); ++k) {
    ASSERT_EQ (a[k].centroid, b[k].centroid) << k;
    ASSERT_EQ (a[k].half_size, b[k].half_size) << k;
    ASSERT_EQ (a[k].score, b[k].score) << k;
  }
  p.seed = 43;
  const auto c = runStrategies (cloud, 0.f, defaultSegmentationStrategies (), p);
  bool differs = c.size () != a.size ();
  for (std::size_t k = 0; !differs && k < a.size (); ++k)
    differs = !(c[k].centroid == a[k].centroid && c[k].half_size == a[k].half_size);
  EXPECT_TRUE (differs) << "another seed should rank the pooled boxes differently";
}

TEST (SelectiveSearch3D, ColourSpacesChangeTheHistogramsNotTheGeometry)
{
  const auto cloud = renderRoom (96, 72, 0.f, furniture (), nullptr, 0.002f, 17);
  // one strategy per colour space with nothing split: the same segmentation, different colour histograms
  SelectiveSearchResult r;
  runStrategies (cloud, 0.f,
                 {{SegmentationColorSpace::RGB, 300.f, 2.f, 2.f},
                  {SegmentationColorSpace::HSV, 300.f, 2.f, 2.f},
                  {SegmentationColorSpace::LAB, 300.f, 2.f, 2.f}},
                 {}, &r);
  ASSERT_EQ (r.strategy_segments.size (), 3u);
  EXPECT_EQ (r.strategy_segments[1].labels, r.strategy_segments[0].labels);
  EXPECT_EQ (r.strategy_segments[2].labels, r.strategy_segments[0].labels);
  // the weightings without colour are not grouped again for HSV and Lab: 5 + 2 + 2 hierarchies
  const std::size_t colour_weightings = 2; // [1,0,0,0] and [1,1,1,1]
  EXPECT_EQ (r.hierarchies.size (), 5u + 2u * colour_weightings);
  for (std::size_t h = 5; h < r.hierarchies.size (); ++h)
    EXPECT_NE (defaultWeightings ()[static_cast<std::size_t> (r.hierarchy_weighting[h])].color, 0.f);
}

TEST (SelectiveSearch3D, InvalidStrategiesAreRejected)
{
  const auto cloud = renderRoom (40, 30, 0.f, furniture (), nullptr);
  auto expectError = [&] (const std::vector<SegmentationStrategy>& st, const std::string& words) {
    try {
      runStrategies (cloud, 0.f, st);
      ADD_FAILURE () << "no error for " << words;
    } catch (const InvalidInput& e) {
      EXPECT_NE (std::string (e.what ()).find (words), std::string::npos) << e.what ();
    }
  };
  expectError ({}, "strategies must not be empty");
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  expectError ({{SegmentationColorSpace::RGB, 0.f, 0.1f, 1.f}}, "strategies[0].graph_k");
  expectError ({{}, {SegmentationColorSpace::RGB, nan, 0.1f, 1.f}}, "strategies[1].graph_k");
  expectError ({{SegmentationColorSpace::HSV, 300.f, 0.f, 1.f}}, "strategies[0].split_fraction");
  expectError ({{SegmentationColorSpace::HSV, 300.f, -0.5f, 1.f}}, "strategies[0].split_fraction");
  expectError ({{SegmentationColorSpace::LAB, 300.f, 0.1f, 0.f}}, "strategies[0].cluster_split_fraction");
  expectError ({{SegmentationColorSpace::LAB, 300.f, 0.1f, nan}}, "strategies[0].cluster_split_fraction");
  expectError ({{static_cast<SegmentationColorSpace> (7), 300.f, 0.1f, 1.f}}, "strategies[0].color_space");
  // names
  for (const SegmentationColorSpace c :
       {SegmentationColorSpace::RGB, SegmentationColorSpace::HSV, SegmentationColorSpace::LAB})
    EXPECT_EQ (colorSpaceFromName (colorSpaceName (c)), c);
  EXPECT_EQ (colorSpaceFromName ("Lab"), SegmentationColorSpace::LAB);
  EXPECT_THROW (colorSpaceFromName ("ycrcb"), InvalidInput);
}

#if defined(DSS_HAVE_IO) && defined(DSS_HAVE_SYNTHETIC)
TEST (SelectiveSearch3D, DoorOfAHeldOutSyntheticSceneIsRecalled)
{
  // held-out scene 7 of seed 11 (a Kinect v1 bathroom, one of dss_3dss --synthetic 60 --seed 11): its far wall
  // fails as a plane, so the dark door and the wall beside it are one Euclidean cluster; room yaw and floor
  // estimated as dss_3dss does
  SyntheticSceneGenerator::Params gp;
  gp.seed = 11;
  gp.class_mix = SyntheticSceneGenerator::ClassMix::NATURAL; // the mix the scene was picked from
  const SyntheticSceneGenerator gen (gp);
  ASSERT_TRUE (gen.isTestScene (7));
  const RGBDFrame f = gen.generate (7);
  const OrientedBox3D* door = nullptr;
  for (const OrientedBox3D& b : f.boxes)
    if (b.label == classLabel ("door"))
      door = &b;
  // the scene this test was written for (the generator is compiler-independent: test_synthetic's
  // SameScenesUnderEveryCompiler); if the generator changes, pick a held-out scene with such a door again
  ASSERT_NE (door, nullptr) << f.name << " has no door: the synthetic generator changed";
  ASSERT_EQ (f.name, "synth_kv1_0000007");
  ASSERT_LT ((door->centroid - Eigen::Vector3f (-1.2052f, 2.7075f, -0.6246f)).norm (), 0.01f)
      << "the door of " << f.name << " moved: the synthetic generator changed";
  auto best = [&] (const std::vector<SegmentationStrategy>& strategies) {
    SelectiveSearchParams p;
    p.strategies = strategies;
    SelectiveSearch3D<pcl::PointXYZRGB> ss;
    ss.setParams (p);
    ss.setInputCloud (frameToCloud (f, PointFrame::UPRIGHT));
    OrientedBox3DVector props;
    ss.compute (props);
    return bestIoU (*door, props);
  };
  const float now = best (defaultSegmentationStrategies ());
  const float before = best (singleStrategy ());
  EXPECT_GE (now, 0.25f);
  EXPECT_LT (before, 0.25f);
}
#endif

TEST (SelectiveSearch3D, IndicesAreHonoured)
{
  // the indexed points only: the same proposals as on the cloud whose other points are missing
  const auto cloud = renderRoom (120, 90, 0.f, furniture (), nullptr, 0.001f, 3);
  auto indices = pcl::make_shared<pcl::Indices> ();
  auto masked = pcl::make_shared<Cloud> (*cloud);
  for (int v = 0; v < 90; ++v)
    for (int u = 0; u < 120; ++u) {
      const int i = v * 120 + u;
      if (u >= 50)
        indices->push_back (i);
      else
        (*masked)[static_cast<std::size_t> (i)].x = (*masked)[static_cast<std::size_t> (i)].y
            = (*masked)[static_cast<std::size_t> (i)].z = std::numeric_limits<float>::quiet_NaN ();
    }
  auto run = [] (const Cloud::Ptr& c, const pcl::IndicesPtr& idx) {
    SelectiveSearch3D<pcl::PointXYZRGB> ss;
    ss.setInputCloud (c);
    if (idx)
      ss.setIndices (idx);
    OrientedBox3DVector props;
    ss.compute (props); // room yaw and floor estimated: from the indexed points too
    return std::make_pair (props, ss.getResult ());
  };
  const auto [with_indices, r1] = run (cloud, indices);
  const auto [on_masked, r2] = run (masked, nullptr);
  const auto [whole, r3] = run (cloud, nullptr);
  EXPECT_EQ (r1.num_valid_points, static_cast<int> (indices->size ()));
  EXPECT_EQ (r1.num_valid_points, r2.num_valid_points);
  EXPECT_EQ (r1.floor_height, r2.floor_height);
  EXPECT_EQ (r1.room_yaw, r2.room_yaw);
  ASSERT_EQ (with_indices.size (), on_masked.size ());
  for (std::size_t k = 0; k < with_indices.size (); ++k) {
    EXPECT_TRUE (with_indices[k].centroid == on_masked[k].centroid) << k;
    EXPECT_TRUE (with_indices[k].half_size == on_masked[k].half_size) << k;
    EXPECT_TRUE (with_indices[k].basis == on_masked[k].basis) << k;
  }
  // and the indices mattered: the whole cloud has more points, and boxes left of the indexed part
  EXPECT_GT (r3.num_valid_points, r1.num_valid_points);
  float min_x_whole = std::numeric_limits<float>::max (), min_x_indexed = std::numeric_limits<float>::max ();
  for (const auto& b : whole)
    min_x_whole = std::min (min_x_whole, b.centroid.x ());
  for (const auto& b : with_indices)
    min_x_indexed = std::min (min_x_indexed, b.centroid.x ());
  EXPECT_LT (min_x_whole, min_x_indexed - 0.3f);
  // an index outside the cloud is an error naming it
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (cloud);
  ss.setIndices (pcl::make_shared<pcl::Indices> (pcl::Indices{0, 1, static_cast<int> (cloud->size ())}));
  OrientedBox3DVector props;
  try {
    ss.compute (props);
    ADD_FAILURE () << "no error for an index outside the cloud";
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("outside the cloud"), std::string::npos) << e.what ();
  }
}

TEST (SelectiveSearch3D, CoreOnPlainArraysGivesTheClassResult)
{
  // the PCL-free core on the frame's arrays and planarSegmentation's output = the PCL class
  const auto cloud = renderRoom (120, 90, 0.2f, furniture (), nullptr, 0.001f, 4);
  SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (cloud);
  ss.setRoomYaw (0.2f);
  ss.setFloorHeight (kFloor);
  OrientedBox3DVector props;
  ss.compute (props);
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgb;
  for (const auto& p : *cloud) {
    xyz.insert (xyz.end (), {p.x, p.y, p.z});
    rgb.insert (rgb.end (), {p.r, p.g, p.b});
  }
  SelectiveSearchFrame frame;
  frame.width = static_cast<int> (cloud->width);
  frame.height = static_cast<int> (cloud->height);
  frame.xyz = xyz.data ();
  frame.rgb = rgb.data ();
  const SelectiveSearchParams params;
  const PlanarSegmentation planar = planarSegmentation (frame, params);
  EXPECT_EQ (planar.num_planes, ss.getResult ().num_planes);
  EXPECT_GT (planar.num_planes, 0);
  EXPECT_GT (planar.num_clusters, 0);
  SelectiveSearchResult result;
  const OrientedBox3DVector core = selectiveSearch3D (frame, planar, 0.2f, kFloor, params, &result);
  ASSERT_EQ (core.size (), props.size ());
  for (std::size_t k = 0; k < core.size (); ++k) {
    EXPECT_TRUE (core[k].centroid == props[k].centroid) << k;
    EXPECT_TRUE (core[k].half_size == props[k].half_size) << k;
    EXPECT_EQ (core[k].score, props[k].score) << k;
  }
  EXPECT_EQ (result.segments.labels, ss.getResult ().segments.labels);
}
