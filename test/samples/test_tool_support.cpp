/*
 * pcl_dss: tests of samples/common/tool_support.h (dss_tool_support): the thread count, the thread pool and the
 * common flags every tool declares through it.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tool_support.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace pcl::dss;

TEST (ToolSupport, ThreadCountIsCheckedAndZeroMeansAll)
{
  const int hw = tools::hardwareThreads ();
  EXPECT_GE (hw, 1);
  EXPECT_EQ (tools::resolveThreads (0), hw);
  EXPECT_EQ (tools::resolveThreads (1), 1);
  EXPECT_EQ (tools::resolveThreads (4 * hw), 4 * hw);
  EXPECT_THROW (tools::resolveThreads (4 * hw + 1), InvalidInput);
  EXPECT_THROW (tools::resolveThreads (-1), InvalidInput);
  try {
    tools::resolveThreads (-3);
  } catch (const InvalidInput& e) {
    EXPECT_NE (std::string (e.what ()).find ("--threads -3"), std::string::npos) << e.what ();
  }
}

TEST (ToolSupport, ParallelForRunsEveryIndexOnceOnUpToTheThreadsAsked)
{
  std::vector<std::atomic<int>> hits (100);
  std::mutex m;
  std::set<std::thread::id> ids;
  tools::parallelFor (hits.size (), 3, [&] (std::size_t i) {
    ++hits[i];
    std::lock_guard<std::mutex> lock (m);
    ids.insert (std::this_thread::get_id ());
  });
  for (const auto& h : hits)
    EXPECT_EQ (h.load (), 1);
  EXPECT_LE (ids.size (), 3u);
  EXPECT_GE (ids.size (), 1u);
  tools::parallelFor (0, 2, [] (std::size_t) { FAIL () << "no index to run"; });
  EXPECT_THROW (tools::parallelFor (5, 4 * tools::hardwareThreads () + 1, [] (std::size_t) {}), InvalidInput);
}

TEST (ToolSupport, ParallelForStopsAtTheFirstErrorAndRethrowsIt)
{
  std::atomic<int> ran{0};
  try {
    tools::parallelFor (1000, 1, [&] (std::size_t i) {
      ++ran;
      if (i == 10)
        throw std::runtime_error ("frame 10 is broken");
    });
    ADD_FAILURE () << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ (e.what (), "frame 10 is broken");
  }
  EXPECT_EQ (ran.load (), 11); // one thread: nothing after the failing index
}

TEST (ToolSupport, CommonFlagsParseTheSameWayInEveryTool)
{
  tools::CommonFlags flags;
  tools::CommonFlagHelp help;
  help.input = "in";
  help.output = "out";
  help.seed = "seed";
  help.devices = {"cpu"};
  help.device = "cpu only";
  CLI::App app;
  tools::addCommonFlags (app, flags, help);
  const char* argv[] = {"tool", "--input", "a", "--output", "b", "--threads", "0", "--seed", "9", "--quiet"};
  app.parse (10, const_cast<char**> (argv));
  EXPECT_EQ (flags.input, "a");
  EXPECT_EQ (flags.output, "b");
  EXPECT_EQ (flags.threads, 0);
  EXPECT_EQ (flags.seed, 9u);
  EXPECT_TRUE (flags.quiet);
  EXPECT_TRUE (tools::isQuiet ());
  tools::setQuiet (false);
  EXPECT_FALSE (app.get_option_no_throw ("--model")); // not offered: no help text

  CLI::App bad;
  tools::CommonFlags f2;
  tools::addCommonFlags (bad, f2, help);
  const char* cuda[] = {"tool", "--device", "cuda"};
  EXPECT_THROW (bad.parse (3, const_cast<char**> (cuda)), CLI::ValidationError); // a device that is not offered
  CLI::App bad2;
  tools::addCommonFlags (bad2, f2, help);
  const char* many[] = {"tool", "--threads", "100000"};
  EXPECT_THROW (bad2.parse (3, const_cast<char**> (many)), CLI::ValidationError);
  CLI::App bad3;
  tools::addCommonFlags (bad3, f2, help);
  const char* word[] = {"tool", "--threads", "many"};
  EXPECT_THROW (bad3.parse (3, const_cast<char**> (word)), CLI::ValidationError);
}

TEST (ToolSupport, DurationsAndNumbers)
{
  EXPECT_EQ (tools::formatDuration (42.2), "42s");
  EXPECT_EQ (tools::formatDuration (185), "3m05s");
  EXPECT_EQ (tools::formatDuration (3720), "1h02m");
  EXPECT_EQ (tools::formatDuration (-1), "--");
  EXPECT_EQ (tools::fixed (3.14159, 2), "3.14");
}

namespace {

/** the message CLI11 gives for \a value of a flag checked with \a check, "" if accepted */
std::string
checkMessage (const CLI::Validator& check, const std::string& value)
{
  std::string v = value;
  return check (v);
}

} // namespace

