/*
 * pcl_dss: dss_demo -- the pipeline as far as it exists, end to end, on one RGB-D frame.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Without --input it makes its own frame (SyntheticSceneGenerator, --seed / --scene), writes it in the SUN
 * RGB-D layout and reads it back like any dataset frame. Stages: depth -> organised cloud, gravity (estimated
 * and, where the frame has one, compared with its Rtilt), room yaw and floor, the TSDF scene volume, 3D
 * Selective Search proposals and their recall against the ground truth. Everything it computes is written
 * under --output: synth_<sensor>_<index>/ the input frame in the SUN RGB-D layout (synthetic input only)
 *   cloud_upright.pcd/.ply the upright cloud
 *   gt_boxes.ply           ground-truth wireframes;   gt_overlay.png  ground truth on the colour image
 *   birdseye.png           top view of the cloud with the ground truth (and the best proposals)
 *   tsdf.npy, tsdf.png     the directional TSDF (channels x 208 x 208 x 100) and a picture of its
 * near-surface voxels proposals.json/.png    3D-SS proposals (when the segmentation module is built)
 *   summary.json           every number printed, per stage, with timings
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/features/tsdf_estimation.h>
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/manhattan.h>
#include <pcl/dss/filters/preprocessing.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/sunrgbd.h>
#include <pcl/dss/io/writers.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include "tool_support.h"
#include "tsdf_pictures.h"
#ifdef DSS_DEMO_WITH_SEGMENTATION
#include <pcl/dss/segmentation/selective_search_3d.h>
#endif

#include <pcl/common/io.h>
#include <pcl/point_types.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

namespace fs = std::filesystem;
using namespace pcl::dss;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

namespace {

using tools::now;

/** The loader's options for the demo's frame: the cloud is made below, as its own stage. */
FrameSourceOptions
cloudless ()
{
  FrameSourceOptions o;
  o.make_cloud = false;
  return o;
}

/** One line per stage: name, time, what it found. */
void
report (nlohmann::json& summary, const std::string& stage, double seconds, const std::string& text)
{
  summary["stages"].push_back ({{"stage", stage}, {"seconds", seconds}, {"result", text}});
  if (!tools::isQuiet ())
    std::fprintf (stderr, "dss_demo: %-22s %8.3f s  %s\n", stage.c_str (), seconds, text.c_str ());
}

std::string
fmt (const char* f, double a)
{
  char buf[96];
  std::snprintf (buf, sizeof buf, f, a);
  return buf;
}

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_demo: the pcl_dss pipeline end to end on one RGB-D frame -- a synthetic frame it makes itself, "
               "or --input, a SUN RGB-D frame folder. Depth to cloud, gravity, room yaw and floor, TSDF volume"
#ifdef DSS_DEMO_WITH_SEGMENTATION
               ", 3D Selective Search proposals and their recall"
