/*
 * pcl_dss: dss_3dss -- 3D Selective Search proposals (the Deep Sliding Shapes baseline) and the proposal
 * evaluation. SPDX-License-Identifier: BSD-3-Clause
 *
 * dss_3dss --input <SUN RGB-D frame folder | dataset folder> --output <folder> [--evaluate]
 * dss_3dss --synthetic N --seed S --output <folder> --evaluate        (held-out synthetic scenes, in memory)
 *          [--proposals NAME=FOLDER ...] [--no-compute] [--max-proposals 2000] [--top 30] [--pictures 10]
 *          [--segments-strategy 0]
 * Writes <output>/<frame>.json (detections schema, kind "proposals"), <output>/<frame>_top.png (top proposals
 * and the ground truth on the colour image); with --evaluate: the table of the paper's proposal evaluation
 * (one row per method) to stdout and <output>/evaluation.txt, <output>/evaluation.json and the recall curve
 * <output>/recall_curve.png. Another method's proposals (e.g. the RPN's) join the table with --proposals
 * NAME=FOLDER, where FOLDER holds <frame>.json files in the same schema.
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/writers.h>
#include <pcl/dss/segmentation/selective_search_3d.h>
#ifdef DSS_HAVE_SYNTHETIC
#include <pcl/dss/synthetic/scene_generator.h>
#endif

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "tool_support.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {

using tools::now;
using tools::say;

std::string
fmt (double v, int prec = 3)
{
  std::ostringstream os;
  os << std::fixed << std::setprecision (prec) << v;
  return os.str ();
}

/** One method's row: a name and its proposals per image. */
struct Method
{
  std::string name;
  std::string folder; ///< empty: computed here
  BoxesPerImage boxes;
};

/** A frame to process: one of the input's frames, or a synthetic scene index. */
struct Job
{
  bool from_input = false;
  std::size_t item = 0;    ///< index into the input's FrameSource
  std::uint64_t scene = 0; ///< synthetic scene index
};

