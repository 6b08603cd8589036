/*
 * pcl_dss: tests of pcl/dss/synthetic/scene_generator.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <gtest/gtest.h>

#include "dss_test_utils.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <thread>

using namespace pcl::dss;

namespace {

SyntheticSceneGenerator::Params
smallParams (std::uint64_t seed, bool effects = true)
{
  SyntheticSceneGenerator::Params p;
  p.seed = seed;
  p.image_scale = 0.5f; // quarter of the pixels: the suite stays fast (also under ASan)
  p.sensor_effects = effects;
  return p;
}

struct Scene
{
  RGBDFrame frame;
  SyntheticSceneInfo info;
};

/** scenes generated once for the tests that only read them */
const std::vector<Scene>&
sharedScenes (bool effects)
{
  static std::vector<Scene> with, without;
  std::vector<Scene>& v = effects ? with : without;
  if (v.empty ()) {
    const SyntheticSceneGenerator gen (smallParams (pcl::dss::test::testSeed (2024), effects));
    const int n = effects ? 30 : 12;
    for (int k = 0; k < n; ++k) {
      Scene s;
      s.frame = gen.generate (static_cast<std::uint64_t> (k), &s.info);
      v.push_back (std::move (s));
    }
  }
  return v;
}

void
expectSameFrame (const RGBDFrame& a, const RGBDFrame& b)
{
  EXPECT_EQ (a.name, b.name);
  EXPECT_EQ (a.depth, b.depth);
  EXPECT_EQ (a.rgb, b.rgb);
  EXPECT_EQ (a.scene_type, b.scene_type);
  EXPECT_TRUE (a.camera.Rtilt == b.camera.Rtilt);
  ASSERT_EQ (a.boxes.size (), b.boxes.size ());
  for (std::size_t i = 0; i < a.boxes.size (); ++i) {
    EXPECT_TRUE (a.boxes[i].centroid == b.boxes[i].centroid);
    EXPECT_TRUE (a.boxes[i].basis == b.boxes[i].basis);
    EXPECT_TRUE (a.boxes[i].half_size == b.boxes[i].half_size);
    EXPECT_EQ (a.boxes[i].label, b.boxes[i].label);
  }
}

} // namespace

TEST (SyntheticSceneGenerator, SameSeedSameFrameBitForBit)
{
  for (const auto mix : {SyntheticSceneGenerator::ClassMix::BALANCED, SyntheticSceneGenerator::ClassMix::NATURAL}) {
    SyntheticSceneGenerator::Params p99 = smallParams (99), p100 = smallParams (100);
    p99.class_mix = p100.class_mix = mix;
    const SyntheticSceneGenerator g1 (p99), g2 (p99), g3 (p100);
    for (std::uint64_t k : {0ull, 5ull, 123456789ull}) {
      SyntheticSceneInfo i1, i2;
      const RGBDFrame a = g1.generate (k, &i1), b = g2.generate (k, &i2);
      expectSameFrame (a, b);
      EXPECT_EQ (i1.instance_ids, i2.instance_ids);
      // generating other scenes in between changes nothing (no hidden state)
      g1.generate (k + 1);
      expectSameFrame (a, g1.generate (k));
      // another seed gives another scene
      EXPECT_NE (a.depth, g3.generate (k).depth);
    }
  }
}

namespace {

/** FNV-1a over the bytes of a frame's depth, colour, Rtilt and boxes (bit patterns of the floats) */
std::uint64_t
frameHash (const RGBDFrame& f)
{
  std::uint64_t h = 1469598103934665603ull;
  auto bytes = [&] (const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*> (p);
    for (std::size_t i = 0; i < n; ++i)
      h = (h ^ c[i]) * 1099511628211ull;
  };
  bytes (f.depth.data (), f.depth.size () * sizeof (float));
  bytes (f.rgb.data (), f.rgb.size ());
  bytes (f.camera.Rtilt.data (), sizeof (float) * 9);
  for (const OrientedBox3D& b : f.boxes) {
    bytes (b.centroid.data (), sizeof (float) * 3);
    bytes (b.basis.data (), sizeof (float) * 9);
    bytes (b.half_size.data (), sizeof (float) * 3);
    bytes (&b.label, sizeof (b.label));
  }
  bytes (f.scene_type.data (), f.scene_type.size ());
  return h;
}

} // namespace

