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
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/strings.h>
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/dss/filters/room_orientation.h>
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/image.h>
#include <pcl/dss/io/rgbd_pairs.h>
#include <pcl/dss/io/sunrgbd.h>
#include <pcl/dss/io/writers.h>
#if DSS_HAVE_SYNTHETIC
#include <pcl/dss/synthetic/scene_generator.h>
#endif

#include <pcl/console/print.h>
#include <pcl/point_types.h>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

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

#ifdef _OPENMP
#include <omp.h>
#endif

namespace fs = std::filesystem;
using namespace pcl::dss;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;
using json = nlohmann::json;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
bool quiet = false;

void
say (const std::string& s)
{
  if (!quiet)
    std::cerr << "dss_align: " << s << std::endl;
}

double
now ()
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now ().time_since_epoch ()).count ();
}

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

/** One frame to align: a camera-frame cloud, and the frame's own Rtilt where it has one. */
struct Input
{
  std::string name;
  Cloud::Ptr cloud;
  bool has_rtilt = false;
  Eigen::Matrix3f rtilt = Eigen::Matrix3f::Identity ();
};

/** Intrinsics options of a depth-PNG input. */
struct IntrinsicsArgs
{
  float fx = 0.f, fy = 0.f, cx = 0.f, cy = 0.f;
  std::string file;
  std::string depth_format = "mm";
  std::string color;
  float pixel_offset = 0.f;
  float max_depth = 8.f;
};

bool
hasExtrinsics (const fs::path& folder)
{
  const fs::path e = folder / "extrinsics";
  if (!fs::is_directory (e))
    return false;
  for (const auto& entry : fs::directory_iterator (e))
    if (entry.is_regular_file () && entry.path ().extension () == ".txt")
      return true;
  return false;
}

Input
loadInput (const std::string& path, const IntrinsicsArgs& ia)
{
  Input in;
  const fs::path p (path);
  if (!fs::exists (p))
    throw IOError (path, "no such file or folder");
  if (fs::is_directory (p)) {
    SUNRGBDReadOptions opt;
    opt.load_boxes = false;
    opt.max_depth = ia.max_depth;
    const RGBDFrame f = loadSUNRGBDFrame (path, opt);
    in.name = f.name;
    in.cloud = frameToCloud (f, PointFrame::CAMERA);
    in.has_rtilt = hasExtrinsics (p);
    in.rtilt = f.camera.Rtilt;
    return in;
  }
  const std::string ext = toLowerAscii (p.extension ().string ());
  in.name = p.stem ().string ();
  if (ext == ".pcd") {
    in.cloud = loadPCD (path);
    return in;
  }
  if (ext != ".png")
    throw IOError (path, "not a SUN RGB-D frame folder, a depth .png or a .pcd");
  // depth PNG + intrinsics
  CameraModel cam;
  if (!ia.file.empty ()) {
    if (ia.fx > 0.f || ia.fy > 0.f)
      throw InvalidInput ("[dss_align] give either --intrinsics or --fx/--fy/--cx/--cy, not both");
    const Eigen::Matrix3f K = parseSUNRGBDIntrinsics (readFileToString (ia.file), ia.file);
    cam.fx = K (0, 0), cam.fy = K (1, 1), cam.cx = K (0, 2), cam.cy = K (1, 2);
  } else {
    if (!(ia.fx > 0.f) || !(ia.fy > 0.f))
      throw InvalidInput ("[dss_align] " + path + ": a depth PNG needs --intrinsics FILE or --fx --fy --cx --cy");
    cam.fx = ia.fx, cam.fy = ia.fy, cam.cx = ia.cx, cam.cy = ia.cy;
  }
  cam.pixel_offset = ia.pixel_offset;
  DepthImage depth;
  if (ia.depth_format == "sunrgbd")
    depth = loadSUNRGBDDepthPNG (path, ia.max_depth);
  else
    depth = loadDepthPNG (path, ia.depth_format == "tum" ? 5000.f : 1000.f, ia.max_depth);
  RGBDFrame f;
  f.name = in.name;
  cam.width = depth.width;
  cam.height = depth.height;
  f.camera = cam;
  f.depth = std::move (depth.data);
  if (!ia.color.empty ()) {
    ColorImage c = loadColorImage (ia.color);
    f.color_width = c.width;
    f.color_height = c.height;
    f.rgb = std::move (c.rgb);
  }
  in.cloud = frameToCloud (f, PointFrame::CAMERA);
  return in;
}

