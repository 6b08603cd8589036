/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "dataset_json.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/synthetic/dataset.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace pcl {
namespace dss {
namespace dataset {

namespace {

constexpr std::uintmax_t kMaxIndexBytes = 64ull << 20; ///< train.txt, test.txt, dataset.json, synth_info.json

using detail::ojson;
using detail::r6;
using detail::vec3;

const char*
kindName (SyntheticObjectInfo::Kind k)
{
  switch (k) {
  case SyntheticObjectInfo::STRUCTURE:
    return "structure";
  case SyntheticObjectInfo::OBJECT:
    return "object";
  default:
    return "clutter";
  }
}

} // namespace

// ---------------------------------------------------------------------------------------------------------------
std::string
formatSceneInfoJSON (const RGBDFrame& frame, const SyntheticSceneInfo& info)
{
  ojson j;
  j["frame"] = frame.name;
  j["generator"] = "pcl_dss SyntheticSceneGenerator";
  j["scene_index"] = info.scene_index;
  j["sensor"] = sensorName (info.sensor);
  j["scene_type"] = info.scene_type;
  j["room_size"] = vec3 (info.room_size);
  j["room_yaw"] = r6 (info.room_yaw);
  j["camera_height"] = r6 (info.camera_height);
  j["camera_pitch"] = r6 (info.camera_pitch);
  j["camera_roll"] = r6 (info.camera_roll);
  j["missing_depth"] = r6 (info.missing_depth);
  j["boxes"] = frame.boxes.size ();
  ojson objs = ojson::array ();
  for (const SyntheticObjectInfo& o : info.objects) {
    ojson e;
    e["instance_id"] = o.instance_id;
    e["kind"] = kindName (o.kind);
    e["name"] = o.name;
    e["label"] = o.label;
    e["box_index"] = o.box_index;
    e["parent"] = o.parent;
    e["centroid"] = vec3 (o.box.centroid);
    e["yaw"] = r6 (o.box.yaw ());
    e["size"] = vec3 (o.box.size ());
    e["visible_pixels"] = o.visible_pixels;
    e["visible_points"] = o.visible_points;
    e["unoccluded_pixels"] = o.unoccluded_pixels;
    e["occlusion"] = r6 (o.occlusion);
    e["truncation"] = r6 (o.truncation);
    e["occluded"] = o.occluded;
    e["truncated"] = o.truncated;
    objs.push_back (std::move (e));
  }
  j["objects"] = std::move (objs);
  return j.dump (1) + "\n";
}

void
writeSyntheticFrame (const RGBDFrame& frame, const SyntheticSceneInfo& info, const std::string& folder,
                     const DatasetCodec& codec, const FrameWriteOptions& options)
{
  if (!codec.write_frame || (options.instances && !codec.write_uint16_png))
    throw InvalidInput ("[writeSyntheticFrame] " + folder + ": the codec cannot write frames or instance images");
  const std::string info_text = formatSceneInfoJSON (frame, info);
  if (options.instances && info.instance_ids.size () != frame.depth.size ())
    throw InvalidInput ("[writeSyntheticFrame] " + folder + ": instance image and depth differ in size");
  atomicWriteFolder (folder, [&] (const std::string& tmp) {
    codec.write_frame (frame, tmp, options.color_png); // replaces the (empty) temporary folder
    atomicWriteString ((fs::path (tmp) / kInfoFile).string (), info_text);
    if (options.instances) {
      const fs::path dir = fs::path (tmp) / "instances";
      createFolder (dir.string ());
      codec.write_uint16_png ((dir / (frame.name + ".png")).string (), frame.camera.width, frame.camera.height,
                              info.instance_ids.data ());
    }
  });
}

// ---------------------------------------------------------------------------------------------------------------
float
missingShare (const std::vector<float>& depth)
{
  if (depth.empty ())
    return 1.f;
  std::size_t missing = 0;
  for (float z : depth)
    missing += !(z > 0.f);
  return static_cast<float> (static_cast<double> (missing) / depth.size ());
}

SceneRecord
recordOf (const RGBDFrame& frame, const SyntheticSceneInfo& info)
{
  SceneRecord r;
  r.name = frame.name;
  r.scene_type = frame.scene_type;
  r.sensor = sensorName (info.sensor);
  r.synthetic = true;
  r.missing_depth = missingShare (frame.depth);
  r.objects.resize (frame.boxes.size ());
  for (std::size_t b = 0; b < frame.boxes.size (); ++b) {
    r.objects[b].label = frame.boxes[b].label;
    r.objects[b].size = frame.boxes[b].size ();
  }
  for (const SyntheticObjectInfo& o : info.objects)
    if (o.box_index >= 0 && o.box_index < static_cast<int> (r.objects.size ())) {
      ObjectRecord& ob = r.objects[o.box_index];
      ob.visible_points = o.visible_points;
      ob.occlusion = o.occlusion;
      ob.truncation = o.truncation;
      ob.occluded = o.occluded;
      ob.truncated = o.truncated;
    }
  return r;
}

SceneRecord
readSceneRecord (const std::string& folder, const DatasetCodec& codec)
{
  if (!codec.read_frame)
    throw InvalidInput ("[readSceneRecord] " + folder + ": the codec cannot read frames");
  const RGBDFrame f = codec.read_frame (folder);
  SceneRecord r;
  r.name = f.name;
  r.scene_type = f.scene_type;
  r.missing_depth = missingShare (f.depth);
  const fs::path info_path = fs::path (folder) / kInfoFile;
  std::error_code ec;
  r.synthetic = fs::is_regular_file (info_path, ec);
  if (!r.synthetic) {
    r.sensor = "real";
    for (const OrientedBox3D& b : f.boxes)
      if (b.label >= 1 && b.label <= kNumClasses) {
        ObjectRecord o;
        o.label = b.label;
        o.size = b.size ();
        r.objects.push_back (o);
      }
    return r;
  }
  r.objects.resize (f.boxes.size ());
  for (std::size_t b = 0; b < f.boxes.size (); ++b) {
    r.objects[b].label = f.boxes[b].label;
    r.objects[b].size = f.boxes[b].size ();
  }
  const std::string text = readFileToString (info_path.string (), kMaxIndexBytes);
  try {
    const nlohmann::json j = nlohmann::json::parse (text);
    r.sensor = j.at ("sensor").get<std::string> ();
    const auto& objs = j.at ("objects");
    if (!objs.is_array ())
      throw IOError (info_path.string (), "\"objects\" is not an array");
    int in_gt = 0;
    for (const auto& o : objs) {
      const int bi = o.at ("box_index").get<int> ();
      if (bi < 0)
        continue;
      if (bi >= static_cast<int> (r.objects.size ()))
        throw IOError (info_path.string (), "box_index " + std::to_string (bi) + " but the annotation has "
                                                + std::to_string (r.objects.size ()) + " boxes");
      ++in_gt;
      ObjectRecord& ob = r.objects[bi];
      if (o.at ("label").get<int> () != ob.label)
        throw IOError (info_path.string (), "label of box " + std::to_string (bi) + " disagrees with the annotation");
      ob.visible_points = o.at ("visible_points").get<int> ();
      ob.occlusion = o.at ("occlusion").get<float> ();
      ob.truncation = o.at ("truncation").get<float> ();
      ob.occluded = o.at ("occluded").get<bool> ();
      ob.truncated = o.at ("truncated").get<bool> ();
    }
    if (in_gt != static_cast<int> (r.objects.size ()))
      throw IOError (info_path.string (), std::to_string (in_gt) + " objects with a box_index, the annotation has "
                                              + std::to_string (r.objects.size ()) + " boxes");
  } catch (const nlohmann::json::exception& e) {
    throw IOError (info_path.string (), std::string ("malformed side information: ") + e.what ());
  }
  return r;
}

// ---------------------------------------------------------------------------------------------------------------
std::vector<std::string>
readSplitFile (const std::string& path)
{
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::exists (path, ec))
    return out;
  std::istringstream in (readFileToString (path, kMaxIndexBytes));
  std::string line;
  while (std::getline (in, line))
    if (!line.empty ())
      out.push_back (line);
  return out;
}

namespace {

/** root/train.txt and root/test.txt, one name a line (sorted: a set), atomically; the two counts. */
std::pair<std::size_t, std::size_t>
writeSplitFiles (const std::string& root, const std::set<std::string>& train, const std::set<std::string>& test)
{
  std::string tr, te;
  for (const auto& s : train)
    tr += s + "\n";
  for (const auto& s : test)
    te += s + "\n";
  atomicWriteString ((fs::path (root) / "train.txt").string (), tr);
  atomicWriteString ((fs::path (root) / "test.txt").string (), te);
  return {train.size (), test.size ()};
}

} // namespace

std::pair<std::size_t, std::size_t>
rebuildSplitFiles (const std::string& root, const SyntheticSceneGenerator& generator, double test_share)
{
  std::set<std::string> train, test;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator (root, ec)) {
    const std::string name = entry.path ().filename ().string ();
    const std::size_t us = name.rfind ('_');
    if (name.rfind ("synth_", 0) != 0 || us == std::string::npos || us + 1 == name.size ()
        || name.size () - us - 1 > 18)
      continue;
    std::uint64_t index = 0;
    bool digits = true;
    for (std::size_t i = us + 1; i < name.size (); ++i) {
      digits = digits && name[i] >= '0' && name[i] <= '9';
      index = index * 10 + static_cast<std::uint64_t> (name[i] - '0');
    }
    std::error_code ec2;
    if (!digits || generator.frameName (index) != name || !fs::is_regular_file (entry.path () / "intrinsics.txt", ec2))
      continue;
    (generator.isTestScene (index, test_share) ? test : train).insert (name);
  }
  if (ec)
    throw IOError (root, "cannot list the dataset folder: " + ec.message ());
  return writeSplitFiles (root, train, test);
}

