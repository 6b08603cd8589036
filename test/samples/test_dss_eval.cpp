/*
 * pcl_dss: dss_eval end to end: a few dss_synth frames, their ground truth written as "detections" (AP 1), a
 * method with known misses and false positives (AP as averagePrecision on the same boxes), and bad inputs (a
 * missing or malformed detections file, an unknown class in the ground truth, bad arguments).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/class_layout.h>
#include <pcl/dss/common/evaluation.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/writers.h>

#include "dss_test_utils.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {

/** Runs dss_eval (or dss_synth) with \a args; \return the exit status, \a log its stdout + stderr. */
int
runTool (const char* exe, const std::string& args, std::string* log = nullptr)
{
  const fs::path out = test::tempDir ("dss_eval_log") / "log.txt";
  const std::string cmd = std::string ("\"") + exe + "\" " + args + " > \"" + out.string () + "\" 2>&1";
  const int rc = std::system (cmd.c_str ());
  if (log)
    *log = readFileToString (out.string ());
  fs::remove_all (out.parent_path ());
  return WIFEXITED (rc) ? WEXITSTATUS (rc) : -1;
}

int
runEval (const std::string& args, std::string* log = nullptr)
{
  return runTool (DSS_EVAL_EXE, args, log);
}

std::string
q (const fs::path& p)
{
  return "\"" + p.string () + "\"";
}

/** Six synthetic frames and their ground truth, made once for the suite. */
class DssEval : public ::testing::Test
{
protected:
  static void
  SetUpTestSuite ()
  {
    root_ = test::tempDir ("dss_eval");
    dataset_ = root_ / "dataset";
    ASSERT_EQ (runTool (DSS_SYNTH_EXE,
                        "--output " + q (dataset_) + " --count 6 --seed 21 --image-scale 0.3 --threads 2 --quiet"),
               0);
    FrameSourceOptions fo;
    fo.load_color = false;
    fo.make_cloud = false;
    FrameSource src (dataset_.string (), fo);
    ASSERT_EQ (src.size (), 6u);
    for (std::size_t i = 0; i < src.size (); ++i) {
      const InputFrame f = src.load (i);
      names_.push_back (f.frame.name);
      OrientedBox3DVector gt;
      for (const OrientedBox3D& b : f.frame.boxes)
        if (b.label > 0)
          gt.push_back (b);
      gt_.push_back (gt);
    }
    gt_folder_ = root_ / "gt_as_detections";
    writeMethod (gt_folder_, gt_, "ground_truth");
  }

  static void
  TearDownTestSuite ()
  {
    fs::remove_all (root_);
  }

  static void
  writeMethod (const fs::path& folder, const BoxesPerImage& boxes, const std::string& kind = "detections")
  {
    fs::create_directories (folder);
    for (std::size_t i = 0; i < names_.size (); ++i)
      writeDetectionsJSON ((folder / (names_[i] + ".json")).string (), names_[i], boxes[i], kind);
  }

  static nlohmann::json
  readReport (const fs::path& out)
  {
    return nlohmann::json::parse (readFileToString ((out / "evaluation.json").string ()));
  }

  static inline fs::path root_, dataset_, gt_folder_;
  static inline std::vector<std::string> names_;
  static inline BoxesPerImage gt_;
};

