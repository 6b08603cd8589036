/*
 * pcl_dss: tests of <pcl/dss/synthetic/dataset.h> without any image coding (PCL-free, so they run where the GPU
 * trainers build): side information and atomic frame folders through a stand-in codec, the split index and the
 * dataset description that guards resuming.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/synthetic/dataset.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dss_test_utils.h"

#include <filesystem>
#include <stdexcept>

namespace fs = std::filesystem;
using namespace pcl::dss;
using namespace pcl::dss::dataset;

namespace {

/** A codec that writes the frame's name into frame.txt and the instance ids as text: no image library needed. */
DatasetCodec
textCodec (bool fail_on_write = false)
{
  DatasetCodec c;
  c.write_frame = [fail_on_write] (const RGBDFrame& f, const std::string& folder, bool) {
    createFolder (folder);
    atomicWriteString ((fs::path (folder) / "frame.txt").string (), f.name + "\n");
    if (fail_on_write)
      throw IOError (folder, "disk full (test)");
  };
  c.read_frame = [] (const std::string& folder) {
    RGBDFrame f;
    f.name = readFileToString ((fs::path (folder) / "frame.txt").string ());
    return f;
  };
  c.write_uint16_png = [] (const std::string& path, int w, int h, const std::uint16_t* data) {
    std::string s = std::to_string (w) + "x" + std::to_string (h);
    for (int i = 0; i < w * h; ++i)
      s += " " + std::to_string (data[i]);
    atomicWriteString (path, s);
  };
  return c;
}

SyntheticSceneGenerator
smallGenerator (std::uint64_t seed = 3)
{
  SyntheticSceneGenerator::Params p;
  p.seed = seed;
  p.image_scale = 0.15f;
  return SyntheticSceneGenerator (p);
}

} // namespace

TEST (SyntheticDataset, FrameFolderHasSideInformationAndInstances)
{
  const fs::path dir = test::tempDir ("ds_frame");
  const SyntheticSceneGenerator gen = smallGenerator ();
  SyntheticSceneInfo info;
  const RGBDFrame f = gen.generate (0, &info);
  FrameWriteOptions o;
  o.instances = true;
  writeSyntheticFrame (f, info, (dir / f.name).string (), textCodec (), o);
  EXPECT_EQ (readFileToString ((dir / f.name / "frame.txt").string ()), f.name + "\n");
  const nlohmann::json j = nlohmann::json::parse (readFileToString ((dir / f.name / kInfoFile).string ()));
  EXPECT_EQ (j.at ("frame").get<std::string> (), f.name);
  EXPECT_EQ (j.at ("boxes").get<std::size_t> (), f.boxes.size ());
  EXPECT_EQ (j.at ("objects").size (), info.objects.size ());
  EXPECT_EQ (readFileToString ((dir / f.name / kInfoFile).string ()), formatSceneInfoJSON (f, info));
  const std::string ids = readFileToString ((dir / f.name / "instances" / (f.name + ".png")).string ());
  EXPECT_EQ (ids.rfind (std::to_string (f.camera.width) + "x" + std::to_string (f.camera.height) + " ", 0), 0u);

  // the record of the frame in memory: labels and sizes of its boxes, visibility from the side information
  const SceneRecord r = recordOf (f, info);
  ASSERT_EQ (r.objects.size (), f.boxes.size ());
  for (std::size_t b = 0; b < f.boxes.size (); ++b) {
    EXPECT_EQ (r.objects[b].label, f.boxes[b].label);
    EXPECT_GE (r.objects[b].visible_points, 0);
  }
  EXPECT_FLOAT_EQ (r.missing_depth, missingShare (f.depth));
  fs::remove_all (dir);
}