std::pair<std::size_t, std::size_t>
updateSplitFiles (const std::string& root, const SyntheticSceneGenerator& generator, std::uint64_t start,
                  std::size_t count, double test_share)
{
  std::set<std::string> train, test;
  for (const std::string& s : readSplitFile ((fs::path (root) / "train.txt").string ()))
    train.insert (s);
  for (const std::string& s : readSplitFile ((fs::path (root) / "test.txt").string ()))
    test.insert (s);
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint64_t index = start + static_cast<std::uint64_t> (k);
    (generator.isTestScene (index, test_share) ? test : train).insert (generator.frameName (index));
  }
  return writeSplitFiles (root, train, test);
}

namespace {

ojson
descriptionJSON (const DatasetDescription& d)
{
  ojson j;
  j["generator"] = "pcl_dss SyntheticSceneGenerator";
  j["layout"] = "SUN RGB-D (depth/, image/, intrinsics.txt, extrinsics/, scene.txt, annotation3Dfinal/index.json) "
                "+ synth_info.json";
  j["seed"] = d.params.seed;
  j["sensor"] = d.sensor;
  j["class_mix"] = d.params.class_mix == SyntheticSceneGenerator::ClassMix::NATURAL ? "natural" : "balanced";
  j["image_scale"] = d.params.image_scale;
  j["sensor_effects"] = d.params.sensor_effects;
  j["test_share"] = d.test_share;
  j["color"] = d.jpg ? "jpg" : "png";
  j["instances"] = d.instances;
  return j;
}

} // namespace