TEST (SyntheticSceneGenerator, SameScenesUnderEveryCompiler)
{
  // Scene k of a seed is meant to be one room everywhere, so that numbers measured on synthetic scenes (docs/,
  // bench/) can be reproduced with any compiler. C++ leaves the order of a call's arguments unspecified; the
  // generator draws one random number per statement so it does not depend on it. These hashes come from the GCC 12
  // build; the clang build of CI (ASan + UBSan) checks them too. A deliberate change of the generator changes them:
  // then the documented synthetic numbers have to be measured again. NATURAL: the scenes of the generator before
  // the balanced class mix; BALANCED (the default): below. Both sets changed last with the sensor model's correlated
  // holes and border bands (docs/sensor_model.md).
  SyntheticSceneGenerator::Params p = smallParams (11);
  p.class_mix = SyntheticSceneGenerator::ClassMix::NATURAL;
  const SyntheticSceneGenerator gen (p);
  const std::pair<std::uint64_t, std::uint64_t> expected[] = {
      {0u, 16789375072609854520ull},  // kitchen, RealSense
      {1u, 10355914019206942194ull},  // bathroom, Kinect v2
      {2u, 18416881311283169820ull},  // bedroom, Kinect v1
      {4u, 4291468541985333313ull},   // dining room
      {7u, 12732827096166206736ull},  // bathroom with a door (test_selective_search_3d's door test)
      {11u, 11577106429453401751ull}, // living room
      {13u, 886329533831881827ull},   // office
      {15u, 2145842629112350780ull},  // conference room, Xtion
      {41u, 2518300130859818062ull},  // classroom
  };
  for (const auto& [k, hash] : expected) {
    const RGBDFrame f = gen.generate (k);
    EXPECT_EQ (frameHash (f), hash) << "natural mix, scene " << k << " (" << f.name << ", " << f.scene_type << ")";
  }
  const SyntheticSceneGenerator balanced (smallParams (11));
  const std::pair<std::uint64_t, std::uint64_t> expected_balanced[] = {
      {0u, 8807963609195815355ull},   // kitchen, RealSense
      {1u, 8685134204238762442ull},   // bathroom, Kinect v2
      {2u, 1431095261718046904ull},   // bedroom, Kinect v1
      {11u, 10896302823715111964ull}, // living room
      {14u, 14352000601048276790ull}, // office
      {15u, 18194781814975521391ull}, // dining room, Xtion
  };
  for (const auto& [k, hash] : expected_balanced) {
    const RGBDFrame f = balanced.generate (k);
    EXPECT_EQ (frameHash (f), hash) << "balanced mix, scene " << k << " (" << f.name << ", " << f.scene_type << ")";
  }
}

TEST (SyntheticSceneGenerator, IndependentOfThreadsAndOrder)
{
  const SyntheticSceneGenerator gen (smallParams (7));
  const int n = 8;
  std::vector<RGBDFrame> seq (n), par (n);
  for (int k = 0; k < n; ++k)
    seq[k] = gen.generate (static_cast<std::uint64_t> (k));
  // 3 threads, each taking every third scene, in reverse order
  std::vector<std::thread> pool;
  for (int t = 0; t < 3; ++t)
    pool.emplace_back ([&, t] {
      for (int k = n - 1 - t; k >= 0; k -= 3)
        par[k] = gen.generate (static_cast<std::uint64_t> (k));
    });
  for (auto& th : pool)
    th.join ();
  for (int k = 0; k < n; ++k)
    expectSameFrame (seq[k], par[k]);
}

