/*
 * pcl_dss: tests of dss_synth (samples/dss_synth) and the dataset code it runs (<pcl/dss/synthetic/dataset.h>,
 * dataset_stats.h): the written dataset, its determinism, and the statistics.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/image.h>
#include <pcl/dss/io/sunrgbd.h>
#include <pcl/dss/io/synthetic_dataset_codec.h>
#include <pcl/dss/synthetic/dataset.h>
#include <pcl/dss/synthetic/dataset_stats.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dss_test_utils.h"
#include "synth_test_helpers.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <random>

namespace fs = std::filesystem;
using namespace pcl::dss;
using namespace pcl::dss::dataset;

namespace {

constexpr float kScale = 0.3f; // small images: the suite stays fast (also under ASan)

/** run dss_synth with \a args; \return its exit status, \a log its stdout + stderr */
int
runSynth (const std::string& args, std::string* log = nullptr)
{
  const fs::path out = pcl::dss::test::tempDir ("dss_synth_log") / "log.txt";
  const std::string cmd = std::string ("\"") + DSS_SYNTH_EXE + "\" " + args + " > \"" + out.string () + "\" 2>&1";
  const int rc = std::system (cmd.c_str ());
  if (log)
    *log = readFileToString (out.string ());
  fs::remove_all (out.parent_path ());
  return WIFEXITED (rc) ? WEXITSTATUS (rc) : -1;
}

std::string
genArgs (const fs::path& out, int count, std::uint64_t seed, int threads)
{
  return "--output \"" + out.string () + "\" --count " + std::to_string (count) + " --seed " + std::to_string (seed)
         + " --threads " + std::to_string (threads) + " --image-scale " + std::to_string (kScale)
         + " --instances --quiet";
}

using pcl::dss::test::treeOf;

SyntheticSceneGenerator::Params
paramsOf (std::uint64_t seed)
{
  SyntheticSceneGenerator::Params p;
  p.seed = seed;
  p.image_scale = kScale;
  return p;
}

} // namespace

TEST (DssSynth, RerunIsByteIdenticalWhateverTheThreads)
{
  // (that another seed gives other scenes is test_synthetic's SameSeedSameFrameBitForBit)
  const fs::path a = pcl::dss::test::tempDir ("dss_synth_a"), b = pcl::dss::test::tempDir ("dss_synth_b");
  ASSERT_EQ (runSynth (genArgs (a, 4, 11, 1)), 0);
  ASSERT_EQ (runSynth (genArgs (b, 4, 11, 3)), 0);
  const auto ta = treeOf (a), tb = treeOf (b);
  // 4 frames x (depth, image, intrinsics, extrinsics, scene, annotation, synth_info, instances) + 3 dataset files
  EXPECT_EQ (ta.size (), 4u * 8u + 3u);
  ASSERT_EQ (ta.size (), tb.size ());
  for (const auto& kv : ta) {
    const auto it = tb.find (kv.first);
    ASSERT_NE (it, tb.end ()) << kv.first;
    EXPECT_TRUE (it->second == kv.second) << kv.first << " differs between --threads 1 and 3";
  }
  // the split lists every frame once, as the generator's hash says
  const SyntheticSceneGenerator gen (paramsOf (11));
  const std::string train = ta.at ("train.txt"), test = ta.at ("test.txt");
  for (std::uint64_t k = 0; k < 4; ++k) {
    const std::string name = gen.frameName (k) + "\n";
    EXPECT_TRUE (fs::is_directory (a / gen.frameName (k)));
    EXPECT_EQ (test.find (name) != std::string::npos, gen.isTestScene (k, 0.5)) << name;
    EXPECT_EQ (train.find (name) != std::string::npos, !gen.isTestScene (k, 0.5)) << name;
  }
  // a second run into the same folder with other parameters is refused, and leaves it as it was
  std::string log;
  EXPECT_NE (runSynth (genArgs (a, 2, 99, 1), &log), 0);
  EXPECT_NE (log.find ("dataset.json"), std::string::npos) << log;
  EXPECT_TRUE (treeOf (a) == ta);
  // the same parameters, later scenes: the split files grow
  ASSERT_EQ (runSynth (genArgs (a, 2, 11, 1) + " --start 4"), 0);
  const auto ta2 = treeOf (a);
  int lines = 0;
  for (const char* f : {"train.txt", "test.txt"})
    for (char ch : ta2.at (f))
      lines += ch == '\n';
  EXPECT_EQ (lines, 6);
  for (const auto& kv : ta) // the first four frames are untouched
    if (kv.first.rfind ("synth_", 0) == 0) {
      EXPECT_TRUE (ta2.at (kv.first) == kv.second) << kv.first;
    }
  for (const fs::path& p : {a, b})
    fs::remove_all (p);
}

