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
#include <thread>

using namespace pcl::dss;

namespace {
const SensorType kAll[] = {SensorType::KINECT_V1, SensorType::KINECT_V2, SensorType::XTION, SensorType::REALSENSE};

/** Ideal input over the given per-pixel arrays. */
IdealDepthInput
inputOf (int W, int H, const std::vector<float>& depth, const std::vector<float>& cosi, const std::vector<float>& ir,
         const std::vector<std::uint8_t>& shadow)
{
  IdealDepthInput in;
  in.width = W;
  in.height = H;
  in.depth = depth.data ();
  in.cos_incidence = cosi.data ();
  in.ir_absorption = ir.data ();
  in.shadow = shadow.data ();
  return in;
}

/** Ideal input of one flat surface at depth \a z, facing the camera. */
struct FlatWall
{
  std::vector<float> depth, cosi;
  IdealDepthInput in;
  FlatWall (int W, int H, float z) : depth (static_cast<std::size_t> (W) * H, z), cosi (depth.size (), 1.f)
  {
    in.width = W;
    in.height = H;
    in.depth = depth.data ();
    in.cos_incidence = cosi.data ();
  }
};

/** Share of missing pixels in the rectangle [u0, u1) x [v0, v1). */
double
missingShare (const std::vector<float>& out, int W, int u0, int u1, int v0, int v1)
{
  long miss = 0, n = 0;
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u, ++n)
      miss += out[static_cast<std::size_t> (v) * W + u] == 0.f;
  return n ? static_cast<double> (miss) / n : 0.0;
}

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
  IdealDepthInput in = inputOf (W, H, depth, cosi, ir, shadow);
  const DepthSensorModel no_random = m.withoutRandomHoles ();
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

TEST (SensorModel, DeterministicAndThreadIndependent)
{
  // a busy input: steps in depth, slanted and absorbing patches, shadows, several surfaces
  const int W = 320, H = 240;
  std::vector<float> depth (W * H), cosi (W * H), ir (W * H, 0.f);
  std::vector<std::uint8_t> shadow (W * H, 0);
  std::vector<std::int32_t> surface (W * H);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int i = v * W + u, cell = (u / 40) + 8 * (v / 40);
      depth[i] = 1.f + 0.4f * (cell % 9);
      cosi[i] = 0.05f + 0.95f * ((cell * 7) % 10) / 9.f;
      ir[i] = (cell % 5 == 0) ? 0.6f : 0.f;
      shadow[i] = (cell % 11 == 3);
      surface[i] = cell;
    }
  IdealDepthInput in = inputOf (W, H, depth, cosi, ir, shadow);
  in.surface = surface.data ();
  const int n = 6;
  for (SensorType t : kAll) {
    const DepthSensorModel m = DepthSensorModel::preset (t);
    std::vector<std::vector<float>> seq (n), par (n);
    for (int k = 0; k < n; ++k)
      simulateDepthSensor (m, in, 1000 + k, seq[k]);
    std::vector<std::thread> pool;
    for (int th = 0; th < 3; ++th)
      pool.emplace_back ([&, th] {
        for (int k = n - 1 - th; k >= 0; k -= 3)
          simulateDepthSensor (m, in, 1000 + k, par[k]);
      });
    for (auto& th : pool)
      th.join ();
    for (int k = 0; k < n; ++k) {
      EXPECT_EQ (seq[k], par[k]) << sensorName (t) << " seed " << 1000 + k;
      if (k > 0) {
        EXPECT_NE (seq[k], seq[k - 1]) << sensorName (t);
      }
    }
  }
}

