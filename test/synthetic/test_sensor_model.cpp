/*
 * pcl_dss: tests of pcl/dss/synthetic/sensor_model.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/synthetic/sensor_model.h>

#include <gtest/gtest.h>

#include "dss_test_utils.h"

#include <cmath>
#include <random>
#include <set>

using namespace pcl::dss;

namespace {
const SensorType kAll[] = {SensorType::KINECT_V1, SensorType::KINECT_V2, SensorType::XTION, SensorType::REALSENSE};

} // namespace

TEST (SensorModel, PresetsAreSunRgbdSensors)
{
  // image sizes and focal lengths of SUN RGB-D's four sensors (the numbers)
  struct Expect
  {
    SensorType t;
    const char* name;
    int w, h;
    float fx;
  } expect[] = {{SensorType::KINECT_V1, "kv1", 561, 427, 518.858f},
                {SensorType::KINECT_V2, "kv2", 730, 530, 529.5f},
                {SensorType::XTION, "xtion", 591, 441, 570.342f},
                {SensorType::REALSENSE, "realsense", 681, 531, 693.745f}};
  for (const auto& e : expect) {
    const DepthSensorModel m = DepthSensorModel::preset (e.t);
    EXPECT_EQ (m.intrinsics.width, e.w);
    EXPECT_EQ (m.intrinsics.height, e.h);
    EXPECT_NEAR (m.intrinsics.fx, e.fx, 1e-3f);
    EXPECT_EQ (m.intrinsics.pixel_offset, 1.f);
    EXPECT_TRUE (m.intrinsics.isValid ());
    // principal point inside the image
    EXPECT_GT (m.intrinsics.cx, 0.3f * e.w);
    EXPECT_LT (m.intrinsics.cx, 0.7f * e.w);
    EXPECT_EQ (sensorName (e.t), e.name);
    SensorType back;
    ASSERT_TRUE (sensorFromName (e.name, back));
    EXPECT_EQ (back, e.t);
    EXPECT_LT (m.min_range, m.max_range);
  }
  SensorType t;
  EXPECT_FALSE (sensorFromName ("kinect", t));
  EXPECT_FALSE (sensorFromName ("", t));
}

TEST (SensorModel, DisparityQuantisationGrowsWithDistance)
{
  const DepthSensorModel m = DepthSensorModel::preset (SensorType::KINECT_V1);
  ASSERT_TRUE (m.disparity_based);
  const float fb = m.intrinsics.fx * m.baseline;
  for (float z0 : {1.f, 2.f, 3.f, 4.f}) {
    // the measured levels in a small window around z0, found by a fine sweep
    std::set<float> levels;
    for (float z = z0; z < z0 + 0.2f * z0 * z0 / 4.f + 0.05f; z += 1e-4f)
      levels.insert (m.measure (z, 0.f));
    ASSERT_GE (levels.size (), 2u);
    std::vector<float> lv (levels.begin (), levels.end ());
    // every level is fb / (k * step) for an integer k
    for (float l : lv) {
      const double k = fb / l / m.disparity_step;
      EXPECT_NEAR (k, std::round (k), 1e-3 * k);
    }
    // spacing between neighbouring levels ~ z^2 * step / fb (derivative of fb / d)
    const float spacing = lv[1] - lv[0];
    const float expected = lv[0] * lv[0] * m.disparity_step / fb;
    EXPECT_NEAR (spacing, expected, 0.1f * expected) << "z0 " << z0;
  }
  // Kinect v1: about 3 cm steps at 3 m
  const float at3 = 9.f * m.disparity_step / fb;
  EXPECT_GT (at3, 0.02f);
  EXPECT_LT (at3, 0.04f);
}

TEST (SensorModel, MaxDepthErrorBoundsEveryMeasurement)
{
  std::mt19937 rng (pcl::dss::test::testSeed ());
  std::uniform_real_distribution<float> Z (0.4f, 7.f), N (-2.5f, 2.5f);
  for (SensorType t : kAll) {
    const DepthSensorModel m = DepthSensorModel::preset (t);
    float prev = 0.f;
    for (float z = 0.5f; z < 6.f; z += 0.5f) { // the bound grows with distance
      EXPECT_GT (m.maxDepthError (z), prev);
      prev = m.maxDepthError (z);
    }
    for (int k = 0; k < 2000; ++k) {
      const float z = Z (rng);
      const float noise = N (rng) * (m.disparity_based ? m.disparity_noise : 1.f);
      const float meas = m.measure (z, noise);
      ASSERT_GT (meas, 0.f);
      EXPECT_LE (std::abs (meas - z), m.maxDepthError (z)) << sensorName (t) << " z " << z;
    }
  }
}

TEST (SensorModel, SimulatedWallHasNoiseWithinBoundsAndFewHoles)
{
  for (SensorType t : kAll) {
    const DepthSensorModel m = DepthSensorModel::preset (t);
    const int W = 200, H = 150;
    const float z = 2.f;
    std::vector<float> depth (W * H, z), cosi (W * H, 1.f);
    IdealDepthInput in;
    in.width = W;
    in.height = H;
    in.depth = depth.data ();
    in.cos_incidence = cosi.data ();
    std::vector<float> out;
    simulateDepthSensor (m, in, 42, out);
    ASSERT_EQ (out.size (), depth.size ());
    double sum = 0.0;
    int n = 0;
    for (float d : out)
      if (d > 0.f) {
        EXPECT_LE (std::abs (d - z), m.maxDepthError (z));
        sum += d;
        ++n;
      }
    // random dropouts and blobs only: a small share
    const double miss = 1.0 - static_cast<double> (n) / out.size ();
    EXPECT_LT (miss, 0.2) << sensorName (t);
    EXPECT_GT (miss, 0.0) << sensorName (t);
    EXPECT_NEAR (sum / n, z, 0.5 * m.maxDepthError (z)) << sensorName (t); // unbiased on average
    // deterministic in the seed, and the seed matters
    std::vector<float> again, other;
    simulateDepthSensor (m, in, 42, again);
    simulateDepthSensor (m, in, 43, other);
    EXPECT_EQ (out, again);
    EXPECT_NE (out, other);
  }
}

TEST (SensorModel, MissingWhereSensorsSeeNothing)
{
  const DepthSensorModel m = DepthSensorModel::preset (SensorType::KINECT_V1);
  const int W = 240, H = 40;
  std::vector<float> depth (W * H, 2.f), cosi (W * H, 1.f), ir (W * H, 0.f);
  std::vector<std::uint8_t> shadow (W * H, 0);
  // columns: [0,40) absorbing, [40,80) shadow, [80,120) grazing, [120,160) too far, [160,200) too near,
  // [200,240) a depth step at column 220 (edge)
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int i = v * W + u;
      if (u < 40)
        ir[i] = 1.f;
      else if (u < 80)
        shadow[i] = 1;
      else if (u < 120)
        cosi[i] = 0.5f * m.grazing_cos_min;
      else if (u < 160)
        depth[i] = m.max_range + 0.5f;
      else if (u < 200)
        depth[i] = 0.5f * m.min_range;
      else if (u >= 220)
        depth[i] = 3.5f;
    }
  IdealDepthInput in;
  in.width = W;
  in.height = H;
  in.depth = depth.data ();
  in.cos_incidence = cosi.data ();
  in.ir_absorption = ir.data ();
  in.shadow = shadow.data ();
  DepthSensorModel no_random = m;
  no_random.dropout_rate = 0.f;
  no_random.far_dropout = 0.f;
  no_random.dropout_blobs = 0;
  std::vector<float> out;
  simulateDepthSensor (no_random, in, 7, out);
  auto column_missing = [&] (int u0, int u1) {
    int miss = 0, n = 0;
    for (int v = 0; v < H; ++v)
      for (int u = u0; u < u1; ++u, ++n)
        miss += out[v * W + u] == 0.f;
    return static_cast<double> (miss) / n;
  };
  EXPECT_EQ (column_missing (0, 39), 1.0);
  EXPECT_EQ (column_missing (41, 79), 1.0);
  EXPECT_EQ (column_missing (81, 119), 1.0);
  EXPECT_EQ (column_missing (121, 159), 1.0);
  EXPECT_EQ (column_missing (161, 199), 1.0);
  // both sides of the step lose depth with about the edge probability; away from it nothing is lost
  const double at_edge = column_missing (219, 221);
  EXPECT_GT (at_edge, no_random.edge_drop - 0.2);
  EXPECT_LT (at_edge, no_random.edge_drop + 0.2);
  EXPECT_EQ (column_missing (203, 216), 0.0);
  EXPECT_EQ (column_missing (224, 239), 0.0);
  // soft grazing range: partial loss, more at flatter angles
  for (int i = 0; i < W * H; ++i) {
    depth[i] = 2.f;
    shadow[i] = 0;
    ir[i] = 0.f;
    cosi[i] = m.grazing_cos_min + (m.grazing_cos_soft - m.grazing_cos_min) * ((i % W) < W / 2 ? 0.25f : 0.75f);
  }
  simulateDepthSensor (no_random, in, 8, out);
  const double flat = column_missing (5, W / 2 - 5), steep = column_missing (W / 2 + 5, W - 5);
  EXPECT_NEAR (flat, 0.75, 0.1);
  EXPECT_NEAR (steep, 0.25, 0.1);
}

TEST (SensorModel, ScaledModelAndBadInput)
{
  const DepthSensorModel m = DepthSensorModel::preset (SensorType::KINECT_V2);
  const DepthSensorModel h = m.scaled (0.5f);
  EXPECT_EQ (h.intrinsics.width, 365);
  EXPECT_EQ (h.intrinsics.height, 265);
  EXPECT_FLOAT_EQ (h.intrinsics.fx, 0.5f * m.intrinsics.fx);
  // the same ray: the centre of full-resolution pixel block (2u, 2u + 1) is half-resolution pixel u
  const Eigen::Vector3f a = m.intrinsics.backProject (100.5f, 80.5f, 1.f),
                        b = h.intrinsics.backProject (50.f, 40.f, 1.f);
  EXPECT_NEAR ((a - b).norm (), 0.f, 1e-5f);
  EXPECT_THROW (m.scaled (0.f), InvalidInput);
  IdealDepthInput in;
  std::vector<float> out;
  EXPECT_THROW (simulateDepthSensor (m, in, 1, out), InvalidInput);
  std::vector<float> d (4, 1.f);
  in.depth = d.data ();
  in.width = 0;
  in.height = 4;
  EXPECT_THROW (simulateDepthSensor (m, in, 1, out), InvalidInput);
}