TEST (DssSynth, WrittenFramesMatchTheGeneratorAndBoxesHoldTheirPoints)
{
  const fs::path a = pcl::dss::test::tempDir ("dss_synth_rt");
  ASSERT_EQ (runSynth (genArgs (a, 3, 21, 2)), 0);
  const SyntheticSceneGenerator gen (paramsOf (21));
  for (std::uint64_t k = 0; k < 3; ++k) {
    SyntheticSceneInfo info;
    const RGBDFrame g = gen.generate (k, &info);
    const fs::path dir = a / g.name;
    const RGBDFrame f = loadSUNRGBDFrame (dir.string ());
    // the reader gets back what the generator made: depth to the millimetre, colour exactly, boxes, camera
    ASSERT_EQ (f.depth.size (), g.depth.size ());
    for (std::size_t i = 0; i < f.depth.size (); ++i)
      ASSERT_NEAR (f.depth[i], g.depth[i], 5e-4f + 1e-6f) << i;
    EXPECT_EQ (f.rgb, g.rgb);
    EXPECT_EQ (f.scene_type, g.scene_type);
    EXPECT_NEAR ((f.camera.Rtilt - g.camera.Rtilt).norm (), 0.f, 1e-5f);
    EXPECT_NEAR (f.camera.fx, g.camera.fx, 1e-4f);
    ASSERT_EQ (f.boxes.size (), g.boxes.size ());
    for (std::size_t b = 0; b < f.boxes.size (); ++b) {
      EXPECT_EQ (f.boxes[b].label, g.boxes[b].label);
      EXPECT_NEAR ((f.boxes[b].centroid - g.boxes[b].centroid).norm (), 0.f, 1e-4f);
      EXPECT_GT (iou3d (f.boxes[b], g.boxes[b]), 0.999f) << g.boxes[b].name;
    }
    // instance image and side information as written
    const DepthImage ids = loadDepthPNG ((dir / "instances" / (g.name + ".png")).string (), 1.f);
    ASSERT_EQ (ids.data.size (), info.instance_ids.size ());
    for (std::size_t i = 0; i < ids.data.size (); ++i)
      ASSERT_EQ (static_cast<int> (ids.data[i]), info.instance_ids[i]);
    const nlohmann::json j = nlohmann::json::parse (readFileToString ((dir / kInfoFile).string ()));
    ASSERT_EQ (j.at ("objects").size (), info.objects.size ());
    std::vector<int> box_of (info.objects.size () + 1, -1);
    for (const auto& o : j.at ("objects"))
      box_of[o.at ("instance_id").get<int> ()] = o.at ("box_index").get<int> ();
    // every point of the written depth belonging to a ground-truth object lies in its box as read back
    SensorType st;
    ASSERT_TRUE (sensorFromName (j.at ("sensor").get<std::string> (), st));
    const DepthSensorModel m = DepthSensorModel::preset (st).scaled (kScale);
    std::vector<float> xyz (3 * f.depth.size ());
    depthToPoints (f.depth.data (), f.camera, PointFrame::UPRIGHT, xyz.data ());
    std::vector<int> pts (f.boxes.size (), 0);
    for (int v = 0; v < f.camera.height; ++v)
      for (int u = 0; u < f.camera.width; ++u) {
        const std::size_t i = static_cast<std::size_t> (v) * f.camera.width + u;
        const int bi = box_of[info.instance_ids[i]];
        if (bi < 0 || f.depth[i] == 0.f)
          continue;
        const Eigen::Vector3f ray = f.camera.backProject (static_cast<float> (u), static_cast<float> (v), 1.f);
        const float margin = m.maxDepthError (1.15f * f.depth[i]) * ray.norm () + 2e-3f;
        const Eigen::Vector3f p (xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        ASSERT_TRUE (f.boxes[bi].contains (p, margin)) << g.name << " " << f.boxes[bi].name << " (" << u << "," << v
                                                       << ") local " << f.boxes[bi].toLocal (p).transpose ();
        ++pts[bi];
      }
    for (const auto& o : info.objects)
      if (o.box_index >= 0) {
        EXPECT_EQ (pts[o.box_index], o.visible_points) << o.name;
      }
  }
  fs::remove_all (a);
}

TEST (DssSynth, StatisticsOfTheFolderEqualThoseInMemory)
{
  const fs::path a = pcl::dss::test::tempDir ("dss_synth_st");
  ASSERT_EQ (runSynth (genArgs (a, 4, 5, 2)), 0);
  const SyntheticSceneGenerator gen (paramsOf (5));
  std::vector<SceneRecord> mem, disk;
  for (std::uint64_t k = 0; k < 4; ++k) {
    SyntheticSceneInfo info;
    const RGBDFrame g = gen.generate (k, &info);
    mem.push_back (recordOf (g, info));
    disk.push_back (readSceneRecord ((a / g.name).string (), sunrgbdDatasetCodec ()));
  }
  const DatasetStats sm = computeStats (mem), sd = computeStats (disk);
  EXPECT_EQ (sm.frames, 4);
  EXPECT_EQ (sm.boxes, sd.boxes);
  EXPECT_FLOAT_EQ (sm.occluded, sd.occluded);
  EXPECT_FLOAT_EQ (sm.truncated, sd.truncated);
  EXPECT_FLOAT_EQ (static_cast<float> (sm.missing_depth.mean), static_cast<float> (sd.missing_depth.mean));
  EXPECT_DOUBLE_EQ (sm.objects_per_frame.mean, sd.objects_per_frame.mean);
  for (int l = 1; l <= kNumClasses; ++l) {
    EXPECT_EQ (sm.classes[l].count, sd.classes[l].count) << className (l);
    EXPECT_NEAR ((sm.classes[l].mean_size - sd.classes[l].mean_size).norm (), 0.f, 1e-4f) << className (l);
    EXPECT_EQ (sm.classes[l].median_points, sd.classes[l].median_points) << className (l);
  }
  // against a direct count over the records
  int boxes = 0, occluded = 0;
  for (const SceneRecord& r : mem)
    for (const ObjectRecord& o : r.objects) {
      ++boxes;
      occluded += o.occluded;
    }
  EXPECT_EQ (sm.boxes, boxes);
  EXPECT_FLOAT_EQ (sm.occluded, static_cast<float> (occluded) / boxes);
  // the tool prints the same numbers for the folder
  std::string log;
  ASSERT_EQ (runSynth ("--stats --quiet --input \"" + a.string () + "\"", &log), 0) << log;
  EXPECT_NE (log.find (std::to_string (boxes) + " ground-truth boxes"), std::string::npos) << log;
  EXPECT_EQ (formatStats (sm, "x", {}), formatStats (sd, "x", {}));
  // a damaged side-information file is reported with its name
  const fs::path info = a / gen.frameName (0) / kInfoFile;
  atomicWriteString (info.string (), "{\"objects\": [1, 2");
  try {
    readSceneRecord ((a / gen.frameName (0)).string (), sunrgbdDatasetCodec ());
    ADD_FAILURE () << "no exception";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find (kInfoFile), std::string::npos) << e.what ();
  }
  fs::remove_all (a);
}

