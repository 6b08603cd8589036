/*
 * pcl_dss: dss_eval -- detection AP of one or more methods against ground truth, in the paper's 19-class layout
 * and the 10-class layout of VoteNet-style papers, at 3D IoU 0.25 and 0.5. SPDX-License-Identifier: BSD-3-Clause
 *
 * dss_eval --input <dataset | SUN RGB-D frame | folder of frames> --method NAME=FOLDER [--method ...]
 *          --output <folder> [--split all|train|test] [--missing-as-empty] [--threads N] [--quiet]
 * FOLDER holds one detections JSON file per frame (FOLDER/<frame>.json, the schema of pcl_dss_io's writers.h), so
 * any tool's output joins the table as a row. Writes <output>/evaluation.txt (the tables, also printed on stdout),
 * <output>/evaluation.json, and the precision-recall curves <output>/pr/iou25/<class>.png (every method in one
 * plot), <output>/pr/iou25_all.png (the 19 classes in a grid), the same for iou50. The output folder appears
 * whole or not at all. Rules (unknown classes, missing files): docs/evaluation.md.
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/writers.h>

#include <CLI/CLI.hpp>

#include "eval_report.h"
#include "pr_plots.h"
#include "tool_support.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <set>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {

using tools::say;

/** "25" for 0.25: the threshold in the names of the picture folders. */
std::string
thresholdTag (float t)
{
  return std::to_string (static_cast<int> (std::lround (t * 100.f)));
}

/** Refuse an --output that exists and is not an earlier dss_eval output (it would be replaced as a whole). */
void
checkOutputFolder (const std::string& output)
{
  std::error_code ec;
  if (!fs::exists (output, ec))
    return;
  if (!fs::is_directory (output, ec))
    throw IOError (output, "exists and is not a folder (--output)");
  if (!fs::is_empty (output, ec) && !fs::is_regular_file (fs::path (output) / "evaluation.json", ec))
    throw IOError (output, "exists and is not a dss_eval output folder (no evaluation.json); it would be replaced "
                           "as a whole: give a new or an empty folder (--output)");
}

/** The methods of the --method arguments: names unique, folders present. */
std::vector<eval::MethodResult>
methodsOf (const std::vector<std::string>& args)
{
  std::vector<eval::MethodResult> methods;
  std::set<std::string> names;
  for (const std::string& a : args) {
    eval::MethodResult m;
    m.spec = eval::parseMethodSpec (a);
    if (!names.insert (m.spec.name).second)
      throw InvalidInput ("--method " + a + ": the name '" + m.spec.name + "' is given twice");
    std::error_code ec;
    if (!fs::is_directory (m.spec.folder, ec))
      throw IOError (m.spec.folder, "not a folder (--method " + a + ")");
    methods.push_back (std::move (m));
  }
  return methods;
}

/** The detections of frame \a name in \a m's folder; false if there is no file (the caller decides). */
bool
readMethodFrame (const eval::MethodResult& m, const std::string& name, OrientedBox3DVector& boxes)
{
  const fs::path file = fs::path (m.spec.folder) / (name + ".json");
  std::error_code ec;
  if (!fs::exists (file, ec))
    return false;
  const DetectionsFile d = readDetectionsJSON (file.string ());
  if (!d.frame.empty () && d.frame != name)
    throw IOError (file.string (),
                   "field 'frame' is '" + d.frame + "', not the name of the frame it stands for ('" + name + "')");
  boxes = d.boxes;
  return true;
}

/** Warns once per method about .json files that name no frame of the input (a folder of another dataset?). */
void
warnAboutStrayFiles (const eval::MethodResult& m, const std::set<std::string>& frames)
{
  std::size_t stray = 0;
  std::string example;
  for (const auto& e : fs::directory_iterator (m.spec.folder))
    if (e.path ().extension () == ".json" && !frames.count (e.path ().stem ().string ())) {
      if (stray++ == 0)
        example = e.path ().filename ().string ();
    }
  if (stray > 0)
    say ("warning: method " + m.spec.name + ": " + std::to_string (stray) + " file(s) in " + m.spec.folder
         + " name no frame of the input (e.g. " + example + "); they are not evaluated");
}

