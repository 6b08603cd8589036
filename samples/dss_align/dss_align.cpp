/*
 * pcl_dss: dss_align -- gravity alignment and room orientation of an RGB-D frame (issue #5).
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * dss_align --input <SUN RGB-D folder | depth.png | cloud.pcd> --output <folder> [--fx --fy --cx --cy | --intrinsics K]
 *   writes <folder>/<stem>_upright.pcd, <stem>_upright.ply (the upright cloud, x right, y forward, z up) and
 *   <stem>_align.json (estimated Rtilt, status, room yaw, floor height, angle to the frame's own Rtilt if it has one).
 * dss_align --eval-synthetic N [--seed S] [--output folder]
 *   runs the same estimation on N synthetic scenes and reports tilt, yaw (mod 90) and floor height errors
 *   (median, 95th percentile, max) against the generator's ground truth.
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/strings.h>
#include <pcl/dss/filters/preprocessing.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/writers.h>
#if DSS_HAVE_SYNTHETIC
#include <pcl/dss/synthetic/scene_generator.h>
#endif

#include <pcl/console/print.h>
#include <pcl/point_types.h>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "tool_support.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace pcl::dss;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;
using json = nlohmann::json;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
using tools::say;

/** CPU time of the calling thread (s): frame timings that do not depend on how loaded the machine is. */
double
threadCpu ()
{
  timespec ts{};
  clock_gettime (CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double> (ts.tv_sec) + 1e-9 * static_cast<double> (ts.tv_nsec);
}

json
matrixJSON (const Eigen::Matrix3f& m)
{
  json rows = json::array ();
  for (int r = 0; r < 3; ++r)
    rows.push_back ({m (r, 0), m (r, 1), m (r, 2)});
  return rows;
}

/** Gravity alignment (estimated, or the given Rtilt) then room orientation on the upright result. */
PreprocessingResult
align (const Cloud::ConstPtr& cloud, Cloud& upright, const Eigen::Matrix3f* given_rtilt, bool allow_fallback,
       int threads)
{
  Preprocessing<pcl::PointXYZRGB> pre;
  pre.setInputCloud (cloud);
  pre.setAllowFallback (allow_fallback);
  pre.setNumberOfThreads (threads);
  if (given_rtilt)
    pre.setRtilt (*given_rtilt);
  try {
    pre.compute (upright);
  } catch (const InvalidInput&) {
    // the result holds the estimate and the reason
  }
  return pre.getResult ();
}

json
outcomeJSON (const InputFrame& in, const PreprocessingResult& o, bool used_given)
{
  const GravityEstimate& g = o.gravity;
  const bool failed = !o.gravity_ok;
  json j;
  j["frame"] = in.frame.name;
  j["status"] = toString (g.status);
  j["ok"]
      = !failed
        && (g.status == GravityStatus::OK || g.status == GravityStatus::FLOOR || g.status == GravityStatus::MANHATTAN);
  j["fallback"] = !failed && g.status == GravityStatus::FALLBACK;
  j["failed"] = failed;
  j["rtilt_source"] = used_given ? "dataset" : "estimated";
  j["message"] = failed ? o.error : g.message;
  j["confidence"] = g.confidence;
  std::size_t finite = 0;
  for (const auto& p : *in.cloud)
    finite += std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z);
  j["input_points"] = finite;
  j["sampled_normals"] = g.num_normals;
  j["Rtilt"] = matrixJSON (g.Rtilt);
  j["camera_to_upright"] = matrixJSON (g.Rtilt * cameraToTiltFrame ());
  j["up"] = {g.up.x (), g.up.y (), g.up.z ()};
  j["tilt_deg"] = std::acos (std::clamp (static_cast<double> (upFromRtilt (g.Rtilt).z ()), -1.0, 1.0)) / kDeg;
  if (g.floor_inliers > 0)
    j["gravity_floor_inliers"] = g.floor_inliers;
  if (o.room_ok) {
    const RoomLayout& L = o.room;
    j["room"] = {{"yaw_rad", L.yaw},
                 {"yaw_deg", L.yaw / kDeg},
                 {"yaw_valid", L.yaw_valid},
                 {"yaw_confidence", L.yaw_confidence},
                 {"yaw_planes", L.yaw_planes},
                 {"floor_height", L.floor_height},
                 {"floor_from_plane", L.floor_from_plane},
                 {"floor_inliers", L.floor_inliers},
                 {"floor_points_below", L.floor_points_below}};
  } else
    j["room"] = nullptr;
  if (in.has_rtilt) {
    const Eigen::Matrix3f& rtilt = in.frame.camera.Rtilt;
    j["dataset_Rtilt"] = matrixJSON (rtilt);
    j["tilt_angle_to_dataset_deg"] = tiltAngleBetween (g.Rtilt, rtilt) / kDeg;
    j["rotation_angle_to_dataset_deg"] = rotationAngleBetween (g.Rtilt, rtilt) / kDeg;
  } else
    j["dataset_Rtilt"] = nullptr;
  j["timing_ms"] = {{"gravity", o.gravity_ms}, {"room", o.room_ms}};
  return j;
}