TEST (DssSynth, BestAnchorIoUMatchesExactIoU)
{
  // centred, gravity-aligned boxes: the best anchor IoU equals the best exact 3D IoU over the anchors (both yaws)
  std::mt19937 rng (pcl::dss::test::testSeed (77));
  std::uniform_real_distribution<float> u (0.05f, 2.5f);
  const std::vector<AnchorType> anchors = paperAnchorTypes ();
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3f size (u (rng), u (rng), u (rng));
    int type = -1;
    const float iou = bestAnchorIoU (size, type);
    const OrientedBox3D box = OrientedBox3D::fromYaw (Eigen::Vector3f::Zero (), 0.3f, 0.5f * size);
    double best = 0;
    for (const AnchorType& a : anchors)
      for (float yaw : {0.3f, 0.3f + 1.5707963f})
        best = std::max (best, static_cast<double> (
                                   iou3d (box, OrientedBox3D::fromYaw (Eigen::Vector3f::Zero (), yaw, 0.5f * a.size))));
    EXPECT_NEAR (iou, best, 1e-4) << size.transpose ();
    ASSERT_GE (type, 0);
    ASSERT_LT (type, static_cast<int> (anchors.size ()));
  }
}

TEST (DssSynth, RealFramesAndBadInput)
{
  // the real frames (../shared/data): not synthetic, missing depth as their README says (b3do 32%)
  const fs::path b3do = pcl::dss::test::dataDir () / "sunrgbd" / "b3do_img_0063";
  if (fs::is_directory (b3do)) {
    const SceneRecord r = readSceneRecord (b3do.string (), sunrgbdDatasetCodec ());
    EXPECT_FALSE (r.synthetic);
    EXPECT_NEAR (r.missing_depth, 0.32f, 0.02f);
    for (const ObjectRecord& o : r.objects) {
      EXPECT_GE (o.label, 1);
      EXPECT_EQ (o.occlusion, -1.f);
    }
    const DatasetStats s = computeStats ({r});
    EXPECT_EQ (s.known_visibility, 0);
    EXPECT_LT (s.occluded, 0.f); // unknown
  }
  std::string log;
  EXPECT_NE (runSynth ("", &log), 0);
  EXPECT_NE (log.find ("nothing to do"), std::string::npos) << log;
  EXPECT_NE (runSynth ("--stats --input /nonexistent/frames --quiet", &log), 0);
  EXPECT_NE (log.find ("/nonexistent/frames"), std::string::npos) << log;
  // --help describes every option
  ASSERT_EQ (runSynth ("--help", &log), 0);
  for (const char* opt : {"--output", "--count", "--seed", "--threads", "--sensor", "--split", "--stats", "--quiet",
                          "--input", "--real", "--preview", "--montage"})
    EXPECT_NE (log.find (opt), std::string::npos) << opt;
}