/** The warning for ground truth of classes outside the 19 (counted as "other", not evaluated). */
void
warnAboutOtherClasses (const eval::GroundTruthSummary& gt)
{
  if (gt.other == 0)
    return;
  std::string names;
  int shown = 0;
  for (const auto& kv : gt.other_names)
    if (shown++ < 8)
      names += (names.empty () ? "" : ", ") + kv.first + " " + std::to_string (kv.second);
  if (gt.other_names.size () > 8)
    names += ", ...";
  say ("warning: ground truth: " + std::to_string (gt.other) + " box(es) of classes outside the 19 count as "
       + "'other' and are not evaluated (" + names + ")");
}

} // namespace

int
main (int argc, char** argv)
{
  CLI::App app{"dss_eval: detection AP of one or more methods against ground truth, per class in the paper's "
               "19-class layout and the 10-class layout of VoteNet-style papers, at 3D IoU 0.25 and 0.5 (VOC / SUN "
               "RGB-D toolbox matching), as text, JSON and precision-recall curves (PNG)"};
  tools::setToolName ("dss_eval");
  tools::CommonFlags flags;
  tools::CommonFlagHelp help;
  help.input = "the ground truth: a dataset folder (train.txt / test.txt, dss_synth output), a SUN RGB-D frame "
               "folder, or a folder of frames (searched recursively)";
  help.output = "output folder (made whole or not at all; an earlier dss_eval output is replaced): "
                "evaluation.txt, evaluation.json, pr/iou25/<class>.png, pr/iou25_all.png, pr/iou50/...";
  help.threads = "CPU threads: frames read and classes evaluated in parallel (0 = all)";
  help.quiet = "no progress or warnings on stderr (the tables still go to stdout)";
  tools::addCommonFlags (app, flags, help);
  app.get_option ("--input")->required ();
  app.get_option ("--output")->required ();
  std::vector<std::string> method_args;
  std::string split = "all";
  bool missing_as_empty = false;
  app.add_option ("--method", method_args,
                  "a method's detections, NAME=FOLDER with FOLDER/<frame>.json (detections JSON, one file per frame; "
                  "docs/io.md); repeat for more rows")
      ->required ()
      ->type_name ("NAME=FOLDER");
  app.add_option ("--split", split, "with a dataset folder: the frames of train.txt, test.txt or both")
      ->check (CLI::IsMember ({"all", "train", "test"}))
      ->capture_default_str ();
  app.add_flag ("--missing-as-empty", missing_as_empty,
                "a frame without a detections file counts as a frame without detections (default: an error)");
  CLI11_PARSE (app, argc, argv);

  try {
    std::vector<eval::MethodResult> methods = methodsOf (method_args);
    checkOutputFolder (flags.output);
    FrameSourceOptions fo;
    fo.load_color = false;
    fo.make_cloud = false;
    fo.load_boxes = true;
    fo.split = split == "all" ? "" : split;
    FrameSource frames (flags.input, fo);
    if (frames.getKind () == InputKind::PCD || frames.getKind () == InputKind::DEPTH_IMAGE)
      throw IOError (flags.input, std::string ("a ") + toString (frames.getKind ())
                                      + " has no ground truth: give a dataset, a SUN RGB-D frame or a folder of them");
    const std::size_t nf = frames.size ();
    say (std::to_string (nf) + " frame(s), " + std::to_string (methods.size ()) + " method(s)");

    // ---- ground truth and detections, frame by frame
    BoxesPerImage ground_truth (nf);
    std::vector<std::string> names (nf);
    for (eval::MethodResult& m : methods)
      m.detections.assign (nf, OrientedBox3DVector ());
    std::vector<std::vector<char>> missing (methods.size (), std::vector<char> (nf, 0));
    tools::Progress progress (nf, "frames read");
    std::mutex progress_mutex;
    std::size_t done = 0;
    tools::parallelFor (nf, flags.threads, [&] (std::size_t i) {
      const InputFrame in = frames.load (i);
      if (!in.has_ground_truth)
        throw IOError (in.source, "no ground truth (annotation3Dfinal/index.json) to evaluate against");
      names[i] = in.frame.name;
      ground_truth[i] = in.frame.boxes;
      for (std::size_t k = 0; k < methods.size (); ++k)
        if (!readMethodFrame (methods[k], names[i], methods[k].detections[i])) {
          if (!missing_as_empty)
            throw IOError ((fs::path (methods[k].spec.folder) / (names[i] + ".json")).string (),
                           "no such file: method " + methods[k].spec.name + " has no detections for frame " + names[i]
                               + " (--missing-as-empty counts such frames as without detections)");
          missing[k][i] = 1;
        }
      std::lock_guard<std::mutex> lock (progress_mutex);
      progress.update (++done);
    });
    progress.update (nf, true);

    std::map<std::string, std::size_t> seen;
    for (std::size_t i = 0; i < nf; ++i)
      if (!seen.emplace (names[i], i).second)
        throw IOError (flags.input, "two frames are named " + names[i] + " (" + frames.getItemPath (seen[names[i]])
                                        + " and " + frames.getItemPath (i)
                                        + "): their detections files would be the same");
    const std::set<std::string> name_set (names.begin (), names.end ());
    const eval::GroundTruthSummary gt = eval::summarizeGroundTruth (ground_truth);
    warnAboutOtherClasses (gt);
    if (gt.total == 0)
      throw InvalidInput (flags.input + ": the ground truth of the " + std::to_string (nf)
                          + " frame(s) holds no box of the 19 classes");
    for (std::size_t k = 0; k < methods.size (); ++k) {
      eval::MethodResult& m = methods[k];
      for (std::size_t i = 0; i < nf; ++i) {
        if (missing[k][i])
          m.missing.push_back (names[i]);
        for (const OrientedBox3D& b : m.detections[i])
          ++(b.label >= 1 && b.label <= kNumClasses ? m.num_detections : m.other_detections);
      }
      if (!m.missing.empty ())
        say ("warning: method " + m.spec.name + ": " + std::to_string (m.missing.size ())
             + " frame(s) without a detections file count as frames without detections (e.g. " + m.missing[0] + ")");
      if (m.other_detections > 0)
        say ("warning: method " + m.spec.name + ": " + std::to_string (m.other_detections)
             + " detection(s) of label 0 (no class of the 19) are not evaluated");
      warnAboutStrayFiles (m, name_set);
    }

    // ---- evaluation, then every output in memory, then the folder at once
    eval::evaluateMethods (methods, ground_truth, flags.threads);
    const std::string report = eval::formatReport (flags.input, nf, gt, methods);
    const std::string json = eval::reportJson (flags.input, names, gt, methods).dump (2) + "\n";
    std::vector<std::string> row_names;
    for (const eval::MethodResult& m : methods)
      row_names.push_back (m.spec.name);
    atomicWriteFolder (flags.output, [&] (const std::string& tmp) {
      atomicWriteString ((fs::path (tmp) / "evaluation.txt").string (), report);
      atomicWriteString ((fs::path (tmp) / "evaluation.json").string (), json);
      for (std::size_t t = 0; t < eval::kIouThresholds.size (); ++t) {
        const std::string tag = "iou" + thresholdTag (eval::kIouThresholds[t]);
        const fs::path dir = fs::path (tmp) / "pr" / tag;
        createFolder (dir.string ());
        char iou[16];
        std::snprintf (iou, sizeof (iou), "%g", eval::kIouThresholds[t]);
        std::vector<const std::vector<APResult>*> per_method;
        for (const eval::MethodResult& m : methods)
          per_method.push_back (&m.ap[t]);
        for (int l = 1; l <= kNumClasses; ++l) {
          std::vector<const APResult*> curves;
          for (const auto* m : per_method)
            curves.push_back (&(*m)[static_cast<std::size_t> (l)]);
          writePNG ((dir / (className (l) + ".png")).string (),
                    eval::plotPrecisionRecall (className (l) + ", 3D IoU " + iou, row_names, curves));
        }
        writePNG ((fs::path (tmp) / "pr" / (tag + "_all.png")).string (),
                  eval::plotSummaryGrid (std::string ("precision-recall at 3D IoU ") + iou + " (" + std::to_string (nf)
                                             + " frames)",
                                         row_names, per_method));
      }
    });
    std::cout << report << std::flush;
    say ("wrote " + (fs::path (flags.output) / "evaluation.txt").string () + ", evaluation.json and pr/*.png");
  } catch (const std::exception& e) {
    std::cerr << "dss_eval: " << e.what () << std::endl;
    return 1;
  }
  return 0;
}
