/*
 * pcl_dss: dss_detect -- Deep Sliding Shapes detections (pcl_dss_recognition's Detector: gravity -> room -> RPN ->
 * ORN -> boxes) for a frame, a folder of frames or a dataset (pcl_dss_io's FrameSource: a SUN RGB-D frame folder, a
 * depth PNG with its colour image and intrinsics, an organised PCD whose colours make the image).
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * dss_detect --input <frame | folder of frames | dataset> --model <folder with rpn/ and orn/ [orn_depth/]>
 *            --output <folder> [--device cpu|cuda] [--top N] [--dataset-rtilt] [--min-score S] [--no-color]
 * Writes per frame <name>.json (detections schema), <name>_boxes.png (the boxes with labels and scores on the
 * colour image), <name>_bev.png (bird's-eye view), <name>_cloud.ply (the upright cloud) and <name>_boxes.ply (the
 * boxes as wireframes), and summary.json (per frame: boxes, stage times; skipped frames with the reason). A folder
 * runs as a stream with frames per second shown. A single frame that fails is an error and nothing is written.
 */
#include <tool_support.h>

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/writers.h>
#include <pcl/dss/recognition/detector.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>

namespace fs = std::filesystem;
using namespace pcl::dss;
namespace tools = pcl::dss::tools;

namespace {

struct Args
{
  tools::CommonFlags flags;
  FrameSourceOptions source;
  std::string storage = "float16";
  float min_score = 0.f;
  int top = 0;
  bool dataset_rtilt = false, no_color = false;
};

/** The camera of an input frame: its intrinsics, or for a PCD those of its organised points. */
CameraModel
cameraOf (const InputFrame& f)
{
  if (f.frame.camera.isValid ())
    return f.frame.camera;
  const auto& c = *f.cloud;
  if (!c.isOrganized ())
    throw InvalidInput ("[dss_detect] " + f.source
                        + ": an unorganised cloud has no image for the detector (organised clouds only)");
  std::vector<float> xyz (3 * c.size ());
  for (std::size_t i = 0; i < c.size (); ++i) {
    xyz[3 * i] = c[i].x;
    xyz[3 * i + 1] = c[i].y;
    xyz[3 * i + 2] = c[i].z;
  }
  return estimateCameraFromOrganized (xyz.data (), static_cast<int> (c.width), static_cast<int> (c.height));
}

/** True when the frame has a colour image registered to its depth (a PCD: its colours). */
bool
hasColor (const InputFrame& f)
{
  if (f.frame.depth.empty ()) // PCD: any non-black point
    for (const auto& p : *f.cloud)
      if (p.r || p.g || p.b)
        return true;
  return f.frame.colorRegistered ();
}

int
run (const Args& a)
{
  DetectorOptions o;
  o.device = a.flags.device == "cuda" ? TSDFDevice::CUDA : TSDFDevice::CPU;
  o.storage = a.storage == "float32" ? DType::Float32 : DType::Float16;
  o.threads = tools::resolveThreads (a.flags.threads);
  o.top = a.top;
  auto det = Detector<pcl::PointXYZRGB>::load (a.flags.model, o);
  det->preprocessing ().setNumberOfThreads (o.threads);
  FrameSource src (a.flags.input, a.source);
  const bool single = src.size () == 1;
  nlohmann::json summary = {{"model", a.flags.model},
                            {"device", a.flags.device},
                            {"frames", nlohmann::json::array ()},
                            {"skipped", nlohmann::json::array ()}};
  bool created = false;
  const double t_all = tools::now ();
  RenderOptions ro;
  ro.min_score = a.min_score;
  for (std::size_t i = 0; i < src.size (); ++i) {
    const double t0 = tools::now ();
    std::string name = src.getItemPath (i);
    try {
      const InputFrame f = src.load (i);
      name = f.frame.name.empty () ? fs::path (f.source).stem ().string () : f.frame.name;
      det->setCamera (cameraOf (f));
      if (a.dataset_rtilt && f.has_rtilt)
        det->setRtilt (f.frame.camera.Rtilt);
      else
        det->clearRtilt ();
      const bool color = !a.no_color && hasColor (f);
      det->setHasColor (color);
      det->setInputCloud (f.cloud);
      OrientedBox3DVector boxes;
      det->compute (boxes);
      const DetectorResult& r = det->getResult ();
      if (!created) { // only once a frame has worked: a failing single frame leaves nothing behind
        createFolder (a.flags.output);
        created = true;
      }
      const fs::path out (a.flags.output);
      writeDetectionsJSON ((out / (name + ".json")).string (), name, boxes);
      RGBDFrame shown = f.frame; // the boxes live in the detector's upright frame
      shown.camera.Rtilt = r.pre.Rtilt ();
      if (!shown.depth.empty ())
        writeOverlayPNG ((out / (name + "_boxes.png")).string (), shown, boxes,
                         f.has_ground_truth ? &f.frame.boxes : nullptr, ro);
      writeBirdsEyePNG ((out / (name + "_bev.png")).string (), det->getUprightCloud (), boxes,
                        f.has_ground_truth ? &f.frame.boxes : nullptr, ro);
      writeCloudPLY ((out / (name + "_cloud.ply")).string (), det->getUprightCloud ());
      writeBoxesPLY ((out / (name + "_boxes.ply")).string (), boxes);
      const double seconds = tools::now () - t0;
      summary["frames"].push_back ({{"frame", name},
                                    {"boxes", boxes.size ()},
                                    {"proposals", r.num_proposals},
                                    {"color", r.used_color},
                                    {"room_ok", r.pre.room_ok},
                                    {"preprocess_ms", r.preprocess_ms},
                                    {"rpn_ms", r.rpn_ms},
                                    {"orn_ms", r.orn_ms},
                                    {"orn_tsdf_ms", r.orn_tsdf_ms},
                                    {"orn_net_ms", r.orn_net_ms},
                                    {"orn_post_ms", r.orn_post_ms},
                                    {"seconds", seconds}});
      const double fps = static_cast<double> (summary["frames"].size ()) / std::max (1e-9, tools::now () - t_all);
      tools::say ("[" + std::to_string (i + 1) + "/" + std::to_string (src.size ()) + "] " + name + ": "
                  + std::to_string (boxes.size ()) + " boxes (" + std::to_string (r.num_proposals) + " proposals"
                  + (r.used_color ? ", colour" : ", depth only") + "), " + tools::fixed (seconds, 2) + " s, "
                  + tools::fixed (fps, 2) + " frames/s");
    } catch (const Exception& e) {
      if (single)
        throw;
      summary["skipped"].push_back ({{"frame", name}, {"reason", e.what ()}});
      std::cerr << "dss_detect: skipped " << name << ": " << e.what () << "\n";
    }
  }
  if (!created)
    throw InvalidInput ("[dss_detect] no frame could be processed (" + std::to_string (src.size ()) + " tried)");
  summary["seconds"] = tools::now () - t_all;
  atomicWriteString ((fs::path (a.flags.output) / "summary.json").string (), summary.dump (1) + "\n");
  return summary["skipped"].empty () ? 0 : 2;
}

} // namespace

