/*
 * pcl_dss: dss_proposals -- 3D Region Proposal Network proposals for SUN RGB-D frame folders or held-out synthetic
 * scenes. SPDX-License-Identifier: BSD-3-Clause
 *
 * dss_proposals --input <frame folder | dataset folder> --model <RPN model folder> --output <folder>
 *               [--device cpu|cuda] [--top 2000] [--pictures 10] [--top-drawn 30] [--room-yaw R | --true-room-yaw]
 * dss_proposals --synthetic N --seed S --model <dir> --output <folder> [--evaluate]
 * Writes <output>/<frame>.json (detections schema, kind "proposals": the files dss_3dss --evaluate --proposals
 * RPN=<output> joins as the RPN's rows, next to 3D-SS on the same frames), <frame>_top.png (the best --top-drawn
 * proposals and the ground truth on the colour image), <frame>_bev.png (bird's-eye view) and summary.json (per
 * frame: proposals, empty-anchor share, times; skipped frames with the reason). With --evaluate: recall at IoU 0.25
 * and 0.5 and ABO over the frames (evaluation.json). A frame that cannot be read or has no valid depth is skipped
 * and reported; a single --input frame that fails is an error and nothing is written.
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/filters/room_orientation.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/sunrgbd.h>
#include <pcl/dss/io/writers.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {

struct Args
{
  std::string input, model, output, device = "cpu", storage = "float16";
  int synthetic = 0, top = 2000, pictures = 10, top_drawn = 30, threads = 0;
  std::uint64_t seed = 1;
  float synthetic_scale = 1.f, room_yaw = std::numeric_limits<float>::quiet_NaN ();
  bool true_room_yaw = false, evaluate = false, quiet = false;
};

double
now ()
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now ().time_since_epoch ()).count ();
}

/** The room yaw of an upright cloud (pcl_dss_filters' RoomOrientation); 0 with a note when it cannot be estimated. */
float
estimateYaw (const pcl::PointCloud<pcl::PointXYZRGB>::Ptr& upright, std::string& note)
{
  try {
    RoomOrientation<pcl::PointXYZRGB> room;
    room.setInputCloud (upright);
    RoomLayout layout;
    room.compute (layout);
    if (!layout.yaw_valid)
      note = "room yaw not found (too few wall normals): 0 used";
    return layout.yaw;
  } catch (const InvalidInput& e) {
    note = std::string ("room yaw not estimated (") + e.what () + "): 0 used";
    return 0.f;
  }
}