#endif
               "; results, pictures (PNG, PLY) and summary.json under --output"};
  tools::setToolName ("dss_demo");
  tools::CommonFlags flags;
  flags.output = "dss_demo_out";
  flags.threads = 0;
  tools::CommonFlagHelp help;
  help.input = "SUN RGB-D frame folder (default: a synthetic frame made from --seed/--scene)";
  help.output = "output folder (created)";
  help.seed = "synthetic scenes: generator seed";
  help.device = "TSDF on cpu | cuda";
  help.devices = {"cpu", "cuda"};
  help.quiet = "print only errors";
  tools::addCommonFlags (app, flags, help);
  app.get_option ("--output")->capture_default_str ();
  std::uint64_t scene = 0;
  bool estimate_tilt = false;
  app.add_option ("--scene", scene, "synthetic scenes: scene index")
      ->check (tools::integerIn (0, std::numeric_limits<long long>::max ()))
      ->capture_default_str ();
  app.add_flag ("--estimate-tilt", estimate_tilt,
                "use the estimated Rtilt downstream even where the frame has its own (default: the frame's, as "
                "Deep Sliding Shapes does; the estimate is always computed and compared)");
  CLI11_PARSE (app, argc, argv);
  const std::string &input = flags.input, &output = flags.output, &device = flags.device;
  const std::uint64_t seed = flags.seed;
  const int threads = flags.threads;

  nlohmann::json summary;
  summary["stages"] = nlohmann::json::array ();
  try {
    std::unique_ptr<tools::OutputFolder> staged; // written to a temporary folder, renamed into place at the end
    fs::path out;
    double t = now ();

    // ---- input: a frame in the SUN RGB-D layout, read (and so checked) before the output folder is made
    // ----------------------------------------------------------------
    RGBDFrame frame;
    if (!input.empty ()) {
      frame = loadInputFrame (input, cloudless ()).frame;
      if (frame.depth.empty ())
        throw IOError (input, "not an RGB-D frame (the demo needs depth and a camera)");
      staged = std::make_unique<tools::OutputFolder> (output);
      out = staged->path ();
    } else {
      staged = std::make_unique<tools::OutputFolder> (output);
      out = staged->path ();
      SyntheticSceneGenerator::Params params;
      params.seed = seed;
      SyntheticSceneGenerator gen (params);
      SyntheticSceneInfo info;
      const RGBDFrame synth = gen.generate (scene, &info);
      const std::string frame_dir = (out / synth.name).string ();
      fs::remove_all (frame_dir);
      saveSUNRGBDFrame (synth, frame_dir);
      summary["synthetic"] = {{"seed", seed},
                              {"scene", scene},
                              {"scene_type", info.scene_type},
                              {"room_yaw_deg", info.room_yaw * 180.0 / M_PI},
                              {"camera_height", info.camera_height},
                              {"camera_pitch_deg", info.camera_pitch * 180.0 / M_PI},
                              {"missing_depth", info.missing_depth}};
      report (summary, "synthesize", now () - t,
              synth.name + ", " + info.scene_type + ", " + std::to_string (synth.boxes.size ()) + " labelled objects");
      t = now ();
      frame = loadInputFrame (frame_dir, cloudless ()).frame; // the demo reads what it wrote, as a real frame
    }
    summary["frame"] = frame.name;
    report (summary, "read SUN RGB-D frame", now () - t,
            frame.name + ": " + std::to_string (frame.camera.width) + "x" + std::to_string (frame.camera.height) + ", "
                + std::to_string (frame.boxes.size ()) + " ground-truth boxes");

    // ---- depth -> organised cloud in the camera frame
    // -----------------------------------------------------------
    t = now ();
    RGBDFrame cam_frame = frame;
    Cloud::Ptr camera_cloud = frameToCloud (frame, PointFrame::CAMERA);
    std::size_t valid = 0;
    for (const auto& p : *camera_cloud)
      valid += std::isfinite (p.z) ? 1 : 0;
    report (summary, "depth to cloud", now () - t,
            std::to_string (valid) + " valid points ("
                + fmt ("%.1f", 100.0 * (1.0 - double (valid) / camera_cloud->size ())) + "% missing depth)");

    // ---- gravity, room yaw and floor (the preprocessing stage); the gravity estimate is always made and compared
    // with the frame's own Rtilt, which is used downstream unless asked (or the estimate failed)
    // -------------------------------------------------------------------------------------------------
    t = now ();
    Preprocessing<pcl::PointXYZRGB> pre;
    pre.setInputCloud (camera_cloud);
    pre.setNumberOfThreads (threads);
    const Cloud::Ptr upright (new Cloud);
    GravityEstimate g;
    bool estimated_downstream = false;
    if (estimate_tilt) {
      try {
        pre.compute (*upright);
        estimated_downstream = true;
      } catch (const InvalidInput&) {
        // FAILED: the frame's own tilt below
      }
      g = pre.getResult ().gravity;
    } else {
      GravityAlignment<pcl::PointXYZRGB> align;
      align.setInputCloud (camera_cloud);
      align.setNumberOfThreads (threads);
      align.estimate ();
      g = align.getEstimate ();
    }
    const float tilt_err = tiltAngleBetween (g.Rtilt, frame.camera.Rtilt) * 180.f / float (M_PI);
    summary["gravity"] = {{"status", toString (g.status)},
                          {"confidence", g.confidence},
                          {"angle_to_frame_rtilt_deg", tilt_err},
                          {"message", g.message}};
    report (summary, "gravity", now () - t,
            std::string (toString (g.status)) + ", " + fmt ("%.2f deg", tilt_err) + " from the frame's Rtilt");
    t = now ();
    if (!estimated_downstream) {
      pre.setRtilt (frame.camera.Rtilt);
      pre.compute (*upright);
    }
    if (!pre.getResult ().room_ok)
      throw InvalidInput ("[dss_demo] " + frame.name + ": " + pre.getResult ().error);
    cam_frame.camera.Rtilt = pre.getResult ().Rtilt ();
    const RoomLayout& layout = pre.getResult ().room;
    summary["room"] = {{"yaw_deg", layout.yaw * 180.0 / M_PI},
                       {"yaw_valid", layout.yaw_valid},
                       {"floor_height", layout.floor_height},
                       {"floor_from_plane", layout.floor_from_plane}};
    if (summary.contains ("synthetic")) {
      double dy = std::fmod (std::abs (summary["synthetic"]["room_yaw_deg"].get<double> () - layout.yaw * 180.0 / M_PI),
                             90.0);
      dy = std::min (dy, 90.0 - dy);
      summary["room"]["yaw_error_deg"] = dy;
      summary["room"]["floor_error_m"]
          = std::abs (layout.floor_height + summary["synthetic"]["camera_height"].get<double> ());
    }
    report (summary, "room orientation", now () - t,
            fmt ("yaw %.1f deg", layout.yaw * 180.0 / M_PI) + fmt (", floor at z = %.3f m", layout.floor_height));

    writeCloudPCD ((out / "cloud_upright.pcd").string (), *upright);
    writeCloudPLY ((out / "cloud_upright.ply").string (), *upright);
    writeBoxesPLY ((out / "gt_boxes.ply").string (), frame.boxes);
    writeOverlayPNG ((out / "gt_overlay.png").string (), cam_frame, frame.boxes);

    // ---- TSDF scene volume
    // -------------------------------------------------------------------------------------
    t = now ();
    TSDFEstimation<pcl::PointXYZRGB> tsdf;
    tsdf.setInputCloud (upright);
    tsdf.setCloudFrame (PointFrame::UPRIGHT);
    tsdf.setCameraModel (cam_frame.camera);
    tsdf.setSceneGrid (VoxelGrid::sceneDefault ());
    tsdf.setRoomYaw (layout.yaw);
    tsdf.setNumberOfThreads (threads);
    tsdf.setDevice (device == "cuda" ? TSDFDevice::CUDA : TSDFDevice::CPU);
    TSDFVolume vol;
    tsdf.compute (vol);
    const Cloud near = samples::nearSurfaceCloud (vol);
    report (summary, "TSDF scene volume", now () - t,
            std::to_string (vol.channels) + " x 208 x 208 x 100 on " + device + ", " + std::to_string (near.size ())
                + " near-surface voxels");
    saveTSDFNpy ((out / "tsdf.npy").string (), vol, 0);
    writePNG ((out / "tsdf.png").string (), samples::renderSplats (near, *upright, cam_frame.camera));
    summary["tsdf"] = {{"near_surface_voxels", near.size ()}, {"device", device}};

    OrientedBox3DVector shown;
#ifdef DSS_DEMO_WITH_SEGMENTATION
    // ---- 3D Selective Search proposals and their recall
    // ---------------------------------------------------------
    t = now ();
    SelectiveSearch3D<pcl::PointXYZRGB> ss;
    ss.setInputCloud (upright);
    ss.setRoomLayout (layout);
    OrientedBox3DVector proposals;
    ss.compute (proposals);
    const double ss_time = now () - t;
    writeDetectionsJSON ((out / "proposals.json").string (), frame.name, proposals, "proposals");
    std::string recall_text = "no ground truth";
    if (!frame.boxes.empty ()) {
      const ProposalStats s25 = evaluateProposals ({proposals}, {frame.boxes}, 0.25f, 2000);
      recall_text = fmt ("recall@0.25 %.1f%%", 100.0 * s25.recall) + fmt (", ABO %.3f", s25.abo);
      summary["proposals"] = {{"count", proposals.size ()}, {"recall_at_0.25", s25.recall}, {"abo", s25.abo}};
      // picture: for every ground-truth box its best proposal
      for (const auto& gt : frame.boxes) {
        float best = 0.f;
        const OrientedBox3D* bp = nullptr;
        for (const auto& p : proposals) {
          const float o = iou3d (gt, p);
          if (o > best)
            best = o, bp = &p;
        }
        if (bp) {
          OrientedBox3D b = *bp;
          b.label = gt.label;
          b.score = best;
          shown.push_back (b);
        }
      }
    }
    report (summary, "3D Selective Search", ss_time, std::to_string (proposals.size ()) + " proposals, " + recall_text);
    writeOverlayPNG ((out / "proposals.png").string (), cam_frame, shown, &frame.boxes);
#endif
    writeBirdsEyePNG ((out / "birdseye.png").string (), *upright, shown, &frame.boxes);

    const std::string text = summary.dump (2) + "\n";
    atomicWriteString ((out / "summary.json").string (), text);
    staged->commit ();
    if (!tools::isQuiet ())
      std::fprintf (stderr,
                    "dss_demo: wrote %s/{summary.json, cloud_upright.pcd/.ply, gt_boxes.ply, gt_overlay.png, "
                    "birdseye.png, tsdf.npy, tsdf.png%s}\n",
                    output.c_str (),
#ifdef DSS_DEMO_WITH_SEGMENTATION
                    ", proposals.json, proposals.png"
#else
                    ""
#endif
      );
  } catch (const std::exception& e) {
    std::cerr << "dss_demo: " << e.what () << std::endl;
    return 1;
  }
  return 0;
}