void
checkDatasetDescription (const std::string& root, const DatasetDescription& description)
{
  const fs::path dj = fs::path (root) / "dataset.json";
  std::error_code ec;
  if (!fs::exists (dj, ec)) {
    for (const auto& entry : fs::directory_iterator (root, ec))
      if (entry.path ().filename ().string ().rfind ('.', 0) != 0)
        throw InvalidInput (root + " holds files (" + entry.path ().filename ().string ()
                            + ") but no dataset.json: the parameters of its frames are unknown; write into a new or "
                              "empty folder");
    return;
  }
  ojson old;
  try {
    old = ojson::parse (readFileToString (dj.string (), kMaxIndexBytes));
  } catch (const nlohmann::json::exception& e) {
    throw IOError (dj.string (), std::string ("malformed: ") + e.what ());
  }
  if (!old.is_object ())
    throw IOError (dj.string (), "malformed: not a JSON object");
  old.erase ("frames");
  old.erase ("train");
  old.erase ("test");
  const ojson now = descriptionJSON (description);
  if (old != now) {
    std::string diff;
    for (auto it = now.begin (); it != now.end (); ++it) {
      const auto o = old.find (it.key ());
      if (o == old.end () || *o != it.value ())
        diff += std::string (diff.empty () ? "" : "; ") + it.key () + ": " + it.value ().dump () + " given, "
                + (o == old.end () ? std::string ("none") : o->dump ()) + " in dataset.json";
    }
    for (auto it = old.begin (); it != old.end (); ++it)
      if (now.find (it.key ()) == now.end ())
        diff += std::string (diff.empty () ? "" : "; ") + it.key () + ": in dataset.json, unknown here";
    throw InvalidInput (dj.string () + " describes frames of other parameters (" + diff
                        + "); write into another folder");
  }
}

void
writeDatasetDescription (const std::string& root, const DatasetDescription& description, std::size_t train,
                         std::size_t test)
{
  ojson d = descriptionJSON (description);
  d["frames"] = train + test;
  d["train"] = train;
  d["test"] = test;
  atomicWriteString ((fs::path (root) / "dataset.json").string (), d.dump (1) + "\n");
}

} // namespace dataset
} // namespace dss
} // namespace pcl