TEST (SyntheticSceneGenerator, FrameFollowsSunRgbdConventions)
{
  const auto& scenes = sharedScenes (true);
  std::map<SensorType, int> sensors;
  for (const Scene& s : scenes) {
    const RGBDFrame& f = s.frame;
    const CameraModel& c = f.camera;
    ++sensors[s.info.sensor];
    const DepthSensorModel m = DepthSensorModel::preset (s.info.sensor).scaled (0.5f);
    EXPECT_EQ (c.width, m.intrinsics.width);
    EXPECT_EQ (c.height, m.intrinsics.height);
    EXPECT_FLOAT_EQ (c.fx, m.intrinsics.fx);
    EXPECT_EQ (c.pixel_offset, 1.f);
    EXPECT_EQ (f.depth.size (), static_cast<std::size_t> (c.width) * c.height);
    EXPECT_TRUE (f.colorRegistered ());
    EXPECT_EQ (f.name.rfind ("synth_" + sensorName (s.info.sensor) + "_", 0), 0u) << f.name;
    EXPECT_FALSE (f.scene_type.empty ());
    // Rtilt: a rotation of pitch and roll only, the camera looking along +y of the upright frame
    EXPECT_NEAR ((c.Rtilt * c.Rtilt.transpose () - Eigen::Matrix3f::Identity ()).norm (), 0.f, 1e-5f);
    EXPECT_NEAR (c.Rtilt.determinant (), 1.f, 1e-5f);
    const Eigen::Vector3f fwd = c.cameraToUpright () * Eigen::Vector3f::UnitZ ();
    EXPECT_NEAR (fwd.x (), 0.f, 1e-5f);
    EXPECT_GT (fwd.y (), 0.f);
    const float pitch = std::asin (-fwd.z ()) * 180.f / 3.14159265f;
    EXPECT_GE (pitch, -1e-3f);
    EXPECT_LE (pitch, 30.f + 1e-3f);
    const Eigen::Vector3f right = c.cameraToUpright () * Eigen::Vector3f::UnitX ();
    EXPECT_LE (std::abs (std::asin (right.z ())) * 180.f / 3.14159265f, 5.f + 1e-3f);
    EXPECT_GE (s.info.camera_height, 1.f);
    EXPECT_LE (s.info.camera_height, 1.7f);
    for (float side : {s.info.room_size.x (), s.info.room_size.y ()}) {
      EXPECT_GE (side, 3.f);
      EXPECT_LE (side, 8.f);
    }
    // depth in metres, 0 = missing, within the sensor's range
    for (float z : f.depth)
      ASSERT_TRUE (z == 0.f || (z >= 0.3f && z <= 8.f)) << z;
    EXPECT_EQ (s.info.instance_ids.size (), f.depth.size ());
  }
  EXPECT_EQ (sensors.size (), 4u); // the mixed default uses all four sensors
}

TEST (SyntheticSceneGenerator, FloorLiesAtCameraHeight)
{
  // with ideal depth, floor pixels back-projected into the upright frame lie at z = -camera_height
  for (const Scene& s : sharedScenes (false)) {
    const RGBDFrame& f = s.frame;
    std::vector<float> xyz (3 * f.depth.size ());
    depthToPoints (f.depth.data (), f.camera, PointFrame::UPRIGHT, xyz.data ());
    int n = 0;
    for (std::size_t i = 0; i < f.depth.size (); ++i)
      if (s.info.instance_ids[i] == 1 && f.depth[i] > 0.f) {
        ASSERT_EQ (s.info.objects[0].name, "floor");
        EXPECT_NEAR (xyz[3 * i + 2], -s.info.camera_height, 2e-3f);
        ++n;
      }
    EXPECT_GT (n, 0) << f.name;
  }
}