TEST (DssSynth, TheToolsLoaderReadsTheDatasetBySplit)
{
  const fs::path a = pcl::dss::test::tempDir ("dss_synth_fs");
  ASSERT_EQ (runSynth (genArgs (a, 5, 9, 1)), 0);
  const SyntheticSceneGenerator gen (paramsOf (9));
  FrameSource all (a.string ());
  EXPECT_EQ (all.getKind (), InputKind::DATASET);
  ASSERT_EQ (all.size (), 5u);
  std::size_t n_test = 0;
  for (const char* split : {"train", "test"}) {
    FrameSourceOptions o;
    o.split = split;
    o.make_cloud = false;
    std::unique_ptr<FrameSource> src;
    try {
      src = std::make_unique<FrameSource> (a.string (), o);
    } catch (const IOError&) { // an empty split (possible with 5 scenes) lists no frames
      continue;
    }
    for (std::size_t i = 0; i < src->size (); ++i) {
      const InputFrame in = src->load (i);
      std::uint64_t k = 0;
      while (k < 5 && gen.frameName (k) != in.frame.name)
        ++k;
      ASSERT_LT (k, 5u) << in.frame.name;
      EXPECT_EQ (gen.isTestScene (k), std::string (split) == "test") << in.frame.name;
      const RGBDFrame g = gen.generate (k);
      ASSERT_EQ (in.frame.boxes.size (), g.boxes.size ());
      for (std::size_t b = 0; b < g.boxes.size (); ++b) {
        EXPECT_EQ (in.frame.boxes[b].label, g.boxes[b].label);
        EXPECT_LT ((in.frame.boxes[b].centroid - g.boxes[b].centroid).norm (), 1e-3f);
      }
      EXPECT_TRUE (in.has_ground_truth);
      n_test += std::string (split) == "test";
    }
  }
  std::size_t expect_test = 0;
  for (std::uint64_t k = 0; k < 5; ++k)
    expect_test += gen.isTestScene (k);
  EXPECT_EQ (n_test, expect_test);
  fs::remove_all (a);
}