TEST (SensorModel, HoleShareOnAFlatWallFollowsTheModel)
{
  // a frontal wall at half the range: the blob share there is the frame's hole rate times the patch factor of
  // mean 1, so over many frames the interior loses about the mean hole rate (a little less: the factor is
  // clipped at 1) and the far-range loss (1/16 of far_dropout); with the border bands the whole frame loses
  // between 10 % and 40 %
  for (SensorType t : kAll) {
    const DepthSensorModel m = DepthSensorModel::preset (t);
    const int W = m.intrinsics.width, H = m.intrinsics.height;
    FlatWall wall (W, H, 0.5f * m.max_range);
    double interior = 0.0, all = 0.0, lo = 1.0, hi = 0.0;
    const int frames = 24;
    std::vector<float> out;
    for (int k = 0; k < frames; ++k) {
      simulateDepthSensor (m, wall.in, 77 + k, out);
      const double in_share = missingShare (out, W, W / 8, W - W / 8, H / 8, H - H / 8);
      interior += in_share / frames;
      all += missingShare (out, W, 0, W, 0, H) / frames;
      lo = std::min (lo, in_share);
      hi = std::max (hi, in_share);
    }
    const double rate = 1.0 - (1.0 - 0.5 * (m.hole_rate_min + m.hole_rate_max)) * (1.0 - m.far_dropout / 16.0);
    EXPECT_GT (interior, 0.75 * rate) << sensorName (t);
    EXPECT_LT (interior, 1.25 * rate) << sensorName (t); // the patches make frames differ a lot
    EXPECT_GT (all, interior) << sensorName (t);         // the border bands add to it
    EXPECT_GT (all, 0.10) << sensorName (t);
    EXPECT_LT (all, 0.40) << sensorName (t);
    EXPECT_GT (hi - lo, 0.5 * (m.hole_rate_max - m.hole_rate_min)) << sensorName (t); // frames differ
    // without the random losses a frontal wall keeps every pixel
    simulateDepthSensor (m.withoutRandomHoles (), wall.in, 77, out);
    EXPECT_EQ (missingShare (out, W, 0, W, 0, H), 0.0) << sensorName (t);
  }
}

TEST (SensorModel, BorderBandsOfEachSensor)
{
  // the bands alone (no blobs): each side with a hard band loses its outer columns / rows completely, in every
  // row / column, and no more than its widest ragged band plus its ramp; a ramp alone loses about its amplitude
  // at the border; sides without a band keep their pixels
  for (SensorType t : kAll) {
    DepthSensorModel m = DepthSensorModel::preset (t);
    m.hole_rate_min = m.hole_rate_max = 0.f;
    m.far_dropout = 0.f;
    const int W = m.intrinsics.width, H = m.intrinsics.height;
    FlatWall wall (W, H, 2.f);
    const BorderBand bands[4] = {m.border_left, m.border_right, m.border_top, m.border_bottom};
    int with_band = 0;
    for (std::uint64_t seed : {3u, 4u, 5u}) {
      std::vector<float> out;
      simulateDepthSensor (m, wall.in, seed, out);
      for (int s = 0; s < 4; ++s) {
        const BorderBand& b = bands[s];
        const int extent = s < 2 ? W : H;
        const int full = static_cast<int> ((1.f - m.border_raggedness) * b.hard_min * extent);
        const int reach
            = static_cast<int> (std::ceil ((1.f + m.border_raggedness) * b.hard_max * extent + b.soft * extent));
        // the k-th line from side s, in its middle half (away from the other sides' bands)
        auto line = [&] (int k) {
          switch (s) {
          case 0:
            return missingShare (out, W, k, k + 1, H / 4, H - H / 4);
          case 1:
            return missingShare (out, W, W - 1 - k, W - k, H / 4, H - H / 4);
          case 2:
            return missingShare (out, W, W / 4, W - W / 4, k, k + 1);
          default:
            return missingShare (out, W, W / 4, W - W / 4, H - 1 - k, H - k);
          }
        };
        for (int k = 0; k < full; ++k)
          ASSERT_EQ (line (k), 1.0) << sensorName (t) << " side " << s << " line " << k;
        EXPECT_EQ (line (reach + 1), 0.0) << sensorName (t) << " side " << s;
        if (b.hard_max == 0.f && (b.soft == 0.f || b.soft_amp == 0.f)) {
          EXPECT_EQ (line (0), 0.0) << sensorName (t) << " side " << s;
        }
        if (b.hard_max > 0.f || b.soft_amp > 0.f) {
          EXPECT_GT (line (0), b.hard_min > 0.f ? 0.99 : 0.5 * b.soft_amp) << sensorName (t) << " side " << s;
          with_band += line (0) > 0.2;
        }
      }
    }
    EXPECT_GT (with_band, 0) << sensorName (t) << ": every sensor has a registration or matching band";
  }
  // Kinect v1: the right band (registration), Kinect v2: ragged loss towards the right border
  const DepthSensorModel kv1 = DepthSensorModel::preset (SensorType::KINECT_V1),
                         kv2 = DepthSensorModel::preset (SensorType::KINECT_V2);
  EXPECT_GT (kv1.border_right.hard_min, 0.02f);
  EXPECT_GT (kv2.border_right.soft * kv2.border_right.soft_amp, 0.03f);
}