TEST (SyntheticSceneGenerator, BoxesContainTheirVisiblePoints)
{
  for (bool effects : {false, true}) {
    const auto& scenes = sharedScenes (effects);
    for (std::size_t si = 0; si < (effects ? 20u : scenes.size ()); ++si) {
      const Scene& s = scenes[si];
      const RGBDFrame& f = s.frame;
      const DepthSensorModel m = DepthSensorModel::preset (s.info.sensor).scaled (0.5f);
      std::vector<float> xyz (3 * f.depth.size ());
      depthToPoints (f.depth.data (), f.camera, PointFrame::UPRIGHT, xyz.data ());
      std::vector<int> inside (f.boxes.size (), 0), total (f.boxes.size (), 0);
      for (int v = 0; v < f.camera.height; ++v)
        for (int u = 0; u < f.camera.width; ++u) {
          const std::size_t i = static_cast<std::size_t> (v) * f.camera.width + u;
          const int id = s.info.instance_ids[i];
          if (id == 0 || f.depth[i] == 0.f)
            continue;
          const SyntheticObjectInfo& o = s.info.objects[id - 1];
          if (o.box_index < 0)
            continue;
          // the measured point moves along its ray by at most the sensor's depth error
          const Eigen::Vector3f ray = f.camera.backProject (static_cast<float> (u), static_cast<float> (v), 1.f);
          const float z = f.depth[i];
          const float margin = effects ? m.maxDepthError (1.15f * z) * ray.norm () + 2e-3f : 2e-3f;
          const Eigen::Vector3f p (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
          ++total[o.box_index];
          const bool in = f.boxes[o.box_index].contains (p, margin);
          inside[o.box_index] += in;
          if (!in && total[o.box_index] - inside[o.box_index] < 3)
            ADD_FAILURE () << (effects ? "sensor " : "ideal ") << f.name << " " << o.name << " (" << u << "," << v
                           << ") z " << z << " local " << f.boxes[o.box_index].toLocal (p).transpose () << " half "
                           << f.boxes[o.box_index].half_size.transpose () << " margin " << margin;
        }
      for (std::size_t b = 0; b < f.boxes.size (); ++b) {
        EXPECT_EQ (inside[b], total[b]) << f.name << " box " << b << " " << f.boxes[b].name;
        EXPECT_GT (total[b], 0); // every ground-truth box has visible points
      }
    }
  }
}

TEST (SyntheticSceneGenerator, FiveToFifteenLabelledObjectsPerImage)
{
  const auto& scenes = sharedScenes (true);
  std::vector<int> counts;
  for (const Scene& s : scenes)
    counts.push_back (static_cast<int> (s.frame.boxes.size ()));
  double mean = 0.0;
  for (int c : counts)
    mean += c;
  mean /= counts.size ();
  std::sort (counts.begin (), counts.end ());
  const int median = counts[counts.size () / 2];
  EXPECT_GE (mean, 5.0);
  EXPECT_LE (mean, 15.0);
  EXPECT_GE (median, 5);
  EXPECT_LE (median, 15);
  EXPECT_GE (counts.front (), 1); // no empty frame
}

TEST (SyntheticSceneGenerator, BoxesAreConsistentWithTheSideInfo)
{
  for (const Scene& s : sharedScenes (true)) {
    const RGBDFrame& f = s.frame;
    const int min_points = static_cast<int> (std::lround (60 * 0.25));
    std::vector<int> counted (s.info.objects.size () + 1, 0);
    for (std::size_t i = 0; i < f.depth.size (); ++i)
      if (f.depth[i] > 0.f)
        ++counted[s.info.instance_ids[i]];
    int in_gt = 0;
    for (std::size_t k = 0; k < s.info.objects.size (); ++k) {
      const SyntheticObjectInfo& o = s.info.objects[k];
      EXPECT_EQ (o.instance_id, static_cast<int> (k) + 1);
      EXPECT_EQ (o.visible_points, counted[k + 1]) << o.name;
      EXPECT_LE (o.visible_points, o.visible_pixels);
      if (o.kind == SyntheticObjectInfo::STRUCTURE)
        continue;
      EXPECT_LE (o.visible_pixels, o.unoccluded_pixels);
      EXPECT_GE (o.occlusion, 0.f);
      EXPECT_LE (o.occlusion, 1.f);
      EXPECT_GE (o.truncation, 0.f);
      EXPECT_LE (o.truncation, 1.f);
      EXPECT_EQ (o.occluded, o.occlusion > 0.25f);
      EXPECT_EQ (o.truncated, o.truncation > 0.10f);
      EXPECT_TRUE (o.box.isGravityAligned (1e-4f));
      if (o.kind == SyntheticObjectInfo::OBJECT) {
        EXPECT_GE (o.label, 1);
        EXPECT_LE (o.label, kNumClasses);
        EXPECT_EQ (o.name, className (o.label));
        EXPECT_EQ (o.box_index >= 0, o.visible_points >= min_points) << o.name;
      } else
        EXPECT_EQ (o.box_index, -1);
      if (o.box_index >= 0) {
        ++in_gt;
        const OrientedBox3D& b = f.boxes[o.box_index];
        EXPECT_EQ (b.label, o.label);
        EXPECT_EQ (b.name, o.name);
        EXPECT_TRUE (b.isValid ());
        EXPECT_TRUE (b.centroid == o.box.centroid);
      }
      if (o.parent > 0) {
        EXPECT_EQ (s.info.objects[o.parent - 1].kind, SyntheticObjectInfo::OBJECT);
      }
    }
    EXPECT_EQ (in_gt, static_cast<int> (f.boxes.size ()));
    EXPECT_GE (s.info.missing_depth, 0.f);
    EXPECT_LE (s.info.missing_depth, 1.f);
  }
}

TEST (SyntheticSceneGenerator, ObjectsDoNotInterpenetrate)
{
  // sample each object's box on a grid; no sample may lie inside another object's box (shrunk by 2 mm),
  // except for an object resting on its parent (a pillow on a bed lies inside the bed's amodal box)
  for (const Scene& s : sharedScenes (true)) {
    const auto& obj = s.info.objects;
    for (std::size_t a = 0; a < obj.size (); ++a) {
      if (obj[a].kind == SyntheticObjectInfo::STRUCTURE)
        continue;
      for (std::size_t b = 0; b < obj.size (); ++b) {
        if (a == b || obj[b].kind == SyntheticObjectInfo::STRUCTURE)
          continue;
        if (obj[a].parent == obj[b].instance_id || obj[b].parent == obj[a].instance_id)
          continue;
        int bad = 0;
        for (int i = 0; i < 5; ++i)
          for (int j = 0; j < 5; ++j)
            for (int k = 0; k < 5; ++k) {
              const Eigen::Vector3f l (i / 2.f - 1.f, j / 2.f - 1.f, k / 2.f - 1.f);
              const Eigen::Vector3f p
                  = obj[a].box.centroid + obj[a].box.basis.transpose () * l.cwiseProduct (obj[a].box.half_size);
              bad += obj[b].box.contains (p, -2e-3f);
            }
        EXPECT_EQ (bad, 0) << s.frame.name << ": " << obj[a].name << " in " << obj[b].name;
      }
    }
  }
}

TEST (SyntheticSceneGenerator, AllClassesWithTypicalSizes)
{
  // many small scenes: every class occurs, and the published mean sizes (DESIGN.md, SUN RGB-D training set)
  // are met
  SyntheticSceneGenerator::Params p = smallParams (31);
  p.image_scale = 0.2f;
  p.camera_candidates = 1;
  const SyntheticSceneGenerator gen (p);
  std::map<int, std::vector<Eigen::Vector3f>> sizes;
  for (int k = 0; k < 120; ++k) {
    SyntheticSceneInfo info;
    gen.generate (static_cast<std::uint64_t> (k), &info);
    for (const auto& o : info.objects)
      if (o.kind == SyntheticObjectInfo::OBJECT)
        sizes[o.label].push_back (o.box.size ());
  }
  for (int l = 1; l <= kNumClasses; ++l)
    EXPECT_FALSE (sizes[l].empty ()) << className (l);
  // (depth along the facing direction, width, height); boxes store (width, depth, height)
  const std::map<std::string, Eigen::Vector3f> published
      = {{"bathtub", {0.77f, 1.40f, 0.47f}},     {"bed", {2.11f, 1.62f, 0.93f}},  {"bookshelf", {0.40f, 1.07f, 1.69f}},
         {"chair", {0.59f, 0.55f, 0.83f}},       {"desk", {0.70f, 1.35f, 0.74f}}, {"dresser", {0.53f, 1.00f, 1.17f}},
         {"night_stand", {0.50f, 0.63f, 0.68f}}, {"sofa", {0.92f, 1.87f, 0.85f}}, {"table", {0.79f, 1.28f, 0.72f}},
         {"toilet", {0.70f, 0.45f, 0.76f}}};
  for (const auto& kv : published) {
    const auto& v = sizes[classLabel (kv.first)];
    ASSERT_FALSE (v.empty ());
    Eigen::Vector3f mean = Eigen::Vector3f::Zero ();
    for (const auto& s : v)
      mean += s;
    mean /= static_cast<float> (v.size ());
    const Eigen::Vector3f ref (kv.second.y (), kv.second.x (), kv.second.z ());
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR (mean[a], ref[a], 0.3f * ref[a]) << kv.first << " axis " << a;
  }
}

namespace {

/** Share of each class (1..19) in the ground-truth boxes of \a n scenes of seed \a seed at image scale 0.25. */
std::vector<double>
classShares (SyntheticSceneGenerator::ClassMix mix, std::uint64_t seed, int n, int* boxes)
{
  SyntheticSceneGenerator::Params p = smallParams (seed);
  p.image_scale = 0.25f; // ground truth needs the rendering (visible points); a sixteenth of the pixels
  p.class_mix = mix;
  const SyntheticSceneGenerator gen (p);
  std::vector<int> count (kNumClasses + 1, 0);
  *boxes = 0;
  for (int k = 0; k < n; ++k)
    for (const OrientedBox3D& b : gen.generate (static_cast<std::uint64_t> (k)).boxes) {
      ++count[b.label];
      ++*boxes;
    }
  std::vector<double> share (kNumClasses + 1, 0.0);
  for (int l = 1; l <= kNumClasses; ++l)
    share[l] = static_cast<double> (count[l]) / std::max (1, *boxes);
  return share;
}

} // namespace

TEST (SyntheticSceneGenerator, BalancedMixGivesEveryClassAUsefulShare)
{
  // the target over 500 full-size scenes is 2 to 15% of the boxes per class (docs/synthetic.md has the table);
  // over 300 small scenes (about 1800 boxes) the limits allow for the sampling error of the rarest classes (about
  // 0.3% at a share of 2%) under other DSS_TEST_SEEDs
  int boxes = 0;
  const std::vector<double> share
      = classShares (SyntheticSceneGenerator::ClassMix::BALANCED, pcl::dss::test::testSeed (77), 300, &boxes);
  EXPECT_GT (boxes, 1200);
  for (int l = 1; l <= kNumClasses; ++l) {
    EXPECT_GE (share[l], 0.012) << className (l);
    EXPECT_LE (share[l], 0.17) << className (l);
  }
  // the natural mix of the same scenes is what the balancing fixes: chairs dominate, bathtubs are rare
  int natural_boxes = 0;
  const std::vector<double> natural
      = classShares (SyntheticSceneGenerator::ClassMix::NATURAL, pcl::dss::test::testSeed (77), 300, &natural_boxes);
  EXPECT_GT (natural[classLabel ("chair")], 0.2);
  EXPECT_LT (natural[classLabel ("bathtub")], 0.01);
  EXPECT_LT (share[classLabel ("chair")], natural[classLabel ("chair")] - 0.05);
}

TEST (SyntheticSceneGenerator, BalancedRoomsStayPlausible)
{
  // the rare classes where they belong: toilets, bathtubs in bathrooms; sinks in counters or on pedestals of
  // bathrooms and kitchens; pillows on beds and sofas; monitors on desks and tables; TVs on stands or walls facing
  // the room
  SyntheticSceneGenerator::Params p = smallParams (pcl::dss::test::testSeed (78));
  p.image_scale = 0.2f;
  p.camera_candidates = 1;
  const SyntheticSceneGenerator gen (p);
  std::map<std::string, int> found;
  for (int k = 0; k < 80; ++k) {
    SyntheticSceneInfo info;
    gen.generate (static_cast<std::uint64_t> (k), &info);
    for (const SyntheticObjectInfo& o : info.objects) {
      if (o.kind != SyntheticObjectInfo::OBJECT)
        continue;
      const std::string parent = o.parent > 0 ? info.objects[o.parent - 1].name : "floor";
      ++found[o.name];
      if (o.name == "toilet" || o.name == "bathtub") {
        EXPECT_EQ (info.scene_type, "bathroom") << o.name << " in scene " << k;
      }
      if (o.name == "sink") {
        EXPECT_TRUE (info.scene_type == "bathroom" || info.scene_type == "kitchen") << "scene " << k;
        EXPECT_TRUE (parent == "counter" || parent == "floor") << "sink on " << parent;
      }
      if (o.name == "pillow") {
        EXPECT_TRUE (parent == "bed" || parent == "sofa") << "pillow on " << parent;
      }
      if (o.name == "monitor") {
        EXPECT_TRUE (parent == "desk" || parent == "table") << "monitor on " << parent;
      }
      if (o.name == "tv") {
        EXPECT_TRUE (parent == "dresser" || parent == "floor") << "tv on " << parent; // floor: on a wall
      }
      if (o.name == "bed") {
        EXPECT_EQ (info.scene_type, "bedroom") << "bed in scene " << k;
      }
    }
  }
  for (const char* c : {"toilet", "bathtub", "sink", "tv", "sofa", "bed", "pillow", "monitor"})
    EXPECT_GT (found[c], 0) << c;
}

TEST (SyntheticSceneGenerator, SplitAndNamesAndParams)
{
  const SyntheticSceneGenerator gen (smallParams (5));
  int test = 0;
  for (std::uint64_t k = 0; k < 2000; ++k)
    test += gen.isTestScene (k, 0.3);
  EXPECT_NEAR (test / 2000.0, 0.3, 0.04);
  EXPECT_EQ (gen.isTestScene (17, 0.3), gen.isTestScene (17, 0.3));
  EXPECT_EQ (gen.frameName (42).substr (gen.frameName (42).size () - 8), "_0000042");
  SyntheticSceneGenerator::Params p;
  p.sensor = SyntheticSceneGenerator::SensorMix::XTION;
  EXPECT_EQ (SyntheticSceneGenerator (p).sensorOf (3), SensorType::XTION);
  EXPECT_EQ (SyntheticSceneGenerator (p).frameName (3), "synth_xtion_0000003");
  auto bad = [] (auto change) {
    SyntheticSceneGenerator::Params q;
    change (q);
    return q;
  };
  EXPECT_THROW (SyntheticSceneGenerator (bad ([] (auto& q) { q.image_scale = 0.f; })), InvalidInput);
  EXPECT_THROW (SyntheticSceneGenerator (bad ([] (auto& q) { q.min_room_side = 9.f; })), InvalidInput);
  EXPECT_THROW (SyntheticSceneGenerator (bad ([] (auto& q) { q.max_camera_height = 0.1f; })), InvalidInput);
  EXPECT_THROW (SyntheticSceneGenerator (bad ([] (auto& q) { q.max_pitch_deg = -1.f; })), InvalidInput);
  EXPECT_THROW (SyntheticSceneGenerator (bad ([] (auto& q) { q.camera_candidates = 0; })), InvalidInput);
  EXPECT_THROW (SyntheticSceneGenerator (bad ([] (auto& q) { q.occluded_threshold = 2.f; })), InvalidInput);
  EXPECT_NO_THROW (SyntheticSceneGenerator (bad ([] (auto&) {})));
}