TEST (SyntheticDataset, FailedWriteLeavesNothingAndBadCodecIsRefused)
{
  const fs::path dir = test::tempDir ("ds_fail");
  const SyntheticSceneGenerator gen = smallGenerator ();
  SyntheticSceneInfo info;
  const RGBDFrame f = gen.generate (1, &info);
  EXPECT_THROW (writeSyntheticFrame (f, info, (dir / f.name).string (), textCodec (true)), IOError);
  EXPECT_TRUE (fs::is_empty (dir)); // neither the frame folder nor a temporary one
  EXPECT_THROW (writeSyntheticFrame (f, info, (dir / f.name).string (), DatasetCodec ()), InvalidInput);
  EXPECT_THROW (readSceneRecord ((dir / f.name).string (), DatasetCodec ()), InvalidInput);
  FrameWriteOptions o;
  o.instances = true;
  SyntheticSceneInfo no_ids = info;
  no_ids.instance_ids.clear ();
  EXPECT_THROW (writeSyntheticFrame (f, no_ids, (dir / f.name).string (), textCodec (), o), InvalidInput);
  EXPECT_TRUE (fs::is_empty (dir));
  fs::remove_all (dir);
}

TEST (SyntheticDataset, SplitFilesMergeAcrossRunsAndFollowTheGenerator)
{
  const fs::path dir = test::tempDir ("ds_split");
  const SyntheticSceneGenerator gen = smallGenerator ();
  EXPECT_TRUE (readSplitFile ((dir / "train.txt").string ()).empty ()); // none yet
  const auto first = updateSplitFiles (dir.string (), gen, 0, 6, 0.5);
  const auto second = updateSplitFiles (dir.string (), gen, 4, 6, 0.5); // overlaps scenes 4 and 5
  const std::vector<std::string> train = readSplitFile ((dir / "train.txt").string ());
  const std::vector<std::string> test = readSplitFile ((dir / "test.txt").string ());
  EXPECT_EQ (first.first + first.second, 6u);
  EXPECT_EQ (second.first, train.size ());
  EXPECT_EQ (second.second, test.size ());
  EXPECT_EQ (train.size () + test.size (), 10u); // scenes 0..9, each once
  EXPECT_TRUE (std::is_sorted (train.begin (), train.end ()));
  EXPECT_TRUE (std::is_sorted (test.begin (), test.end ()));
  for (std::uint64_t k = 0; k < 10; ++k) {
    const auto& list = gen.isTestScene (k, 0.5) ? test : train;
    EXPECT_NE (std::find (list.begin (), list.end (), gen.frameName (k)), list.end ()) << k;
  }
  fs::remove_all (dir);
}

TEST (SyntheticDataset, DescriptionGuardsResuming)
{
  const fs::path dir = test::tempDir ("ds_desc");
  DatasetDescription d;
  d.params.seed = 7;
  d.sensor = "kv2";
  checkDatasetDescription (dir.string (), d); // no dataset.json: nothing to check
  writeDatasetDescription (dir.string (), d, 3, 2);
  const nlohmann::json j = nlohmann::json::parse (readFileToString ((dir / "dataset.json").string ()));
  EXPECT_EQ (j.at ("seed").get<std::uint64_t> (), 7u);
  EXPECT_EQ (j.at ("frames").get<int> (), 5);
  EXPECT_EQ (j.at ("test").get<int> (), 2);
  checkDatasetDescription (dir.string (), d); // the same parameters: more frames may be added
  DatasetDescription other = d;
  other.params.seed = 8;
  EXPECT_THROW (checkDatasetDescription (dir.string (), other), InvalidInput);
  other = d;
  other.jpg = true;
  EXPECT_THROW (checkDatasetDescription (dir.string (), other), InvalidInput);
  atomicWriteString ((dir / "dataset.json").string (), "{ not json");
  try {
    checkDatasetDescription (dir.string (), d);
    ADD_FAILURE () << "no IOError for a malformed dataset.json";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find ("dataset.json"), std::string::npos) << e.what ();
  }
  fs::remove_all (dir);
}
