/*
 * pcl_dss: dss_synth -- synthetic indoor RGB-D frames with amodal 3D ground truth in the SUN RGB-D layout, and the
 * statistics of generated (or real) frame folders. See docs/synthetic.md.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * dss_synth --output DIR --count N [--seed S] [--start K] [--threads T] [--sensor mixed|kv1|kv2|xtion|realsense]
 *           [--class-mix balanced|natural] [--split SHARE] [--stats] [--real DIR] [--preview N] [--montage PNG]
 *           [--quiet]
 * dss_synth --stats --input DIR [--real DIR]            statistics of a folder of frames
 * dss_synth --stats --count N [--seed S] [--real DIR]   statistics of N scenes generated in memory
 */
#include "tool_support.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/synthetic_dataset_codec.h>
#include <pcl/dss/io/writers.h>
#include <pcl/dss/synthetic/dataset.h>
#include <pcl/dss/synthetic/dataset_stats.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <tuple>

namespace fs = std::filesystem;
using namespace pcl::dss;
using namespace pcl::dss::dataset;

namespace {

using tools::now;
using tools::Progress;
using tools::say;

/** colour with the ground-truth boxes | depth in false colour (missing black), side by side (BGR) */
cv::Mat
previewOf (const RGBDFrame& f, float max_depth)
{
  pcl::dss::RenderOptions ro;
  ro.thickness = f.camera.width >= 500 ? 2 : 1;
  ro.draw_labels = false; // renderOverlay writes "name score"; ground truth has no score: names drawn below
  cv::Mat overlay = renderOverlay (f, f.boxes, nullptr, ro);
  const double font = f.camera.width >= 500 ? 0.45 : 0.3;
  for (const OrientedBox3D& b : f.boxes) { // class name above the highest projected corner in the image
    cv::Point best (-1, -1);
    for (const Eigen::Vector3f& c : b.corners ()) {
      Eigen::Vector2f uv;
      float z;
      if (!f.camera.projectUpright (c, uv, z))
        continue;
      const cv::Point q (static_cast<int> (uv.x ()), static_cast<int> (uv.y ()));
      if (q.x < 0 || q.y < 12 || q.x >= overlay.cols - 40 || q.y >= overlay.rows)
        continue;
      if (best.x < 0 || q.y < best.y)
        best = q;
    }
    if (best.x < 0)
      continue;
    const auto col = classColor (b.label);
    cv::putText (overlay, b.name, best + cv::Point (2, -4), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar (0, 0, 0), 3,
                 cv::LINE_AA);
    cv::putText (overlay, b.name, best + cv::Point (2, -4), cv::FONT_HERSHEY_SIMPLEX, font,
                 cv::Scalar (col[2], col[1], col[0]), 1, cv::LINE_AA);
  }
  cv::Mat d8 (f.camera.height, f.camera.width, CV_8UC1);
  for (int v = 0; v < f.camera.height; ++v)
    for (int u = 0; u < f.camera.width; ++u) {
      const float z = f.depthAt (u, v);
      d8.at<std::uint8_t> (v, u)
          = z > 0.f ? static_cast<std::uint8_t> (std::lround (1.f + 254.f * std::min (z / max_depth, 1.f))) : 0;
    }
  cv::Mat depth;
  cv::applyColorMap (d8, depth, cv::COLORMAP_TURBO);
  depth.setTo (cv::Scalar (0, 0, 0), d8 == 0);
  cv::Mat out;
  cv::hconcat (overlay, depth, out);
  return out;
}

/** panels stacked in a column, each scaled to \a width pixels */
cv::Mat
montageOf (const std::vector<cv::Mat>& panels, int width)
{
  std::vector<cv::Mat> rows;
  for (const cv::Mat& p : panels) {
    if (p.empty ())
      continue;
    cv::Mat s;
    const double k = static_cast<double> (width) / p.cols;
    cv::resize (p, s, cv::Size (width, std::max (1, static_cast<int> (std::lround (p.rows * k)))), 0, 0,
                cv::INTER_AREA);
    // 5 bits per channel: the picture stays small as a PNG (sensor noise compresses badly)
    s.forEach<cv::Vec3b> ([] (cv::Vec3b& px, const int*) {
      for (int c = 0; c < 3; ++c)
        px[c] = static_cast<std::uint8_t> ((px[c] & 0xF8) | 0x04);
    });
    rows.push_back (s);
    rows.push_back (cv::Mat (4, width, CV_8UC3, cv::Scalar (255, 255, 255)));
  }
  if (rows.empty ())
    return cv::Mat ();
  rows.pop_back ();
  cv::Mat out;
  cv::vconcat (rows, out);
  return out;
}

SyntheticSceneGenerator::SensorMix
parseSensor (const std::string& s)
{
  using M = SyntheticSceneGenerator::SensorMix;
  if (s == "kv1")
    return M::KINECT_V1;
  if (s == "kv2")
    return M::KINECT_V2;
  if (s == "xtion")
    return M::XTION;
  if (s == "realsense")
    return M::REALSENSE;
  return M::MIXED;
}

/** Set by SIGINT / SIGTERM: no new scene is started, those in flight finish, the index is written. */
volatile std::sig_atomic_t stop_requested = 0;

extern "C" void
onStopSignal (int sig)
{
  stop_requested = 1;
  std::signal (sig, SIG_DFL); // a second signal ends the process at once
}

/** Remove what a killed run left in \a root: hidden temporary frame folders and files ".<name>.tmp-<pid>-<n>..." of
 * processes that no longer run (the atomic writes' leftovers; the visible frames are complete). */
void
removeStaleTemporaries (const std::string& root)
{
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator (root, ec)) {
    const std::string name = entry.path ().filename ().string ();
    const std::size_t t = name.find (".tmp-");
    if (name.empty () || name[0] != '.' || t == std::string::npos)
      continue;
    const long pid = std::strtol (name.c_str () + t + 5, nullptr, 10);
    if (pid <= 0 || pid == static_cast<long> (::getpid ()))
      continue;
    if (::kill (static_cast<pid_t> (pid), 0) == 0 || errno != ESRCH)
      continue; // a run still going (or a process we may not signal): leave it
    std::error_code ec2;
    fs::remove_all (entry.path (), ec2);
  }
}