TEST (SensorModel, HolesAreSpatiallyCorrelated)
{
  // salt noise of share p has rows of missing runs of mean length 1 / (1 - p) and a missing pixel's neighbour
  // below is missing with probability p; the blobs are much longer and their neighbours much likelier lost
  for (SensorType t : kAll) {
    DepthSensorModel m = DepthSensorModel::preset (t).withoutRandomHoles ();
    m.hole_rate_min = m.hole_rate_max = 0.2f;
    const int W = 640, H = 480;
    FlatWall wall (W, H, 0.5f * m.max_range);
    std::vector<float> out;
    simulateDepthSensor (m, wall.in, 11, out);
    long runs = 0, run_px = 0, miss = 0, both = 0;
    for (int v = 0; v < H; ++v) {
      int run = 0;
      for (int u = 0; u < W; ++u) {
        const bool lost = out[v * W + u] == 0.f;
        if (lost) {
          ++run;
          ++miss;
          if (v + 1 < H)
            both += out[(v + 1) * W + u] == 0.f;
        }
        if ((!lost || u + 1 == W) && run > 0) {
          ++runs;
          run_px += run;
          run = 0;
        }
      }
    }
    const double p = static_cast<double> (miss) / (W * H);
    ASSERT_GT (p, 0.05) << sensorName (t);
    ASSERT_GT (runs, 0);
    const double mean_run = static_cast<double> (run_px) / runs, salt_run = 1.0 / (1.0 - p);
    EXPECT_GT (mean_run, 2.5 * salt_run) << sensorName (t) << " share " << p;
    EXPECT_GT (static_cast<double> (both) / miss, 0.5) << sensorName (t) << " share " << p;
    EXPECT_GT (static_cast<double> (both) / miss, 2.0 * p) << sensorName (t);
  }
}

TEST (SensorModel, LossGrowsWithRangeIncidenceAndAbsorption)
{
  // blobs, far loss, grazing and IR absorption all raise the share lost on a wall
  const DepthSensorModel m = DepthSensorModel::preset (SensorType::KINECT_V1);
  const int W = 400, H = 300;
  auto share = [&] (float z, float c, float ir_value) {
    FlatWall wall (W, H, z);
    std::fill (wall.cosi.begin (), wall.cosi.end (), c);
    std::vector<float> ir (wall.depth.size (), ir_value);
    wall.in.ir_absorption = ir.data ();
    double s = 0.0;
    std::vector<float> out;
    for (int k = 0; k < 8; ++k) {
      simulateDepthSensor (m, wall.in, 500 + k, out);
      s += missingShare (out, W, W / 8, W - W / 8, H / 8, H - H / 8) / 8;
    }
    return s;
  };
  const double base = share (1.5f, 1.f, 0.f);
  EXPECT_GT (share (0.95f * m.max_range, 1.f, 0.f), base + 0.1);
  EXPECT_GT (share (1.5f, 0.25f, 0.f), base + 0.15);
  const double absorbing = share (1.5f, 1.f, 0.5f);
  EXPECT_GT (absorbing, base + 0.3);
  EXPECT_NEAR (absorbing, 1.0 - 0.5 * (1.0 - base), 0.05); // independent causes multiply the kept share
}