/** What the estimation found for one cloud. */
struct AlignOutcome
{
  GravityEstimate gravity;
  bool failed = false;
  std::string error; ///< why it failed (one line)
  RoomLayout room;
  bool room_ok = false;
  double gravity_ms = 0.0, room_ms = 0.0;
};

/** Gravity alignment (estimated, or the given Rtilt) then room orientation on the upright result. */
AlignOutcome
align (const Cloud::ConstPtr& cloud, const Cloud::Ptr& upright, const Eigen::Matrix3f* given_rtilt, bool allow_fallback,
       int threads)
{
  AlignOutcome out;
  GravityAlignment<pcl::PointXYZRGB> ga;
  ga.setInputCloud (cloud);
  ga.setAllowFallback (allow_fallback);
  ga.setNumberOfThreads (threads);
  if (given_rtilt)
    ga.setRtilt (*given_rtilt);
  const double t0 = now ();
  try {
    ga.filter (*upright);
  } catch (const InvalidInput& e) {
    out.gravity = ga.getEstimate ();
    out.failed = true;
    out.error = e.what ();
    return out;
  }
  out.gravity = ga.getEstimate ();
  const double t1 = now ();
  out.gravity_ms = 1e3 * (t1 - t0);
  RoomOrientation<pcl::PointXYZRGB> ro;
  RoomLayoutParams rp;
  rp.threads = threads;
  ro.setParams (rp);
  ro.setInputCloud (upright);
  // an estimated Rtilt: yaw and floor reuse the estimate's sampled points and normals (null with a given Rtilt)
  ro.setUprightSample (ga.getUprightSample ());
  try {
    ro.compute (out.room);
    out.room_ok = true;
  } catch (const InvalidInput& e) {
    out.error = e.what ();
  }
  out.room_ms = 1e3 * (now () - t1);
  return out;
}