int
main (int argc, char** argv)
{
  tools::setToolName ("dss_detect");
  CLI::App app{"dss_detect: Deep Sliding Shapes detections (JSON, pictures, PLY) of a frame, a folder or a dataset"};
  Args a;
  tools::CommonFlagHelp help;
  help.input = "a SUN RGB-D frame folder, a depth PNG (with --intrinsics, --color), a PCD, a folder of frames or a "
               "dataset";
  help.output = "output folder";
  help.device = "where the TSDF and the nets run";
  help.devices = {"cpu", "cuda"};
  tools::addCommonFlags (app, a.flags, help);
  app.add_option ("-m,--model", a.flags.model,
                  "detector model folder: rpn/ and orn/ (and orn_depth/ for frames without colour)")
      ->check (CLI::ExistingDirectory);
  app.add_option ("--intrinsics", a.source.intrinsics_file, "depth PNG: intrinsics file, 3x3 K row-major");
  app.add_option ("--color", a.source.color_file, "depth PNG: its colour image (PNG or JPEG)");
  app.add_option ("--storage", a.storage, "activation storage on CUDA")->check (CLI::IsMember ({"float16", "float32"}));
  app.add_option ("--min-score", a.min_score, "boxes drawn in the pictures score at least this");
  app.add_option ("--top", a.top, "RPN proposals handed to the ORN (default: the RPN model's, 2000)")
      ->check (CLI::NonNegativeNumber);
  app.add_flag ("--dataset-rtilt", a.dataset_rtilt,
                "use a SUN RGB-D frame's own Rtilt (to score against its ground truth) instead of estimating it");
  app.add_flag ("--no-color", a.no_color, "ignore colour: the depth-only ORN (orn_depth/)");
  CLI11_PARSE (app, argc, argv);
  try {
    if (a.flags.input.empty () || a.flags.output.empty () || a.flags.model.empty ())
      throw InvalidInput ("[dss_detect] --input, --model and --output are required");
    return run (a);
  } catch (const std::exception& e) {
    std::cerr << "dss_detect: " << e.what () << "\n";
    return 1;
  }
}