/** The records of the frame folders \a frames. A frame that cannot be read (IOError) is skipped and listed in
 * \a skipped as "folder: reason", unless \a strict (then the error is passed on). */
std::vector<SceneRecord>
readRecords (const std::vector<std::string>& frames, const DatasetCodec& codec, bool strict,
             std::vector<std::string>& skipped)
{
  std::vector<SceneRecord> records;
  Progress bar (frames.size (), "frames");
  for (std::size_t k = 0; k < frames.size (); ++k) {
    try {
      records.push_back (readSceneRecord (frames[k], codec));
    } catch (const IOError& e) {
      if (strict)
        throw;
      skipped.push_back (e.what ());
    }
    bar.update (k + 1, k + 1 == frames.size ());
  }
  if (records.empty () && !frames.empty ())
    throw IOError (frames.front (), "no frame could be read (" + std::to_string (skipped.size ())
                                        + " skipped; the first: " + skipped.front () + ")");
  return records;
}

/** The frame folders of --input or --real, as the tools' loader finds them: one frame folder, a dataset (its
 * train.txt / test.txt) or a folder of frames. \throws IOError naming the path (missing, no frames). */
std::vector<std::string>
frameFolders (const std::string& path)
{
  FrameSourceOptions o;
  o.make_cloud = false;
  const FrameSource src (path, o);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < src.size (); ++i)
    out.push_back (src.getItemPath (i));
  return out;
}

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_synth: synthetic indoor RGB-D frames (19 SUN RGB-D classes, amodal 3D boxes, sensor noise) in "
               "the SUN RGB-D folder layout, with a train/test split; --stats reports class counts, sizes against "
               "the RPN anchors, occlusion, truncation and missing depth of generated or real frames"};
  tools::setToolName ("dss_synth");
  tools::CommonFlags flags;
  flags.threads = 0;
  tools::CommonFlagHelp help;
  help.output = "folder to write: one SUN RGB-D frame folder per scene (<output>/synth_<sensor>_<index>/), "
                "train.txt / test.txt (frame names), dataset.json";
  help.input = "with --stats: a folder of frames to analyse (generated or real SUN RGB-D)";
  help.seed = "random seed: scene k is a pure function of (seed, k)";
  help.threads = "CPU threads (0 = all); the output does not depend on it";
  help.quiet = "no progress or messages on stderr (statistics still go to stdout)";
  tools::addCommonFlags (app, flags, help);
  const std::string &output = flags.output, &input = flags.input;
  const std::uint64_t& seed = flags.seed;
  std::string sensor = "mixed", class_mix = "balanced", real, stats_json, montage;
  std::uint64_t start = 0;
  int count = 100, preview = 0, montage_width = 720;
  double split = 0.5;
  float image_scale = 1.f;
  bool stats = false, jpg = false, instances = false, ideal = false;
  app.add_option ("--count", count, "number of scenes to generate")
      ->check (tools::integerIn (1, 100000000))
      ->capture_default_str ();
  app.add_option ("--start", start, "index of the first scene (to generate a dataset in several runs)")
      ->check (tools::integerIn (0, 1000000000000LL))
      ->capture_default_str ();
  app.add_option ("--sensor", sensor,
                  "depth sensor: kv1 | kv2 | xtion | realsense, or mixed (per scene, about SUN RGB-D's shares: kv2 "
                  "35%, kv1 30%, xtion 20%, realsense 15%)")
      ->check (CLI::IsMember ({"mixed", "kv1", "kv2", "xtion", "realsense"}))
      ->capture_default_str ();
  app.add_option ("--class-mix", class_mix,
                  "room types and furnishing rules: balanced (every class 2-15% of the boxes, for training) or "
                  "natural (the rules' own mix, chairs about 30%; the scenes of the generator before balancing)")
      ->check (CLI::IsMember ({"balanced", "natural"}))
      ->capture_default_str ();
  app.add_option ("--split", split, "share of scenes in the test split (hash of seed and index)")
      ->check (tools::finiteIn (0, 1))
      ->capture_default_str ();
  app.add_flag ("--stats", stats,
                "print statistics (per-class counts, sizes vs anchors, occluded / truncated shares, missing depth) "
                "of the generated scenes, of --input, or of --count scenes generated in memory");
  app.add_option ("--real", real,
                  "with --stats: a folder of real SUN RGB-D frames whose missing depth (and boxes) "
                  "are printed for comparison");
  app.add_option ("--stats-json", stats_json, "with --stats: also write the statistics as JSON to this file");
  app.add_option ("--preview", preview,
                  "write <output>/preview/<name>.png (colour with ground-truth boxes | depth) for the first N scenes")
      ->check (tools::integerIn (0, 100000000));
  app.add_option ("--montage", montage, "write the previews of the first (up to 4) scenes stacked into one PNG");
  app.add_option ("--montage-width", montage_width, "width of the --montage picture (pixels)")
      ->check (tools::integerIn (64, 4096))
      ->capture_default_str ();
  app.add_flag ("--jpg", jpg, "colour as image/<name>.jpg (quality 95) like real SUN RGB-D frames; default PNG");
  app.add_flag ("--instances", instances, "also write instances/<name>.png (uint16 instance ids of synth_info.json)");
  app.add_option ("--image-scale", image_scale, "scale of the sensors' image size and intrinsics (for quick tests)")
      ->check (tools::finiteIn (0.1, 2))
      ->capture_default_str ();
  app.add_flag ("--ideal-depth", ideal, "no depth sensor model (exact depth, no holes)");
  bool strict = false;
  app.add_flag ("--strict", strict,
                "with --stats over folders: stop at the first frame that cannot be read (default: skip it and list "
                "it after the statistics)");
  CLI11_PARSE (app, argc, argv);

  try {
    if (!input.empty () && !output.empty ())
      throw InvalidInput ("--input is for --stats over an existing folder; it cannot be combined with --output");
    if (!input.empty () && !stats)
      throw InvalidInput ("--input needs --stats");
    if (output.empty () && !stats && montage.empty ())
      throw InvalidInput ("nothing to do: give --output DIR (generate), --stats or --montage PNG");
    if (!montage.empty () && !input.empty ())
      throw InvalidInput ("--montage pictures generated scenes; it cannot be combined with --input");
    if (preview > 0 && output.empty ())
      throw InvalidInput ("--preview writes into --output; give --output");
    if ((!real.empty () || !stats_json.empty ()) && !stats)
      throw InvalidInput ("--real and --stats-json need --stats");

    const DatasetCodec codec = sunrgbdDatasetCodec ();
    std::vector<SceneRecord> real_records;
    std::vector<std::string> skipped; // frames of --input / --real that cannot be read
    if (!real.empty ()) {
      real_records = readRecords (frameFolders (real), codec, strict, skipped);
      say ("read " + std::to_string (real_records.size ()) + " real frames from " + real);
    }

    std::vector<SceneRecord> records;
    std::string title;
    if (!input.empty ()) { // ---- statistics of a folder
      const std::vector<std::string> frames = frameFolders (input);
      say ("reading " + std::to_string (frames.size ()) + " frames from " + input);
      records = readRecords (frames, codec, strict, skipped);
      title = input;
    } else { // ---- generate
      SyntheticSceneGenerator::Params p;
      p.seed = seed;
      p.sensor = parseSensor (sensor);
      p.class_mix = class_mix == "natural" ? SyntheticSceneGenerator::ClassMix::NATURAL
                                           : SyntheticSceneGenerator::ClassMix::BALANCED;
      p.image_scale = image_scale;
      p.sensor_effects = !ideal;
      const SyntheticSceneGenerator gen (p);
      const bool write = !output.empty ();
      FrameWriteOptions wo;
      wo.color_png = !jpg;
      wo.instances = instances;
      DatasetDescription desc;
      desc.params = p;
      desc.sensor = sensor;
      desc.test_share = split;
      desc.instances = instances;
      desc.jpg = jpg;
      if (write) {
        createFolder (output);
        checkDatasetDescription (output, desc);
        removeStaleTemporaries (output);
        // the description and an index of the frames already there come first: a run killed at any moment leaves
        // its parameters behind (a resume with others is refused) and an index of every complete frame
        const auto listed = rebuildSplitFiles (output, gen, split);
        writeDatasetDescription (output, desc, listed.first, listed.second);
      }
      std::signal (SIGINT, onStopSignal);
      std::signal (SIGTERM, onStopSignal);
      const int nthreads = std::min (count, tools::resolveThreads (flags.threads));
      say (std::string (write ? "generating " : "generating in memory ") + std::to_string (count)
           + " scenes from index " + std::to_string (start) + ", seed " + std::to_string (seed) + ", sensor " + sensor
           + ", " + std::to_string (nthreads) + " threads" + (write ? " -> " + output : ""));
      records.resize (count);
      const int n_montage = montage.empty () ? 0 : std::min (count, 4);
      std::vector<cv::Mat> panels (n_montage);
      std::atomic<int> done{0};
      std::mutex bar_mutex;
      const float max_depth = 6.f;
      Progress bar (count, "scenes");
      const double t0 = now ();
      auto generateAll = [&] (std::size_t job) {
        if (stop_requested)
          return; // interrupted: no new scene
        const int k = static_cast<int> (job);
        const std::uint64_t index = start + static_cast<std::uint64_t> (k);
        SyntheticSceneInfo info;
        const RGBDFrame f = gen.generate (index, &info);
        if (write) {
          writeSyntheticFrame (f, info, (fs::path (output) / f.name).string (), codec, wo);
          if (k < preview) {
            const fs::path pdir = fs::path (output) / "preview";
            writePNG ((pdir / (f.name + ".png")).string (), previewOf (f, max_depth));
          }
        }
        if (k < n_montage)
          panels[k] = previewOf (f, max_depth);
        records[k] = recordOf (f, info);
        const int d = ++done;
        std::lock_guard<std::mutex> lock (bar_mutex);
        bar.update (static_cast<std::size_t> (d));
      };
      try {
        tools::parallelFor (static_cast<std::size_t> (count), nthreads, generateAll);
      } catch (...) {
        if (write) { // the frames written so far are complete: index them (best effort) before the error goes on
          try {
            const auto listed = rebuildSplitFiles (output, gen, split);
            writeDatasetDescription (output, desc, listed.first, listed.second);
          } catch (const std::exception&) {
          }
        }
        throw;
      }
      bar.update (done, true);
      if (stop_requested) {
        std::size_t listed_train = 0, listed_test = 0;
        if (write) {
          std::tie (listed_train, listed_test) = rebuildSplitFiles (output, gen, split);
          writeDatasetDescription (output, desc, listed_train, listed_test);
        }
        std::cerr << "dss_synth: interrupted: " << done << " of " << count << " scenes finished"
                  << (write ? "; train.txt / test.txt list all " + std::to_string (listed_train + listed_test)
                                  + " complete frames in " + output + "; the same command again finishes the rest"
                            : std::string ())
                  << std::endl;
        return 130;
      }
      const double dt = now () - t0;
      say (std::to_string (count) + " scenes in " + tools::formatDuration (dt) + " ("
           + std::to_string (dt / count).substr (0, 5) + " s per scene, " + std::to_string (nthreads) + " threads)");

      if (write) { // ---- split files (merged with those of earlier runs into the same folder) and dataset.json
        const auto counts = rebuildSplitFiles (output, gen, split); // every frame in the folder, earlier runs too
        writeDatasetDescription (output, desc, counts.first, counts.second);
        say ("split: " + std::to_string (counts.first) + " train, " + std::to_string (counts.second)
             + " test frames listed in train.txt / test.txt");
      }
      if (n_montage > 0) {
        writePNG (montage, montageOf (panels, montage_width));
        say ("montage of " + std::to_string (n_montage) + " scenes -> " + montage);
      }
      title = "synthetic (seed " + std::to_string (seed) + ", scenes " + std::to_string (start) + ".."
              + std::to_string (start + count - 1) + ")";
    }

    if (stats) {
      const DatasetStats s = computeStats (records);
      std::cout << formatStats (s, title, real_records) << std::flush;
      if (!stats_json.empty ())
        atomicWriteString (stats_json, statsJSON (s, real_records));
    }
    if (!skipped.empty ()) {
      std::cerr << "dss_synth: skipped " << skipped.size () << " frames that cannot be read:\n";
      for (const std::string& k : skipped)
        std::cerr << "  " << k << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::string msg = e.what ();
    for (char& c : msg)
      if (c == '\n')
        c = ' ';
    std::cerr << "dss_synth: error: " << msg << std::endl;
    return 1;
  }
}