json
outcomeJSON (const Input& in, const AlignOutcome& o, bool used_given)
{
  const GravityEstimate& g = o.gravity;
  json j;
  j["frame"] = in.name;
  j["status"] = toString (g.status);
  j["ok"]
      = !o.failed
        && (g.status == GravityStatus::OK || g.status == GravityStatus::FLOOR || g.status == GravityStatus::MANHATTAN);
  j["fallback"] = !o.failed && g.status == GravityStatus::FALLBACK;
  j["failed"] = o.failed;
  j["rtilt_source"] = used_given ? "dataset" : "estimated";
  j["message"] = o.failed ? o.error : g.message;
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
    j["dataset_Rtilt"] = matrixJSON (in.rtilt);
    j["tilt_angle_to_dataset_deg"] = tiltAngleBetween (g.Rtilt, in.rtilt) / kDeg;
    j["rotation_angle_to_dataset_deg"] = rotationAngleBetween (g.Rtilt, in.rtilt) / kDeg;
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
  std::vector<SceneResult> res (static_cast<std::size_t> (n));
  std::atomic<int> done{0};
  std::mutex io_mutex;
  const double t0 = now ();
#ifdef _OPENMP
  if (threads > 0)
    omp_set_num_threads (threads);
#endif
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k) {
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
    const auto upright = pcl::make_shared<Cloud> ();
    const double ts = now (), tc = threadCpu ();
    const AlignOutcome o = align (cloud, upright, nullptr, true, 1);
    r.ms = 1e3 * (now () - ts);
    r.cpu_ms = 1e3 * (threadCpu () - tc);
    r.status = toString (o.gravity.status);
    r.failed = o.failed || !o.room_ok;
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
    const int d = ++done;
    if (!quiet) {
      std::lock_guard<std::mutex> lock (io_mutex);
      const double el = now () - t0;
      const double eta = el / d * (n - d);
      std::fprintf (stderr, "\rdss_align: scene %d/%d  %.0f s elapsed, ETA %.0f s   ", d, n, el, eta);
      if (d == n)
        std::fprintf (stderr, "\n");
    }
  }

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

  if (!output.empty ()) {
    createFolder (output);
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
    atomicWriteString ((fs::path (output) / "eval_synthetic.csv").string (), csv.str ());
    atomicWriteString ((fs::path (output) / "eval_synthetic.md").string (), md.str ());
    say ("wrote " + (fs::path (output) / "eval_synthetic.csv").string () + " and eval_synthetic.md");
  }
  return pass ? 0 : 3;
}
#endif

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_align: gravity alignment (Rtilt) and room orientation (yaw, floor height) of an RGB-D frame; "
               "writes the upright cloud (x right, y forward, z up) as PCD and PLY and the estimate as JSON"};
  std::string input, output, device = "cpu";
  IntrinsicsArgs ia;
  int threads = 1, eval_n = 0, eval_first = 0;
  std::uint64_t seed = 1;
  float image_scale = 1.f;
  bool use_dataset = false, no_fallback = false;
  app.add_option ("--input", input,
                  "SUN RGB-D frame folder, a 16-bit depth PNG (with --intrinsics or --fx --fy --cx --cy), or a "
                  ".pcd cloud in the camera frame (x right, y down, z forward)");
  app.add_option ("--output", output,
                  "output folder (created): <stem>_upright.pcd, <stem>_upright.ply, <stem>_align.json; with "
                  "--eval-synthetic: eval_synthetic.csv and eval_synthetic.md (optional)");
  app.add_option ("--intrinsics", ia.file, "depth PNG: intrinsics file, 3x3 K row-major (SUN RGB-D intrinsics.txt)");
  app.add_option ("--fx", ia.fx, "depth PNG: focal length x (pixels)");
  app.add_option ("--fy", ia.fy, "depth PNG: focal length y (pixels)");
  app.add_option ("--cx", ia.cx, "depth PNG: principal point x (pixels)");
  app.add_option ("--cy", ia.cy, "depth PNG: principal point y (pixels)");
  app.add_option ("--depth-format", ia.depth_format,
                  "depth PNG encoding: mm (value / 1000), tum (value / 5000), sunrgbd (3-bit rotation, mm)")
      ->check (CLI::IsMember ({"mm", "tum", "sunrgbd"}))
      ->capture_default_str ();
  app.add_option ("--color", ia.color, "depth PNG: colour image for the cloud (optional)");
  app.add_option ("--pixel-offset", ia.pixel_offset,
                  "depth PNG: added to 0-based pixel indices before back-projection (1 = SUN RGB-D toolbox)")
      ->capture_default_str ();
  app.add_option ("--max-depth", ia.max_depth, "depths beyond this (m) are ignored")->capture_default_str ();
  app.add_flag ("--use-dataset-rtilt", use_dataset,
                "rotate with the frame's own Rtilt (SUN RGB-D extrinsics) instead of the estimate; the room yaw "
                "and floor are still estimated");
  app.add_flag ("--no-fallback", no_fallback,
                "fail (exit 2) instead of writing a level-camera cloud when no gravity cue is found");
  app.add_option ("--device", device, "cpu (gravity alignment runs on the CPU only)")
      ->check (CLI::IsMember ({"cpu"}))
      ->capture_default_str ();
  app.add_option ("--threads", threads,
                  "CPU threads (normal estimation of unorganised clouds; scenes in parallel "
                  "with --eval-synthetic; 0 = all)")
      ->check (CLI::NonNegativeNumber)
      ->capture_default_str ();