// ------------------------------------------------------------------------------------------------------------------
// Evaluation on synthetic scenes

struct Stats
{
  double median = 0, p95 = 0, max = 0, mean = 0;
  std::size_t n = 0;
};

/** Median, 95th percentile (nearest rank) and max of \a v. */
Stats
stats (std::vector<double> v)
{
  Stats s;
  s.n = v.size ();
  if (v.empty ())
    return s;
  std::sort (v.begin (), v.end ());
  auto rank = [&] (double q) {
    const std::size_t k = static_cast<std::size_t> (std::ceil (q * static_cast<double> (v.size ())));
    return v[std::min (v.size () - 1, k > 0 ? k - 1 : 0)];
  };
  s.median = v.size () % 2 ? v[v.size () / 2] : 0.5 * (v[v.size () / 2 - 1] + v[v.size () / 2]);
  s.p95 = rank (0.95);
  s.max = v.back ();
  double sum = 0;
  for (double x : v)
    sum += x;
  s.mean = sum / static_cast<double> (v.size ());
  return s;
}

#if DSS_HAVE_SYNTHETIC
/** Yaw of the room axis \a yaw_est (measured in the estimated upright frame) seen in the true upright frame. */
double
yawInTrueFrame (float yaw_est, const Eigen::Matrix3f& R_est, const Eigen::Matrix3f& R_true)
{
  const Eigen::Vector3f d (std::cos (yaw_est), std::sin (yaw_est), 0.f);
  const Eigen::Vector3f t = R_true * R_est.transpose () * d;
  return std::atan2 (t.y (), t.x ());
}

struct SceneResult
{
  std::string name;
  std::string status;
  double tilt_deg = 0, yaw_deg = 0, yaw_true_tilt_deg = 0, floor_cm = 0;
  double true_pitch_deg = 0, true_roll_deg = 0, true_yaw_deg = 0, true_height = 0;
  bool failed = false, yaw_valid = false, floor_from_plane = false;
  double ms = 0, cpu_ms = 0;
  double gravity_floor_cm = -1; ///< |floor of the gravity estimate's plane - truth| (-1: no floor plane)
  int room_floor_inliers = 0;
  double true_floor_share = 0; ///< share of the valid depth pixels that see the floor (ground truth)
};