bool
isPng (const fs::path& p)
{
  std::error_code ec;
  if (!fs::is_regular_file (p, ec))
    return false;
  const std::string s = readFileToString (p.string ());
  return s.size () > 100 && s.compare (0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

} // namespace

TEST_F (DssEval, GroundTruthAsDetectionsGivesAPOne)
{
  const fs::path out = root_ / "out_gt";
  std::string log;
  ASSERT_EQ (runEval ("--input " + q (dataset_) + " --method truth=" + q (gt_folder_) + " --output " + q (out)
                          + " --threads 2",
                      &log),
             0)
      << log;
  const nlohmann::json j = readReport (out);
  EXPECT_EQ (j["format"], "pcl_dss.evaluation");
  EXPECT_EQ (j["frames"].size (), 6u);
  ASSERT_EQ (j["methods"].size (), 1u);
  int total = 0;
  for (const auto& f : gt_)
    total += static_cast<int> (f.size ());
  ASSERT_GT (total, 10);
  EXPECT_EQ (j["ground_truth"]["boxes"], total);
  const nlohmann::json& m = j["methods"][0];
  EXPECT_EQ (m["detections"], total);
  ASSERT_EQ (m["results"].size (), 2u);
  int classes = 0;
  for (const auto& r : m["results"]) {
    for (const auto& kv : r["per_class"].items ()) {
      if (kv.value ()["num_gt"].get<int> () > 0) {
        EXPECT_DOUBLE_EQ (kv.value ()["ap"].get<double> (), 1.0) << kv.key () << " at " << r["iou"];
        ++classes;
      } else
        EXPECT_TRUE (kv.value ()["ap"].is_null ()) << kv.key ();
    }
    EXPECT_DOUBLE_EQ (r["map"]["sunrgbd19"].get<double> (), 1.0);
    EXPECT_DOUBLE_EQ (r["map"]["votenet10"].get<double> (), 1.0);
  }
  EXPECT_GE (classes, 2 * 3);
  // the tables on stdout and in evaluation.txt: both layouts, both thresholds, a 100.0 mAP
  const std::string txt = readFileToString ((out / "evaluation.txt").string ());
  EXPECT_NE (log.find (txt.substr (0, 40)), std::string::npos);
  for (const char* s : {"AP at 3D IoU 0.25, 19 classes", "AP at 3D IoU 0.5, 19 classes",
                        "AP at 3D IoU 0.25, 10 classes", "AP at 3D IoU 0.5, 10 classes", "night_stand"})
    EXPECT_NE (txt.find (s), std::string::npos) << s;
  EXPECT_NE (txt.find ("100.0\n"), std::string::npos);
  for (const char* p : {"pr/iou25/chair.png", "pr/iou50/toilet.png", "pr/iou25_all.png", "pr/iou50_all.png"})
    EXPECT_TRUE (isPng (out / p)) << p;
  // a second run replaces the earlier output folder
  ASSERT_EQ (
      runEval ("--input " + q (dataset_) + " --method truth=" + q (gt_folder_) + " --output " + q (out) + " --quiet"),
      0);
  // --split test: only the frames of test.txt
  const fs::path out_test = root_ / "out_test";
  ASSERT_EQ (runEval ("--input " + q (dataset_) + " --split test --method truth=" + q (gt_folder_) + " --output "
                      + q (out_test) + " --quiet"),
             0);
  std::size_t listed = 0;
  for (const std::string& l : {readFileToString ((dataset_ / "test.txt").string ())})
    for (char c : l)
      listed += c == '\n';
  EXPECT_EQ (readReport (out_test)["frames"].size (), listed);
}

TEST_F (DssEval, SecondMethodMatchesAveragePrecision)
{
  // every second ground-truth box found (shifted a little), one false positive per frame with a top score
  BoxesPerImage dets (gt_.size ());
  for (std::size_t i = 0; i < gt_.size (); ++i) {
    for (std::size_t k = 0; k < gt_[i].size (); ++k) {
      OrientedBox3D b = gt_[i][k];
      if (k % 2)
        continue;
      b.centroid.x () += 0.05f * static_cast<float> (k % 5);
      b.score = 0.5f + 0.01f * static_cast<float> ((k * 7 + i) % 40);
      dets[i].push_back (b);
    }
    if (!gt_[i].empty ()) {
      OrientedBox3D fp = gt_[i][0];
      fp.centroid.y () += 3.f;
      fp.score = 0.99f;
      dets[i].push_back (fp);
    }
  }
  const fs::path folder = root_ / "half";
  writeMethod (folder, dets);
  const fs::path out = root_ / "out_two";
  std::string log;
  ASSERT_EQ (runEval ("--input " + q (dataset_) + " --method truth=" + q (gt_folder_) + " --method half=" + q (folder)
                          + " --output " + q (out) + " --quiet",
                      &log),
             0)
      << log;
  const nlohmann::json j = readReport (out);
  ASSERT_EQ (j["methods"].size (), 2u);
  EXPECT_EQ (j["methods"][1]["name"], "half");
  // the frames in the report's order; the detections as written (the JSON round trip is exact)
  BoxesPerImage gt_in_order, det_in_order;
  for (const auto& name : j["frames"]) {
    const std::size_t i = static_cast<std::size_t> (std::find (names_.begin (), names_.end (), name.get<std::string> ())
                                                    - names_.begin ());
    ASSERT_LT (i, names_.size ());
    gt_in_order.push_back (gt_[i]);
    det_in_order.push_back (readDetectionsJSON ((folder / (names_[i] + ".json")).string ()).boxes);
  }
  int imperfect = 0; // classes where the misses and false positives cost AP
  for (std::size_t t = 0; t < 2; ++t) {
    const nlohmann::json& r = j["methods"][1]["results"][t];
    const float iou = r["iou"].get<float> ();
    std::vector<float> per_label (kNumClasses + 1, std::nanf (""));
    for (int l = 1; l <= kNumClasses; ++l) {
      const APResult e = averagePrecision (det_in_order, gt_in_order, l, iou);
      per_label[l] = e.ap;
      const nlohmann::json& c = r["per_class"][className (l)];
      EXPECT_EQ (c["num_gt"].get<int> (), e.num_gt) << className (l);
      EXPECT_EQ (c["num_det"].get<int> (), e.num_det) << className (l);
      if (e.num_gt > 0) {
        EXPECT_NEAR (c["ap"].get<double> (), e.ap, 1e-6) << className (l) << " at " << iou;
        imperfect += e.ap < 0.999f ? 1 : 0;
      } else
        EXPECT_TRUE (c["ap"].is_null ());
    }
    EXPECT_NEAR (r["map"]["votenet10"].get<double> (), layoutMean (votenet10Layout (), per_label), 1e-6);
    EXPECT_NEAR (r["map"]["sunrgbd19"].get<double> (), layoutMean (sunrgbd19Layout (), per_label), 1e-6);
  }
  EXPECT_GE (imperfect, 4);
  const std::string txt = readFileToString ((out / "evaluation.txt").string ());
  EXPECT_NE (txt.find ("\ntruth "), std::string::npos);
  EXPECT_NE (txt.find ("\nhalf "), std::string::npos);
}

TEST_F (DssEval, MissingDetectionsFile)
{
  const fs::path folder = root_ / "missing_one";
  fs::copy (gt_folder_, folder);
  // the frame with the most ground truth loses its file
  std::size_t worst = 0;
  for (std::size_t i = 0; i < gt_.size (); ++i)
    if (gt_[i].size () > gt_[worst].size ())
      worst = i;
  fs::remove (folder / (names_[worst] + ".json"));
  const fs::path out = root_ / "out_missing";
  std::string log;
  EXPECT_NE (runEval ("--input " + q (dataset_) + " --method m=" + q (folder) + " --output " + q (out), &log), 0);
  EXPECT_NE (log.find (names_[worst] + ".json: no such file: method m has no detections for frame"), std::string::npos)
      << log;
  EXPECT_FALSE (fs::exists (out));
  // --missing-as-empty: that frame's ground truth is missed, the rest found
  ASSERT_EQ (
      runEval ("--input " + q (dataset_) + " --method m=" + q (folder) + " --output " + q (out) + " --missing-as-empty",
               &log),
      0)
      << log;
  EXPECT_NE (log.find ("warning: method m: 1 frame(s) without a detections file"), std::string::npos) << log;
  const nlohmann::json j = readReport (out);
  EXPECT_EQ (j["methods"][0]["frames_without_file"], nlohmann::json::array ({names_[worst]}));
  int total = 0;
  for (const auto& f : gt_)
    total += static_cast<int> (f.size ());
  EXPECT_EQ (j["methods"][0]["detections"], total - static_cast<int> (gt_[worst].size ()));
  EXPECT_LT (j["methods"][0]["results"][0]["map"]["sunrgbd19"].get<double> (), 1.0);
}

TEST_F (DssEval, MalformedDetectionsFile)
{
  const fs::path folder = root_ / "malformed";
  fs::copy (gt_folder_, folder);
  const fs::path bad = folder / (names_[2] + ".json");
  atomicWriteString (bad.string (), "{\"boxes\": [{\"centroid\": [1, 2], \"half_size\": [1, 1, 1]}]}");
  const fs::path out = root_ / "out_malformed";
  std::string log;
  EXPECT_NE (runEval ("--input " + q (dataset_) + " --method m=" + q (folder) + " --output " + q (out), &log), 0);
  EXPECT_NE (log.find (bad.filename ().string () + ": "), std::string::npos) << log;
  EXPECT_NE (log.find ("centroid"), std::string::npos) << log;
  EXPECT_FALSE (fs::exists (out));
  // a file whose "frame" names another frame
  atomicWriteString (bad.string (), formatDetectionsJSON (names_[3], gt_[2]));
  EXPECT_NE (runEval ("--input " + q (dataset_) + " --method m=" + q (folder) + " --output " + q (out), &log), 0);
  EXPECT_NE (log.find ("field 'frame' is '" + names_[3] + "'"), std::string::npos) << log;
  EXPECT_FALSE (fs::exists (out));
}

TEST_F (DssEval, UnknownClassInGroundTruthCountsAsOther)
{
  const fs::path copy = root_ / "dataset_other";
  fs::copy (dataset_, copy, fs::copy_options::recursive);
  std::size_t frame = 0;
  while (gt_[frame].empty ())
    ++frame;
  const fs::path index = copy / names_[frame] / "annotation3Dfinal" / "index.json";
  nlohmann::json a = nlohmann::json::parse (readFileToString (index.string ()));
  std::string renamed;
  for (auto& o : a["objects"])
    if (o.is_object () && o.contains ("name") && classLabel (o["name"].get<std::string> ()) > 0) {
      renamed = o["name"].get<std::string> ();
      o["name"] = "spaceship";
      break;
    }
  ASSERT_FALSE (renamed.empty ());
  atomicWriteString (index.string (), a.dump (1));
  const fs::path out = root_ / "out_other";
  std::string log;
  ASSERT_EQ (runEval ("--input " + q (copy) + " --method truth=" + q (gt_folder_) + " --output " + q (out), &log), 0)
      << log;
  EXPECT_NE (log.find ("warning: ground truth: 1 box(es) of classes outside the 19 count as 'other' and are not "
                       "evaluated (spaceship 1)"),
             std::string::npos)
      << log;
  const nlohmann::json j = readReport (out);
  EXPECT_EQ (j["ground_truth"]["other_boxes"], 1);
  EXPECT_EQ (j["ground_truth"]["other_names"]["spaceship"], 1);
  int total = 0;
  for (const auto& f : gt_)
    total += static_cast<int> (f.size ());
  EXPECT_EQ (j["ground_truth"]["boxes"], total - 1);
  // the "truth" method still reports that box under its old class: one false positive there
  int old_gt = 0;
  for (const auto& f : gt_)
    for (const auto& b : f)
      old_gt += className (b.label) == renamed;
  const nlohmann::json& c = j["methods"][0]["results"][0]["per_class"][renamed];
  EXPECT_EQ (c["num_gt"].get<int> (), old_gt - 1);
  EXPECT_EQ (c["num_det"].get<int> (), old_gt);
}

TEST_F (DssEval, BadArguments)
{
  const fs::path out = root_ / "never";
  std::string log;
  const std::string in = "--input " + q (dataset_) + " --output " + q (out);
  EXPECT_NE (runEval (in + " --method nofolder", &log), 0);
  EXPECT_NE (log.find ("--method nofolder: expected NAME=FOLDER"), std::string::npos) << log;
  EXPECT_NE (runEval (in + " --method a=" + q (gt_folder_) + " --method a=" + q (gt_folder_), &log), 0);
  EXPECT_NE (log.find ("the name 'a' is given twice"), std::string::npos) << log;
  EXPECT_NE (runEval (in + " --method a=" + q (root_ / "no_such_folder"), &log), 0);
  EXPECT_NE (log.find ("no_such_folder: not a folder (--method a="), std::string::npos) << log;
  EXPECT_NE (runEval (in, &log), 0);
  EXPECT_NE (log.find ("--method is required"), std::string::npos) << log;
  EXPECT_NE (runEval (in + " --method a=" + q (gt_folder_) + " --split val", &log), 0);
  EXPECT_NE (runEval (in + " --method a=" + q (gt_folder_) + " --threads -3", &log), 0);
  EXPECT_NE (log.find ("--threads"), std::string::npos) << log;
  EXPECT_NE (
      runEval ("--input " + q (root_ / "nothing_here") + " --output " + q (out) + " --method a=" + q (gt_folder_),
               &log),
      0);
  EXPECT_NE (log.find ("nothing_here"), std::string::npos) << log;
  EXPECT_FALSE (fs::exists (out));
  // an --output that holds something else is left alone
  const fs::path busy = root_ / "busy";
  fs::create_directories (busy);
  atomicWriteString ((busy / "notes.txt").string (), "mine");
  EXPECT_NE (runEval ("--input " + q (dataset_) + " --method a=" + q (gt_folder_) + " --output " + q (busy), &log), 0);
  EXPECT_NE (log.find ("is not a dss_eval output folder"), std::string::npos) << log;
  EXPECT_EQ (readFileToString ((busy / "notes.txt").string ()), "mine");
  // --help names every flag
  ASSERT_EQ (runEval ("--help", &log), 0);
  for (const char* f : {"--input", "--output", "--method", "--split", "--missing-as-empty", "--threads", "--quiet"})
    EXPECT_NE (log.find (f), std::string::npos) << f;
  EXPECT_EQ (log.find ("--device"), std::string::npos);
}