#if DSS_HAVE_SYNTHETIC
  app.add_option ("--eval-synthetic", eval_n,
                  "evaluate on N synthetic scenes (SyntheticSceneGenerator) instead of aligning --input")
      ->check (CLI::PositiveNumber);
  app.add_option ("--eval-first", eval_first, "index of the first synthetic scene evaluated")
      ->check (CLI::NonNegativeNumber)
      ->capture_default_str ();
  app.add_option ("--seed", seed, "seed of the synthetic scenes")->capture_default_str ();
  app.add_option ("--image-scale", image_scale, "synthetic image scale (1 = the sensors' full resolution)")
      ->check (CLI::Range (0.1f, 1.f))
      ->capture_default_str ();
#endif
  app.add_flag ("--quiet", quiet, "no progress on stderr");
  CLI11_PARSE (app, argc, argv);
  // PCL's own console chatter (RANSAC samples "too similar or collinear" ...) is no news to the user: results and
  // failures are reported by the tool itself
  if (quiet || eval_n > 0)
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);

  try {
#if DSS_HAVE_SYNTHETIC
    if (eval_n > 0) {
      if (!input.empty ())
        throw InvalidInput ("[dss_align] --eval-synthetic takes no --input");
      return evalSynthetic (eval_n, eval_first, seed, image_scale, threads, output);
    }
#endif
    (void)seed;
    (void)image_scale;
    if (input.empty () || output.empty ())
      throw InvalidInput ("[dss_align] --input and --output are required (or --eval-synthetic N)");
    const double t0 = now ();
    say ("reading " + input);
    const Input in = loadInput (input, ia);
    if (use_dataset && !in.has_rtilt)
      throw InvalidInput ("[dss_align] --use-dataset-rtilt: " + input + " has no extrinsics (no dataset Rtilt)");
    createFolder (output);
    const auto upright = pcl::make_shared<Cloud> ();
    const AlignOutcome o = align (in.cloud, upright, use_dataset ? &in.rtilt : nullptr, !no_fallback, threads);
    const json j = outcomeJSON (in, o, use_dataset);
    const fs::path stem = fs::path (output) / in.name;
    const std::string json_path = stem.string () + "_align.json";
    atomicWriteString (json_path, j.dump (2) + "\n");
    if (o.failed) {
      std::cerr << "dss_align: " << input << ": " << o.error << " (status in " << json_path << ")" << std::endl;
      return 2;
    }
    writeCloudPCD (stem.string () + "_upright.pcd", *upright);
    writeCloudPLY (stem.string () + "_upright.ply", *upright);
    char buf[400];
    std::snprintf (buf, sizeof (buf), "%s: %s, tilt %.2f deg, room yaw %.2f deg%s, floor %.3f m%s", in.name.c_str (),
                   toString (o.gravity.status), j["tilt_deg"].get<double> (), o.room_ok ? o.room.yaw / kDeg : 0.0,
                   o.room_ok && o.room.yaw_valid ? "" : " (invalid)", o.room_ok ? o.room.floor_height : 0.f,
                   o.room_ok && o.room.floor_from_plane ? "" : " (percentile)");
    std::string line = buf;
    if (in.has_rtilt) {
      std::snprintf (buf, sizeof (buf), ", %.2f deg from the dataset's Rtilt",
                     j["tilt_angle_to_dataset_deg"].get<double> ());
      line += buf;
    }
    if (o.gravity.status == GravityStatus::FALLBACK)
      line += " [FALLBACK: " + o.gravity.message + "]";
    say (line);
    std::snprintf (buf, sizeof (buf), "wrote %s_{upright.pcd,upright.ply,align.json} in %.2f s", stem.c_str (),
                   now () - t0);
    say (buf);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "dss_align: " << e.what () << std::endl;
    return 1;
  }
}