TEST (ToolSupport, NumericFlagChecksNameTheProblem)
{
  const CLI::Validator real = tools::finiteIn (0, 1);
  EXPECT_EQ (checkMessage (real, "0.5"), "");
  EXPECT_EQ (checkMessage (real, "0"), "");
  EXPECT_EQ (checkMessage (real, "1"), "");
  EXPECT_EQ (checkMessage (real, "nan"), "nan is not a finite number");
  EXPECT_EQ (checkMessage (real, "-inf"), "-inf is not a finite number");
  EXPECT_EQ (checkMessage (real, "1.5"), "1.5 is outside [0, 1]");
  EXPECT_EQ (checkMessage (real, "1e30"), "1e30 is outside [0, 1]");
  EXPECT_EQ (checkMessage (real, "0.5x"), "0.5x is not a number");
  EXPECT_EQ (checkMessage (real, ""), " is not a number");
  const CLI::Validator whole = tools::integerIn (0, 100);
  EXPECT_EQ (checkMessage (whole, "7"), "");
  EXPECT_EQ (checkMessage (whole, "-1"), "-1 is outside [0, 100]");
  EXPECT_EQ (checkMessage (whole, "101"), "101 is outside [0, 100]");
  EXPECT_EQ (checkMessage (whole, "2.5"), "2.5 is not an integer");
  EXPECT_EQ (checkMessage (whole, "99999999999999999999999"), "99999999999999999999999 is outside [0, 100]");
  // on a flag: CLI11 rejects before the value is converted (an unsigned never sees -1 wrap around)
  CLI::App app;
  std::uint64_t start = 0;
  float split = 0.5f;
  app.add_option ("--start", start)->check (tools::integerIn (0, 1000));
  app.add_option ("--split", split)->check (tools::finiteIn (0, 1));
  const char* neg[] = {"tool", "--start", "-1"};
  EXPECT_THROW (app.parse (3, const_cast<char**> (neg)), CLI::ValidationError);
  const char* nan[] = {"tool", "--split", "nan"};
  EXPECT_THROW (app.parse (3, const_cast<char**> (nan)), CLI::ValidationError);
  const char* ok[] = {"tool", "--start", "12", "--split", "0.25"};
  app.parse (5, const_cast<char**> (ok));
  EXPECT_EQ (start, 12u);
  EXPECT_FLOAT_EQ (split, 0.25f);
}

TEST (ToolSupport, AStagedOutputFolderReplacesOnlyAnEarlierOutputAndOnlyWhenCommitted)
{
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path () / ("dss_outfolder_" + std::to_string (::getpid ()));
  fs::remove_all (root);
  const fs::path out = root / "out";
  {
    tools::OutputFolder f (out.string ()); // a new folder: made only on commit
    EXPECT_FALSE (fs::exists (out));
    atomicWriteString ((fs::path (f.path ()) / "a.txt").string (), "first\n");
    f.commit ();
    EXPECT_EQ (f.path (), out.string ());
  }
  EXPECT_EQ (readFileToString ((out / "a.txt").string ()), "first\n");
  EXPECT_TRUE (fs::is_regular_file (out / tools::OutputFolder::kMarker));
  {
    tools::OutputFolder f (out.string ()); // a failed rerun: no commit, the earlier output stays whole
    atomicWriteString ((fs::path (f.path ()) / "b.txt").string (), "second\n");
  }
  EXPECT_TRUE (fs::exists (out / "a.txt"));
  EXPECT_FALSE (fs::exists (out / "b.txt"));
  {
    tools::OutputFolder f (out.string ()); // a finished rerun: the new output replaces the old, nothing mixed
    atomicWriteString ((fs::path (f.path ()) / "b.txt").string (), "second\n");
    f.commit ();
  }
  EXPECT_FALSE (fs::exists (out / "a.txt"));
  EXPECT_TRUE (fs::exists (out / "b.txt"));
  for (const auto& e : fs::directory_iterator (root)) // no temporary folder left
    EXPECT_EQ (e.path (), out);
  // a folder that is not a tool's output, or a file, is refused before any work
  const fs::path mine = root / "mine";
  fs::create_directories (mine);
  atomicWriteString ((mine / "notes.txt").string (), "keep\n");
  try {
    tools::OutputFolder f (mine.string ());
    ADD_FAILURE () << "a foreign folder was accepted";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find ("is not empty and is no earlier output"), std::string::npos) << e.what ();
  }
  EXPECT_THROW (tools::OutputFolder ((mine / "notes.txt").string ()), IOError);
  EXPECT_THROW (tools::OutputFolder ((mine / "notes.txt" / "sub").string ()), IOError);
  EXPECT_EQ (readFileToString ((mine / "notes.txt").string ()), "keep\n");
  fs::remove_all (root);
}

TEST (ToolSupport, StagedOutputFilesAreRenamedTogetherAndStaleOnesRemoved)
{
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path () / ("dss_outfiles_" + std::to_string (::getpid ()));
  fs::remove_all (root);
  const std::string a = (root / "sub" / "v.npy").string (), b = (root / "sub" / "v_tsdf.ply").string ();
  {
    tools::OutputFiles f ({a, b}); // the folder is made (before the work); the files only on commit
    EXPECT_TRUE (fs::is_directory (root / "sub"));
    atomicWriteString (f.staged (0), "vol1");
    atomicWriteString (f.staged (1), "ply1");
    EXPECT_FALSE (fs::exists (a));
    f.commit ();
  }
  EXPECT_EQ (readFileToString (a), "vol1");
  EXPECT_EQ (readFileToString (b), "ply1");
  {
    tools::OutputFiles f ({a, b}); // failed: nothing changes
    atomicWriteString (f.staged (0), "vol2");
  }
  EXPECT_EQ (readFileToString (a), "vol1");
  {
    tools::OutputFiles f ({a, b}); // this run writes no PLY: the old one goes, so the set stays one run's
    atomicWriteString (f.staged (0), "vol3");
    f.commit ();
  }
  EXPECT_EQ (readFileToString (a), "vol3");
  EXPECT_FALSE (fs::exists (b));
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator (root / "sub"))
    n += e.is_regular_file ();
  EXPECT_EQ (n, 1u);
  EXPECT_THROW (tools::OutputFiles ({(root / "sub").string ()}), IOError); // a folder of that name
  fs::remove_all (root);
}