/** The recall-vs-IoU curves as a PNG plot (one line per method). */
cv::Mat
plotRecallCurves (const std::vector<std::string>& names, const std::vector<std::vector<float>>& curves,
                  const std::vector<float>& thresholds)
{
  const int W = 640, H = 480, L = 60, R = 20, T = 30, B = 50;
  cv::Mat img (H, W, CV_8UC3, cv::Scalar (255, 255, 255));
  auto px = [&] (float iou, float rec) {
    return cv::Point (L + static_cast<int> (iou * (W - L - R)), H - B - static_cast<int> (rec * (H - T - B)));
  };
  for (int k = 0; k <= 10; ++k) {
    const float f = k / 10.f;
    cv::line (img, px (f, 0.f), px (f, 1.f), cv::Scalar (225, 225, 225), 1);
    cv::line (img, px (0.f, f), px (1.f, f), cv::Scalar (225, 225, 225), 1);
    cv::putText (img, fmt (f, 1), px (f, 0.f) + cv::Point (-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                 cv::Scalar (0, 0, 0), 1);
    cv::putText (img, fmt (f, 1), px (0.f, f) + cv::Point (-35, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar (0, 0, 0),
                 1);
  }
  cv::rectangle (img, px (0.f, 0.f), px (1.f, 1.f), cv::Scalar (0, 0, 0), 1);
  cv::putText (img, "3D IoU threshold", cv::Point (W / 2 - 60, H - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5,
               cv::Scalar (0, 0, 0), 1);
  cv::putText (img, "recall", cv::Point (5, T - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar (0, 0, 0), 1);
  const cv::Scalar colours[] = {{200, 60, 20}, {30, 30, 220}, {40, 160, 40}, {160, 40, 160}, {20, 150, 200}};
  for (std::size_t m = 0; m < curves.size (); ++m) {
    const cv::Scalar c = colours[m % 5];
    for (std::size_t k = 1; k < thresholds.size (); ++k)
      if (std::isfinite (curves[m][k - 1]) && std::isfinite (curves[m][k]))
        cv::line (img, px (thresholds[k - 1], curves[m][k - 1]), px (thresholds[k], curves[m][k]), c, 2, cv::LINE_AA);
    cv::line (img, cv::Point (W - 190, T + 10 + 20 * static_cast<int> (m)),
              cv::Point (W - 160, T + 10 + 20 * static_cast<int> (m)), c, 2);
    cv::putText (img, names[m], cv::Point (W - 150, T + 15 + 20 * static_cast<int> (m)), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                 cv::Scalar (0, 0, 0), 1);
  }
  return img;
}

/** SelectiveSearchParams from a JSON object of field names (the --model file); unknown keys are errors. */
SelectiveSearchParams
loadParams (const std::string& path)
{
  SelectiveSearchParams p;
  if (path.empty ())
    return p;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse (readFileToString (path));
  } catch (const nlohmann::json::exception& e) {
    throw IOError (path, std::string ("malformed JSON: ") + e.what ());
  }
  if (!j.is_object ())
    throw IOError (path, "expected a JSON object of SelectiveSearchParams fields");
  for (auto it = j.begin (); it != j.end (); ++it) {
    const std::string& k = it.key ();
    try {
#define DSS_PARAM(name)                                                                                                \
  if (k == #name) {                                                                                                    \
    p.name = it.value ().get<decltype (p.name)> ();                                                                    \
    continue;                                                                                                          \
  }
      DSS_PARAM (hole_fill_radius)
      DSS_PARAM (normal_covariance)
      DSS_PARAM (normal_smoothing)
      DSS_PARAM (normal_max_depth_change)
      DSS_PARAM (plane_min_pixels)
      DSS_PARAM (plane_angular_deg)
      DSS_PARAM (plane_distance)
      DSS_PARAM (plane_max_curvature)
      DSS_PARAM (plane_grow_pixels)
      DSS_PARAM (plane_grow_distance)
      DSS_PARAM (graph_sigma)
      DSS_PARAM (graph_min_pixels)
      DSS_PARAM (graph_depth_scale)
      DSS_PARAM (cluster_distance)
      DSS_PARAM (cluster_depth_dependent)
      DSS_PARAM (min_segment_pixels)
      DSS_PARAM (adjacency_radius)
      DSS_PARAM (color_bins)
      DSS_PARAM (min_box_size)
      DSS_PARAM (duplicate_iou)
      DSS_PARAM (max_proposals)
      DSS_PARAM (min_valid_points)
      if (k == "strategies") {
        // [{"color_space": "rgb" | "hsv" | "lab", "graph_k": 300, "split_fraction": 0.1,
        //   "cluster_split_fraction": 1}, ...]; missing fields
        // keep SegmentationStrategy's defaults
        if (!it.value ().is_array ())
          throw IOError (path, "\"strategies\": expected an array of {color_space, graph_k, split_fraction}");
        p.strategies.clear ();
        for (const nlohmann::json& e : it.value ()) {
          if (!e.is_object ())
            throw IOError (path, "\"strategies\": expected objects {color_space, graph_k, split_fraction}");
          SegmentationStrategy st;
          for (auto f = e.begin (); f != e.end (); ++f) {
            if (f.key () == "color_space")
              st.color_space = colorSpaceFromName (f.value ().get<std::string> ());
            else if (f.key () == "graph_k")
              st.graph_k = f.value ().get<float> ();
            else if (f.key () == "split_fraction")
              st.split_fraction = f.value ().get<float> ();
            else if (f.key () == "cluster_split_fraction")
              st.cluster_split_fraction = f.value ().get<float> ();
            else
              throw IOError (path, "\"strategies\": unknown field \"" + f.key ()
                                       + "\" (expected color_space, graph_k, split_fraction, cluster_split_fraction)");
          }
          p.strategies.push_back (st);
        }
        continue;
      }
      if (k == "weightings") {
        // [[color, size, volume, fill], ...]
        p.weightings.clear ();
        for (const nlohmann::json& e : it.value ()) {
          const auto v = e.get<std::vector<float>> ();
          if (v.size () != 4)
            throw IOError (path, "\"weightings\": expected arrays of 4 weights [color, size, volume, fill]");
          p.weightings.push_back ({v[0], v[1], v[2], v[3]});
        }
        continue;
      }
      if (k == "graph_k" || k == "large_plane_fraction")
        throw IOError (path, "\"" + k
                                 + "\" is now per initial segmentation: \"strategies\": [{\"color_space\": "
                                   "\"rgb\", \"graph_k\": 300, \"split_fraction\": 0.1}, ...]");
#undef DSS_PARAM
    } catch (const nlohmann::json::exception& e) {
      throw IOError (path, "\"" + k + "\": " + e.what ());
    } catch (const InvalidInput& e) {
      throw IOError (path, "\"" + k + "\": " + e.what ());
    }
    throw IOError (path, "unknown parameter \"" + k + "\"");
  }
  try {
    validateSelectiveSearchParams (p, "dss_3dss --model");
  } catch (const InvalidInput& e) {
    throw IOError (path, e.what ());
  }
  return p;
}

/** The initial segmentation as a picture: a random colour per segment, black where there is none. */
cv::Mat
segmentsPicture (const LabelImage& seg)
{
  cv::Mat img (seg.height, seg.width, CV_8UC3, cv::Scalar (0, 0, 0));
  for (int v = 0; v < seg.height; ++v)
    for (int u = 0; u < seg.width; ++u) {
      const int l = seg.at (u, v);
      if (l < 0)
        continue;
      const unsigned hsh = static_cast<unsigned> (l) * 2654435761u;
      img.at<cv::Vec3b> (v, u) = cv::Vec3b (64 + (hsh & 191), 64 + ((hsh >> 8) & 191), 64 + ((hsh >> 16) & 191));
    }
  return img;
}

/** The paper's proposal table: per-class recall, then recall, ABO and #box per method. */
std::string
proposalTable (const std::vector<std::string>& names, const std::vector<ProposalStats>& stats)
{
  std::vector<std::vector<float>> rows;
  for (const ProposalStats& s : stats)
    rows.emplace_back (s.class_recall.begin () + 1, s.class_recall.end ());
  for (std::size_t r = 0; r < rows.size (); ++r)
    rows[r].push_back (stats[r].recall);
  std::istringstream table (formatClassTable (names, rows, "recall"));
  std::ostringstream out;
  std::string line;
  for (int r = -1; std::getline (table, line); ++r) {
    out << line;
    if (r < 0)
      out << "    ABO  #box";
    else if (r < static_cast<int> (stats.size ()))
      out << "  " << fmt (stats[static_cast<std::size_t> (r)].abo) << ' ' << std::setw (5)
          << static_cast<int> (std::lround (stats[static_cast<std::size_t> (r)].mean_proposals));
    out << '\n';
  }
  return out.str ();
}

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_3dss: 3D Selective Search proposals (the Deep Sliding Shapes baseline) and the proposal "
               "evaluation (recall at IoU 0.25 / 0.5, ABO, recall-vs-IoU curve, per class)"};
  tools::setToolName ("dss_3dss");
  tools::CommonFlags flags;
  tools::CommonFlagHelp help;
  help.input = "a SUN RGB-D frame folder, a dataset folder (train.txt / test.txt), or a folder of frames "
               "(searched recursively)";
  help.output = "output folder: <frame>.json, <frame>_top.png, evaluation.*";
  help.model = "JSON file of SelectiveSearchParams fields to override (e.g. {\"graph_sigma\": 0.5, \"strategies\": "
               "[{\"color_space\": \"hsv\", \"graph_k\": 300, \"split_fraction\": 0.02}]}); default: built-in";
  help.device = "cpu (3D Selective Search runs on the CPU only)";
  help.threads = "CPU threads: frames processed in parallel (0 = all)";
  help.seed = "seed of the synthetic scenes and of the proposal ranking";
  help.quiet = "no progress messages";
  tools::addCommonFlags (app, flags, help);
  app.get_option ("--output")->required ();
  int synthetic = 0;
  float synthetic_scale = 1.f;
  int max_proposals = 2000;
  int top = 30;
  int pictures = 10;
  int segments_strategy = 0;
  bool evaluate = false, no_compute = false;
  std::string method_name = "3D-SS";
  std::vector<std::string> extra;
  float yaw = std::numeric_limits<float>::quiet_NaN ();
#ifdef DSS_HAVE_SYNTHETIC
  app.add_option ("--synthetic", synthetic,
                  "instead of --input: the first N held-out (test split) synthetic scenes, generated in memory")
      ->check (tools::integerIn (1, 1000000));
  app.add_option ("--synthetic-scale", synthetic_scale, "image scale of the synthetic scenes (1 = sensor size)")
      ->check (tools::finiteIn (0.1, 2));
#endif
  app.add_option ("--max-proposals", max_proposals, "proposals kept (and evaluated) per frame")
      ->check (tools::integerIn (1, 1000000));
  app.add_option ("--top", top, "proposals drawn in the pictures")->check (tools::integerIn (0, 1000000));
  app.add_option ("--pictures", pictures, "pictures for the first N frames (0: none, -1: all)")
      ->check (tools::integerIn (-1, 1000000000));
  app.add_option ("--segments-strategy", segments_strategy,
                  "which strategy's initial segmentation <frame>_segments.png shows (index into the strategies)")
      ->check (tools::integerIn (0, 1000));
  app.add_option ("--room-yaw", yaw, "room yaw in radians (default: estimated per frame)")
      ->check (tools::finiteIn (-2 * M_PI, 2 * M_PI));
  bool strict = false;
  app.add_flag ("--strict", strict,
                "stop at the first frame that cannot be read (default: skip it, go on, and list it in the summary "
                "and <output>/skipped.txt)");
  app.add_flag ("--evaluate", evaluate, "evaluate the proposals against the frames' ground truth");
  app.add_option ("--name", method_name, "name of this run's row in the table");
  app.add_option ("--proposals", extra,
                  "another method's proposals, NAME=FOLDER with FOLDER/<frame>.json (detections schema); adds a row");
  app.add_flag ("--no-compute", no_compute, "do not run 3D Selective Search: evaluate the --proposals folders only");
  CLI11_PARSE (app, argc, argv);
  (void)synthetic_scale;
  const std::string &input = flags.input, &output = flags.output, &model = flags.model;
  const std::uint64_t seed = flags.seed;

  try {
    if (input.empty () == (synthetic == 0))
      throw InvalidInput ("give exactly one of --input and --synthetic");
    if (no_compute && extra.empty ())
      throw InvalidInput ("--no-compute needs at least one --proposals NAME=FOLDER");
    SelectiveSearchParams base_params = loadParams (model);
    if (app.count ("--max-proposals") || model.empty ())
      base_params.max_proposals = max_proposals;
    else
      max_proposals = base_params.max_proposals;
    base_params.seed = seed;
    if (segments_strategy >= static_cast<int> (base_params.strategies.size ()))
      throw InvalidInput ("--segments-strategy " + std::to_string (segments_strategy) + ": there are only "
                          + std::to_string (base_params.strategies.size ()) + " strategies");

    // ---- frames
    std::vector<Job> sources;
#ifdef DSS_HAVE_SYNTHETIC
    SyntheticSceneGenerator::Params gp;
    gp.seed = seed;
    gp.image_scale = synthetic_scale;
    const SyntheticSceneGenerator gen (gp);
    for (std::uint64_t k = 0; static_cast<int> (sources.size ()) < synthetic; ++k)
      if (gen.isTestScene (k))
        sources.push_back ({false, 0, k});
#endif
    std::unique_ptr<FrameSource> frames;
    if (!input.empty ()) {
      if (!fs::is_directory (input))
        throw IOError (input, "not a folder (a SUN RGB-D frame, a dataset or a folder of frames)");
      FrameSourceOptions fo;
      fo.cloud_frame = PointFrame::UPRIGHT;
      fo.make_cloud = !no_compute;
      frames = std::make_unique<FrameSource> (input, fo);
      for (std::size_t i = 0; i < frames->size (); ++i)
        sources.push_back ({true, i, 0});
    }
    std::size_t nf = sources.size ();
    say (std::to_string (nf) + " frame(s)");

    std::vector<Method> methods;
    if (!no_compute)
      methods.push_back ({method_name, std::string (), BoxesPerImage (nf)});
    for (const std::string& e : extra) {
      const auto eq = e.find ('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == e.size ())
        throw InvalidInput ("--proposals " + e + ": expected NAME=FOLDER");
      methods.push_back ({e.substr (0, eq), e.substr (eq + 1), BoxesPerImage (nf)});
      if (!fs::is_directory (methods.back ().folder))
        throw IOError (methods.back ().folder, "not a folder (--proposals " + e + ")");
    }
    // once the inputs are known to be there; written to a temporary folder, renamed into place at the end
    tools::OutputFolder staged (output);
    const fs::path out (staged.path ());
    BoxesPerImage ground_truth (nf);
    std::vector<std::string> names (nf), skipped (nf);

    // ---- run
    std::atomic<std::size_t> done{0};
    std::mutex err_mutex;
    double seg_s = 0.0, group_s = 0.0;
    const double t0 = now ();
    tools::parallelFor (nf, flags.threads, [&] (std::size_t i) {
      const double tf = now ();
      InputFrame in;
      if (sources[i].from_input) {
        try { // a frame that cannot be read is skipped and reported (--strict: the run stops)
          in = frames->load (sources[i].item);
          if (in.frame.depth.empty ())
            throw IOError (in.source, "not an RGB-D frame (3D Selective Search needs depth, colour and camera)");
        } catch (const IOError& e) {
          if (strict)
            throw;
          skipped[i] = e.what ();
          say ("skipped " + frames->getItemPath (sources[i].item) + ": " + e.what ());
          ++done;
          return;
        }
      }
#ifdef DSS_HAVE_SYNTHETIC
      else {
        in.frame = gen.generate (sources[i].scene);
        if (!no_compute)
          in.cloud = frameToCloud (in.frame, PointFrame::UPRIGHT);
      }
#endif
      const RGBDFrame& frame = in.frame;
      names[i] = frame.name;
      ground_truth[i] = frame.boxes;
      std::size_t np = 0;
      std::string detail;
      if (!no_compute) {
        const auto& cloud = in.cloud;
        SelectiveSearch3D<pcl::PointXYZRGB> ss;
        ss.setParams (base_params);
        if (std::isfinite (yaw))
          ss.setRoomYaw (yaw);
        ss.setInputCloud (cloud);
        ss.compute (methods[0].boxes[i]);
        np = methods[0].boxes[i].size ();
        writeDetectionsJSON ((out / (frame.name + ".json")).string (), frame.name, methods[0].boxes[i], "proposals");
        if (pictures < 0 || static_cast<int> (i) < pictures) {
          const OrientedBox3DVector shown (methods[0].boxes[i].begin (),
                                           methods[0].boxes[i].begin ()
                                               + std::min<std::size_t> (np, static_cast<std::size_t> (top)));
          RenderOptions ro;
          ro.draw_labels = false;
          writeOverlayPNG ((out / (frame.name + "_top.png")).string (), frame, shown, &frame.boxes, ro);
          writePNG ((out / (frame.name + "_segments.png")).string (),
                    segmentsPicture (ss.getResult ().strategy_segments[static_cast<std::size_t> (segments_strategy)]));
        }
        const SelectiveSearchResult& r = ss.getResult ();
        detail = " (" + std::to_string (r.num_valid_points) + " points, " + std::to_string (r.num_normals)
                 + " normals, " + std::to_string (r.num_planes) + " planes, " + std::to_string (r.num_large_planes)
                 + " large, " + std::to_string (r.segments.num_labels) + " segments, "
                 + std::to_string (r.hierarchies.size ()) + " hierarchies, "
                 + std::to_string (r.num_boxes_before_duplicates) + " boxes before duplicate removal)";
        std::lock_guard<std::mutex> lock (err_mutex);
        seg_s += ss.getResult ().seconds_segmentation;
        group_s += ss.getResult ().seconds_grouping;
      }
      for (std::size_t m = no_compute ? 0 : 1; m < methods.size (); ++m) {
        const fs::path f = fs::path (methods[m].folder) / (frame.name + ".json");
        const DetectionsFile d = readDetectionsJSON (f.string ());
        methods[m].boxes[i] = d.boxes;
        std::stable_sort (methods[m].boxes[i].begin (), methods[m].boxes[i].end (),
                          [] (const OrientedBox3D& a, const OrientedBox3D& b) { return a.score > b.score; });
      }
      const std::size_t k = ++done;
      const double el = now () - t0;
      say ("[" + std::to_string (k) + "/" + std::to_string (nf) + "] " + frame.name + ": " + std::to_string (np)
           + " proposals" + detail + ", " + fmt (now () - tf, 2) + " s; ETA " + fmt (el / k * (nf - k), 0) + " s");
    });
    // ---- frames skipped: listed, and left out of everything below
    std::string skipped_text;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < nf; ++i) {
      if (!skipped[i].empty ()) {
        skipped_text += skipped[i] + "\n";
        continue;
      }
      if (kept != i) { // (a self-move would empty them)
        for (Method& m : methods)
          m.boxes[kept] = std::move (m.boxes[i]);
        ground_truth[kept] = std::move (ground_truth[i]);
        names[kept] = std::move (names[i]);
      }
      ++kept;
    }
    const std::size_t n_skipped = nf - kept;
    if (kept == 0)
      throw IOError (input, "no frame could be read (" + std::to_string (n_skipped)
                                + " skipped; the first: " + skipped_text.substr (0, skipped_text.find ('\n')) + ")");
    for (Method& m : methods)
      m.boxes.resize (kept);
    ground_truth.resize (kept);
    names.resize (kept);
    if (n_skipped > 0) {
      atomicWriteString ((out / "skipped.txt").string (), skipped_text);
      std::cerr << "dss_3dss: skipped " << n_skipped << " of " << nf << " frames that cannot be read (listed in "
                << (fs::path (output) / "skipped.txt").string () << "):\n"
                << skipped_text;
    }
    const std::size_t nf_all = nf;
    nf = kept;
    if (!no_compute)
      say ("3D-SS: " + fmt ((seg_s + group_s) / nf, 2) + " s per frame (segmentation " + fmt (seg_s / nf, 2)
           + " s, grouping " + fmt (group_s / nf, 2) + " s), " + fmt (now () - t0, 1) + " s in all");

    if (!evaluate) {
      staged.commit ();
      return 0;
    }
    // ---- evaluation
    std::vector<std::string> row_names;
    std::vector<ProposalStats> s25, s50;
    const std::vector<float> thresholds = [] {
      std::vector<float> t;
      for (int k = 0; k <= 20; ++k)
        t.push_back (k * 0.05f);
      return t;
    }();
    std::vector<std::vector<float>> curves;
    for (const Method& m : methods) {
      row_names.push_back (m.name);
      s25.push_back (evaluateProposals (m.boxes, ground_truth, 0.25f, max_proposals));
      s50.push_back (evaluateProposals (m.boxes, ground_truth, 0.5f, max_proposals));
      curves.push_back (recallCurve (s25.back ().best_iou, thresholds));
    }
    if (s25.front ().num_gt == 0)
      throw InvalidInput ("--evaluate: the frames have no ground truth of the 19 classes");
    std::ostringstream rep;
    rep << "Proposal recall at 3D IoU 0.25 per class (" << nf << " frames";
    if (n_skipped > 0)
      rep << " of " << nf_all << ", " << n_skipped << " skipped: skipped.txt";
    rep << ", " << s25.front ().num_gt << " ground-truth boxes, at most " << max_proposals << " proposals per frame)\n";
    rep << proposalTable (row_names, s25) << '\n';
    rep << "Proposal recall at 3D IoU 0.5 per class\n" << proposalTable (row_names, s50) << '\n';
    {
      std::vector<std::vector<float>> abo;
      for (const ProposalStats& s : s25) {
        abo.emplace_back (s.class_abo.begin () + 1, s.class_abo.end ());
        abo.back ().push_back (s.abo);
      }
      std::string t = formatClassTable (row_names, abo, "ABO");
      rep << "Average best overlap per class (x100)\n" << t << '\n';
    }
    rep << "ground truth per class:";
    for (int l = 1; l <= kNumClasses; ++l)
      if (s25.front ().class_num_gt[static_cast<std::size_t> (l)] > 0)
        rep << ' ' << className (l) << ' ' << s25.front ().class_num_gt[static_cast<std::size_t> (l)];
    rep << '\n';
    std::cout << rep.str ();
    atomicWriteString ((out / "evaluation.txt").string (), rep.str ());
    nlohmann::json j;
    j["frames"] = nf;
    j["skipped"] = n_skipped;
    j["max_proposals"] = max_proposals;
    j["thresholds"] = thresholds;
    for (std::size_t m = 0; m < methods.size (); ++m) {
      nlohmann::json r;
      r["name"] = row_names[m];
      r["num_gt"] = s25[m].num_gt;
      r["recall_25"] = s25[m].recall;
      r["recall_50"] = s50[m].recall;
      r["abo"] = s25[m].abo;
      r["mean_proposals"] = s25[m].mean_proposals;
      r["recall_curve"] = curves[m];
      nlohmann::json pc = nlohmann::json::object ();
      for (int l = 1; l <= kNumClasses; ++l)
        if (s25[m].class_num_gt[static_cast<std::size_t> (l)] > 0)
          pc[className (l)] = {{"num_gt", s25[m].class_num_gt[static_cast<std::size_t> (l)]},
                               {"recall_25", s25[m].class_recall[static_cast<std::size_t> (l)]},
                               {"recall_50", s50[m].class_recall[static_cast<std::size_t> (l)]},
                               {"abo", s25[m].class_abo[static_cast<std::size_t> (l)]}};
      r["per_class"] = pc;
      j["methods"].push_back (r);
    }
    atomicWriteString ((out / "evaluation.json").string (), j.dump (2) + "\n");
    writePNG ((out / "recall_curve.png").string (), plotRecallCurves (row_names, curves, thresholds));
    staged.commit ();
    say ("wrote " + (fs::path (output) / "evaluation.txt").string () + ", evaluation.json, recall_curve.png");
  } catch (const std::exception& e) {
    std::cerr << "dss_3dss: " << e.what () << std::endl;
    return 1;
  }
  return 0;
}