int
evalSynthetic (int n, int first, std::uint64_t seed, float image_scale, int threads, const std::string& output)
{
  SyntheticSceneGenerator::Params gp;
  gp.seed = seed;
  gp.image_scale = image_scale;
  const SyntheticSceneGenerator gen (gp);
  std::unique_ptr<tools::OutputFolder> staged; // checked before the work, renamed into place at the end
  if (!output.empty ())
    staged = std::make_unique<tools::OutputFolder> (output);
  std::vector<SceneResult> res (static_cast<std::size_t> (n));
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  tools::Progress bar (static_cast<std::size_t> (n), "scenes");
  tools::parallelFor (static_cast<std::size_t> (n), threads, [&] (std::size_t k) {
    SyntheticSceneInfo info;
    const RGBDFrame f = gen.generate (static_cast<std::uint64_t> (first + k), &info);
    const Cloud::Ptr cloud = frameToCloud (f, PointFrame::CAMERA);
    SceneResult& r = res[static_cast<std::size_t> (k)];
    r.name = f.name;
    r.true_pitch_deg = info.camera_pitch / kDeg;
    r.true_roll_deg = info.camera_roll / kDeg;
    r.true_yaw_deg = info.room_yaw / kDeg;
    r.true_height = info.camera_height;
    {
      std::size_t valid = 0;
      for (const float d : f.depth)
        valid += d > 0.f && std::isfinite (d);
      int floor_px = 0;
      for (const auto& o : info.objects)
        if (o.kind == SyntheticObjectInfo::STRUCTURE && o.name == "floor")
          floor_px += o.visible_points;
      r.true_floor_share = valid ? static_cast<double> (floor_px) / static_cast<double> (valid) : 0.0;
    }
    Cloud upright;
    const double ts = tools::now (), tc = threadCpu ();
    const PreprocessingResult o = align (cloud, upright, nullptr, true, 1);
    r.ms = 1e3 * (tools::now () - ts);
    r.cpu_ms = 1e3 * (threadCpu () - tc);
    r.status = toString (o.gravity.status);
    r.failed = !o.gravity_ok || !o.room_ok;
    if (!r.failed) {
      r.tilt_deg = tiltAngleBetween (o.gravity.Rtilt, f.camera.Rtilt) / kDeg;
      r.yaw_valid = o.room.yaw_valid;
      r.yaw_deg = yawDifferenceMod90 (static_cast<float> (yawInTrueFrame (o.room.yaw, o.gravity.Rtilt, f.camera.Rtilt)),
                                      info.room_yaw)
                  / kDeg;
      r.floor_from_plane = o.room.floor_from_plane;
      r.floor_cm = 100.0 * std::abs (o.room.floor_height + info.camera_height);
      r.room_floor_inliers = o.room.floor_inliers;
      if (o.gravity.floor_inliers > 0)
        r.gravity_floor_cm = 100.0 * std::abs (-o.gravity.floor_plane (3) + info.camera_height);
      // the yaw estimator alone: on the cloud made upright with the true Rtilt
      RoomOrientation<pcl::PointXYZRGB> ro;
      ro.setInputCloud (frameToCloud (f, PointFrame::UPRIGHT));
      RoomLayout L;
      try {
        ro.compute (L);
        r.yaw_true_tilt_deg = yawDifferenceMod90 (L.yaw, info.room_yaw) / kDeg;
      } catch (const InvalidInput&) {
        r.yaw_true_tilt_deg = 45.0;
      }
    }
    const std::size_t d = ++done;
    std::lock_guard<std::mutex> lock (progress_mutex);
    bar.update (d, d == static_cast<std::size_t> (n));
  });

  std::vector<double> tilt, yaw, yaw_tt, floor_cm, ms, cpu_ms;
  int failed = 0, n_floor = 0, n_manhattan = 0, n_fallback = 0, yaw_invalid = 0, floor_pct = 0;
  for (const auto& r : res) {
    if (r.failed) {
      ++failed;
      continue;
    }
    tilt.push_back (r.tilt_deg);
    yaw.push_back (r.yaw_deg);
    yaw_tt.push_back (r.yaw_true_tilt_deg);
    floor_cm.push_back (r.floor_cm);
    ms.push_back (r.ms);
    cpu_ms.push_back (r.cpu_ms);
    n_floor += r.status == "FLOOR";
    n_manhattan += r.status == "MANHATTAN";
    n_fallback += r.status == "FALLBACK";
    yaw_invalid += !r.yaw_valid;
    floor_pct += !r.floor_from_plane;
  }
  const Stats st = stats (tilt), sy = stats (yaw), syt = stats (yaw_tt), sf = stats (floor_cm), sm = stats (ms),
              sc = stats (cpu_ms);
  std::ostringstream md;
  char buf[512];
  std::snprintf (buf, sizeof (buf),
                 "Synthetic scenes: %d (seed %llu, image scale %.2f), %d failed; gravity from the floor %d, "
                 "Manhattan %d, fallback %d; yaw flagged invalid %d; floor from a percentile %d\n\n",
                 n, static_cast<unsigned long long> (seed), static_cast<double> (image_scale), failed, n_floor,
                 n_manhattan, n_fallback, yaw_invalid, floor_pct);
  md << buf;
  md << "| error | median | 95th pct | max | mean | target |\n|---|---|---|---|---|---|\n";
  auto row = [&] (const char* what, const Stats& s, const char* target) {
    std::snprintf (buf, sizeof (buf), "| %s | %.2f | %.2f | %.2f | %.2f | %s |\n", what, s.median, s.p95, s.max, s.mean,
                   target);
    md << buf;
  };
  row ("tilt (deg)", st, "median < 1, p95 < 3");
  row ("room yaw mod 90 (deg)", sy, "median < 2");
  row ("room yaw mod 90, true tilt (deg)", syt, "(yaw estimator alone)");
  row ("floor height (cm)", sf, "< 3");
  row ("wall time per frame (ms, gravity + room)", sm, "");
  row ("CPU time per frame (ms, gravity + room)", sc, "");
  std::cout << md.str ();
  const bool pass = failed == 0 && st.median < 1.0 && st.p95 < 3.0 && sy.median < 2.0 && sf.median < 3.0;
  std::cout << (pass ? "targets met\n" : "targets NOT met\n");

  if (staged) {
    const fs::path out (staged->path ());
    std::ostringstream csv;
    csv << "name,status,failed,tilt_deg,yaw_deg,yaw_true_tilt_deg,floor_cm,yaw_valid,floor_from_plane,"
           "true_pitch_deg,true_roll_deg,true_yaw_deg,true_height_m,ms,cpu_ms,gravity_floor_cm,room_floor_inliers,true_"
           "floor_share\n";
    for (const auto& r : res) {
      std::snprintf (buf, sizeof (buf),
                     "%s,%s,%d,%.4f,%.4f,%.4f,%.3f,%d,%d,%.3f,%.3f,%.3f,%.4f,%.2f,%.2f,%.3f,%d,%.4f\n", r.name.c_str (),
                     r.status.c_str (), r.failed, r.tilt_deg, r.yaw_deg, r.yaw_true_tilt_deg, r.floor_cm, r.yaw_valid,
                     r.floor_from_plane, r.true_pitch_deg, r.true_roll_deg, r.true_yaw_deg, r.true_height, r.ms,
                     r.cpu_ms, r.gravity_floor_cm, r.room_floor_inliers, r.true_floor_share);
      csv << buf;
    }
    atomicWriteString ((out / "eval_synthetic.csv").string (), csv.str ());
    atomicWriteString ((out / "eval_synthetic.md").string (), md.str ());
    staged->commit ();
    say ("wrote " + (fs::path (output) / "eval_synthetic.csv").string () + " and eval_synthetic.md");
  }
  return pass ? 0 : 3;
}
#endif

} // namespace