TEST (SensorModel, NoiseMatchesTheFormulaAndPublishedModels)
{
  // a flat wall whose true depth sweeps several quantisation steps (so the phase of the steps averages out):
  // the residual measured - true has mean ~0 and the deviation of DepthSensorModel::depthSigma, which is close to
  // the published axial noise: Kinect v1 (Nguyen, Izadi, Lovell 2012) 1.2 mm + 1.9 mm (z - 0.4)^2 / m^2 within
  // 20 %; Kinect v2 (time of flight; Fankhauser et al. 2015) about 1.5 mm at 1 m and 4 mm at 4 m
  struct Case
  {
    SensorType t;
    float z;
    double published; // m
    double tolerance; // relative
  } cases[] = {{SensorType::KINECT_V1, 1.f, 0.0012 + 0.0019 * 0.36, 0.2},
               {SensorType::KINECT_V1, 2.f, 0.0012 + 0.0019 * 2.56, 0.2},
               {SensorType::KINECT_V1, 3.f, 0.0012 + 0.0019 * 6.76, 0.2},
               {SensorType::KINECT_V1, 4.f, 0.0012 + 0.0019 * 12.96, 0.2},
               {SensorType::KINECT_V2, 1.f, 0.0015, 0.3},
               {SensorType::KINECT_V2, 4.f, 0.0043, 0.3}};
  for (const Case& c : cases) {
    const DepthSensorModel m = DepthSensorModel::preset (c.t).withoutRandomHoles ();
    const int W = 400, H = 400;
    const float fb = m.intrinsics.fx * m.baseline;
    // three quantisation steps of depth at c.z (ToF: 1 cm), spread over the rows; edges stay below threshold
    const float sweep = m.disparity_based ? 3.f * c.z * c.z * m.disparity_step / fb : 0.01f;
    FlatWall wall (W, H, c.z);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        wall.depth[v * W + u] = c.z + sweep * (v + u / static_cast<float> (W)) / H;
    std::vector<float> out;
    simulateDepthSensor (m, wall.in, 99, out);
    double sum = 0.0, sum2 = 0.0;
    long n = 0;
    for (std::size_t i = 0; i < out.size (); ++i)
      if (out[i] > 0.f) {
        const double r = static_cast<double> (out[i]) - wall.depth[i];
        sum += r;
        sum2 += r * r;
        ++n;
      }
    ASSERT_GT (n, W * H / 2);
    const double mean = sum / n, sd = std::sqrt (std::max (0.0, sum2 / n - mean * mean));
    const double formula = m.depthSigma (c.z + 0.5f * sweep);
    EXPECT_NEAR (sd, formula, 0.06 * formula) << sensorName (c.t) << " z " << c.z;
    EXPECT_LT (std::abs (mean), 0.1 * formula + 1e-4) << sensorName (c.t) << " z " << c.z;
    EXPECT_NEAR (sd, c.published, c.tolerance * c.published) << sensorName (c.t) << " z " << c.z;
  }
  // the formula itself: quadratic in z for disparity sensors, a + b z^2 for time of flight
  const DepthSensorModel kv1 = DepthSensorModel::preset (SensorType::KINECT_V1);
  EXPECT_NEAR (kv1.depthSigma (4.f) / kv1.depthSigma (1.f), 16.f, 1e-3f);
  const DepthSensorModel kv2 = DepthSensorModel::preset (SensorType::KINECT_V2);
  EXPECT_NEAR (kv2.depthSigma (2.f) - kv2.depthSigma (0.f + 1e-6f), 0.98872f * 4.f * kv2.tof_noise_quad, 1e-6f);
}