int
run (const Args& a)
{
  if (a.input.empty () == (a.synthetic == 0))
    throw InvalidInput ("[dss_proposals] give exactly one of --input and --synthetic");
  if (a.true_room_yaw && a.synthetic == 0)
    throw InvalidInput ("[dss_proposals] --true-room-yaw needs --synthetic (real frames have no true room yaw)");
  RPNRunOptions ro;
  ro.device = a.device == "cuda" ? TSDFDevice::CUDA : TSDFDevice::CPU;
  ro.storage = a.storage == "float32" ? DType::Float32 : DType::Float16;
  ro.threads = a.threads;
  RegionProposalNetwork::Ptr rpn = RegionProposalNetwork::load (a.model, ro);
  RpnProposalOptions po = rpn->config ().proposals;
  po.top_total = a.top;
  rpn->setProposalOptions (po);

  // the frames: folders, or the first N held-out (test split) synthetic scenes, as dss_3dss picks them
  std::vector<std::string> folders;
  std::vector<std::uint64_t> scenes;
  SyntheticSceneGenerator::Params gp;
  gp.seed = a.seed;
  gp.image_scale = a.synthetic_scale;
  const SyntheticSceneGenerator gen (gp);
  if (!a.input.empty ()) {
    if (!fs::is_directory (a.input))
      throw IOError (a.input, "not a folder");
    if (fs::exists (fs::path (a.input) / "intrinsics.txt"))
      folders.push_back (a.input);
    else
      folders = listSUNRGBDFrames (a.input);
    if (folders.empty ())
      throw IOError (a.input, "no SUN RGB-D frame folders (intrinsics.txt + depth/) below it");
  } else
    for (std::uint64_t k = 0; static_cast<int> (scenes.size ()) < a.synthetic; ++k)
      if (gen.isTestScene (k))
        scenes.push_back (k);
  const bool single = folders.size () == 1 && fs::exists (fs::path (a.input) / "intrinsics.txt");
  const std::size_t nf = folders.size () + scenes.size ();

  nlohmann::json summary = {{"model", a.model},
                            {"device", a.device},
                            {"frames", nlohmann::json::array ()},
                            {"skipped", nlohmann::json::array ()}};
  BoxesPerImage proposals, truth;
  bool created = false;
  const double t_all = now ();
  for (std::size_t i = 0; i < nf; ++i) {
    const double t0 = now ();
    std::string name = i < folders.size () ? folders[i] : "scene " + std::to_string (scenes[i - folders.size ()]);
    try {
      RGBDFrame frame;
      float yaw = a.room_yaw;
      std::string note;
      if (i < folders.size ())
        frame = loadSUNRGBDFrame (folders[i]);
      else {
        SyntheticSceneInfo info;
        frame = gen.generate (scenes[i - folders.size ()], &info);
        if (a.true_room_yaw)
          yaw = info.room_yaw;
      }
      name = frame.name;
      const auto cloud = frameToCloud (frame, PointFrame::UPRIGHT);
      if (!std::isfinite (yaw))
        yaw = estimateYaw (cloud, note);
      std::vector<float> xyz (3 * cloud->size ());
      for (std::size_t p = 0; p < cloud->size (); ++p) {
        xyz[3 * p] = (*cloud)[p].x;
        xyz[3 * p + 1] = (*cloud)[p].y;
        xyz[3 * p + 2] = (*cloud)[p].z;
      }
      const RPNResult r = rpn->compute (xyz.data (), frame.camera, yaw);
      if (!created) { // only once a frame has worked: a failing single frame leaves nothing behind
        createFolder (a.output);
        created = true;
      }
      writeDetectionsJSON ((fs::path (a.output) / (frame.name + ".json")).string (), frame.name, r.boxes, "proposals");
      if (a.pictures < 0 || static_cast<int> (i) < a.pictures) {
        const OrientedBox3DVector shown (r.boxes.begin (),
                                         r.boxes.begin () + std::min<std::size_t> (r.boxes.size (), a.top_drawn));
        RenderOptions opt;
        opt.draw_labels = false;
        writeOverlayPNG ((fs::path (a.output) / (frame.name + "_top.png")).string (), frame, shown, &frame.boxes, opt);
        writeBirdsEyePNG ((fs::path (a.output) / (frame.name + "_bev.png")).string (), *cloud, shown, &frame.boxes,
                          opt);
      }
      proposals.push_back (r.boxes);
      truth.push_back (frame.boxes);
      nlohmann::json f = {{"frame", frame.name},
                          {"proposals", r.boxes.size ()},
                          {"room_yaw", yaw},
                          {"empty_anchor_share", 1.0 - static_cast<double> (r.num_non_empty) / r.num_anchors},
                          {"tsdf_ms", r.tsdf_ms},
                          {"net_ms", r.net_ms},
                          {"decode_ms", r.decode_ms},
                          {"total_s", now () - t0}};
      if (!note.empty ())
        f["note"] = note;
      summary["frames"].push_back (f);
      if (!a.quiet)
        std::cerr << "dss_proposals: [" << i + 1 << "/" << nf << "] " << frame.name << ": " << r.boxes.size ()
                  << " proposals, " << static_cast<int> (100.0 * f["empty_anchor_share"].get<double> ())
                  << "% anchors empty, TSDF " << static_cast<int> (r.tsdf_ms) << " ms, net "
                  << static_cast<int> (r.net_ms) << " ms, decoding " << static_cast<int> (r.decode_ms) << " ms"
                  << (note.empty () ? "" : "; " + note) << "\n";
    } catch (const Exception& e) {
      if (single)
        throw;
      summary["skipped"].push_back ({{"frame", name}, {"reason", e.what ()}});
      std::cerr << "dss_proposals: skipped " << name << ": " << e.what () << "\n";
    }
  }
  if (!created)
    throw InvalidInput ("[dss_proposals] no frame could be processed (" + std::to_string (nf) + " tried)");
  summary["seconds"] = now () - t_all;
  if (a.evaluate) {
    const ProposalStats s25 = evaluateProposals (proposals, truth, 0.25f, a.top);
    const ProposalStats s50 = evaluateProposals (proposals, truth, 0.5f, a.top);
    const nlohmann::json ev = {{"frames", proposals.size ()}, {"num_gt", s25.num_gt}, {"recall_25", s25.recall},
                               {"recall_50", s50.recall},     {"abo", s25.abo},       {"max_proposals", a.top}};
    atomicWriteString ((fs::path (a.output) / "evaluation.json").string (), ev.dump (2) + "\n");
    std::cout << "RPN on " << proposals.size () << " frames (" << s25.num_gt << " ground-truth boxes, " << a.top
              << " proposals): recall@0.25 " << s25.recall << ", recall@0.5 " << s50.recall << ", ABO " << s25.abo
              << "\n(per class and beside 3D-SS: dss_3dss --evaluate ... --proposals RPN=" << a.output << ")\n";
  }
  atomicWriteString ((fs::path (a.output) / "summary.json").string (), summary.dump (1) + "\n");
  return summary["skipped"].empty () ? 0 : 2;
}

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_proposals: 3D Region Proposal Network proposals (detections-schema JSON and pictures)"};
  Args a;
  app.add_option ("-i,--input", a.input,
                  "a SUN RGB-D frame folder, or a dataset folder of frames (searched recursively)");
  app.add_option ("--synthetic", a.synthetic, "instead of --input: the first N held-out synthetic scenes of --seed")
      ->check (CLI::PositiveNumber);
  app.add_option ("--seed", a.seed, "seed of the synthetic scenes");
  app.add_option ("--synthetic-scale", a.synthetic_scale, "image scale of the synthetic scenes (1 = sensor size)")
      ->check (CLI::Range (0.1f, 2.f));
  app.add_option ("-m,--model", a.model, "RPN model folder (model.json, spec.json, weights.safetensors)")->required ();
  app.add_option ("-o,--output", a.output, "output folder")->required ();
  app.add_option ("--device", a.device, "where the TSDF and the net run")->check (CLI::IsMember ({"cpu", "cuda"}));
  app.add_option ("--storage", a.storage, "activation storage on CUDA")->check (CLI::IsMember ({"float16", "float32"}));
  app.add_option ("--top", a.top, "proposals kept per frame (the paper: 2000)")->check (CLI::PositiveNumber);
  app.add_option ("--pictures", a.pictures, "pictures for the first N frames (0: none, -1: all)");
  app.add_option ("--top-drawn", a.top_drawn, "proposals drawn in the pictures")->check (CLI::NonNegativeNumber);
  app.add_option ("--room-yaw", a.room_yaw, "room yaw in radians (default: estimated per frame)");
  app.add_flag ("--true-room-yaw", a.true_room_yaw, "synthetic scenes: the generator's room yaw instead of estimating");
  app.add_option ("-j,--threads", a.threads, "CPU threads (0: all cores)")->check (CLI::NonNegativeNumber);
  app.add_flag ("--evaluate", a.evaluate, "recall at IoU 0.25 / 0.5 and ABO against the frames' ground truth");
  app.add_flag ("-q,--quiet", a.quiet, "no progress messages");
  CLI11_PARSE (app, argc, argv);
  try {
    return run (a);
  } catch (const std::exception& e) {
    std::cerr << "dss_proposals: " << e.what () << "\n";
    return 1;
  }
}