int
main (int argc, char** argv)
{
  tools::setToolName ("dss_align");
  CLI::App app{"dss_align: gravity alignment (Rtilt) and room orientation (yaw, floor height) of an RGB-D frame; "
               "writes the upright cloud (x right, y forward, z up) as PCD and PLY and the estimate as JSON"};
  tools::CommonFlags flags;
  tools::CommonFlagHelp help;
  help.input = "SUN RGB-D frame folder, a 16-bit depth PNG (with --intrinsics or --fx --fy --cx --cy), or a .pcd "
               "cloud in the camera frame (x right, y down, z forward)";
  help.output = "output folder (created): <stem>_upright.pcd, <stem>_upright.ply, <stem>_align.json; with "
                "--eval-synthetic: eval_synthetic.csv and eval_synthetic.md (optional)";
  help.device = "cpu (gravity alignment runs on the CPU only)";
  help.threads = "CPU threads (normal estimation of unorganised clouds; scenes in parallel with --eval-synthetic; "
                 "0 = all)";
#if DSS_HAVE_SYNTHETIC
  help.seed = "seed of the synthetic scenes";
#endif
  tools::addCommonFlags (app, flags, help);
  FrameSourceOptions fo;
  std::string depth_format = "mm";
  int eval_n = 0, eval_first = 0;
  float image_scale = 1.f;
  bool use_dataset = false, no_fallback = false;
  app.add_option ("--intrinsics", fo.intrinsics_file,
                  "depth PNG: intrinsics file, 3x3 K row-major (SUN RGB-D intrinsics.txt)");
  // coarse bounds here; against the image size once it is read (checkIntrinsicsForImage)
  app.add_option ("--fx", fo.fx, "depth PNG: focal length x (pixels)")->check (tools::finiteIn (0, 1e5));
  app.add_option ("--fy", fo.fy, "depth PNG: focal length y (pixels)")->check (tools::finiteIn (0, 1e5));
  app.add_option ("--cx", fo.cx, "depth PNG: principal point x (pixels)")->check (tools::finiteIn (-1e5, 1e5));
  app.add_option ("--cy", fo.cy, "depth PNG: principal point y (pixels)")->check (tools::finiteIn (-1e5, 1e5));
  app.add_option ("--depth-format", depth_format,
                  "depth PNG encoding: mm (value / 1000), tum (value / 5000), sunrgbd (3-bit rotation, mm)")
      ->check (CLI::IsMember ({"mm", "tum", "sunrgbd"}))
      ->capture_default_str ();
  app.add_option ("--color", fo.color_file, "depth PNG: colour image for the cloud (optional)");
  app.add_option ("--pixel-offset", fo.pixel_offset,
                  "depth PNG: added to 0-based pixel indices before back-projection (1 = SUN RGB-D toolbox)")
      ->check (tools::finiteIn (-1, 1))
      ->capture_default_str ();
  app.add_option ("--max-depth", fo.max_depth, "depths beyond this (m) are ignored")
      ->check (tools::finiteIn (0.1, 100))
      ->capture_default_str ();
  app.add_flag ("--use-dataset-rtilt", use_dataset,
                "rotate with the frame's own Rtilt (SUN RGB-D extrinsics) instead of the estimate; the room yaw "
                "and floor are still estimated");
  app.add_flag ("--no-fallback", no_fallback,
                "fail (exit 2) instead of writing a level-camera cloud when no gravity cue is found");
#if DSS_HAVE_SYNTHETIC
  app.add_option ("--eval-synthetic", eval_n,
                  "evaluate on N synthetic scenes (SyntheticSceneGenerator) instead of aligning --input")
      ->check (tools::integerIn (1, 1000000));
  app.add_option ("--eval-first", eval_first, "index of the first synthetic scene evaluated")
      ->check (tools::integerIn (0, 1000000000))
      ->capture_default_str ();
  app.add_option ("--image-scale", image_scale, "synthetic image scale (1 = the sensors' full resolution)")
      ->check (tools::finiteIn (0.1, 1))
      ->capture_default_str ();
#endif
  CLI11_PARSE (app, argc, argv);
  // PCL's own console chatter (RANSAC samples "too similar or collinear" ...) is no news to the user: results and
  // failures are reported by the tool itself
  if (flags.quiet || eval_n > 0)
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
  const std::string& input = flags.input;
  const std::string& output = flags.output;

  try {
#if DSS_HAVE_SYNTHETIC
    if (eval_n > 0) {
      if (!input.empty ())
        throw InvalidInput ("[dss_align] --eval-synthetic takes no --input");
      return evalSynthetic (eval_n, eval_first, flags.seed, image_scale, flags.threads, output);
    }
#endif
    (void)image_scale;
    (void)eval_first;
    if (input.empty () || output.empty ())
      throw InvalidInput ("[dss_align] --input and --output are required (or --eval-synthetic N)");
    const double t0 = tools::now ();
    say ("reading " + input);
    fo.depth_encoding = parseDepthEncoding (depth_format);
    fo.load_boxes = false;
    const InputFrame in = loadInputFrame (input, fo);
    if (use_dataset && !in.has_rtilt)
      throw InvalidInput ("[dss_align] --use-dataset-rtilt: " + input + " has no extrinsics (no dataset Rtilt)");
    tools::OutputFolder staged (output); // checked before the work, renamed into place at the end
    Cloud upright;
    const PreprocessingResult o
        = align (in.cloud, upright, use_dataset ? &in.frame.camera.Rtilt : nullptr, !no_fallback, flags.threads);
    const json j = outcomeJSON (in, o, use_dataset);
    const fs::path stem = fs::path (staged.path ()) / in.frame.name;
    const std::string json_path = (fs::path (output) / in.frame.name).string () + "_align.json";
    atomicWriteString (stem.string () + "_align.json", j.dump (2) + "\n");
    if (!o.gravity_ok) {
      staged.commit (); // the JSON records the failure
      std::cerr << "dss_align: " << input << ": " << o.error << " (status in " << json_path << ")" << std::endl;
      return 2;
    }
    writeCloudPCD (stem.string () + "_upright.pcd", upright);
    writeCloudPLY (stem.string () + "_upright.ply", upright);
    staged.commit ();
    char buf[400];
    std::snprintf (buf, sizeof (buf), "%s: %s, tilt %.2f deg, room yaw %.2f deg%s, floor %.3f m%s",
                   in.frame.name.c_str (), toString (o.gravity.status), j["tilt_deg"].get<double> (),
                   o.room_ok ? o.room.yaw / kDeg : 0.0, o.room_ok && o.room.yaw_valid ? "" : " (invalid)",
                   o.room_ok ? o.room.floor_height : 0.f, o.room_ok && o.room.floor_from_plane ? "" : " (percentile)");
    std::string line = buf;
    if (in.has_rtilt) {
      std::snprintf (buf, sizeof (buf), ", %.2f deg from the dataset's Rtilt",
                     j["tilt_angle_to_dataset_deg"].get<double> ());
      line += buf;
    }
    if (o.gravity.status == GravityStatus::FALLBACK)
      line += " [FALLBACK: " + o.gravity.message + "]";
    say (line);
    std::snprintf (buf, sizeof (buf), "wrote %s_{upright.pcd,upright.ply,align.json} in %.2f s",
                   (fs::path (output) / in.frame.name).c_str (), tools::now () - t0);
    say (buf);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "dss_align: " << e.what () << std::endl;
    return 1;
  }
}
