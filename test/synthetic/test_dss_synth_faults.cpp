/*
 * pcl_dss: dss_synth under faults and bad input (issue 24): kill -9 at random moments and a resume, a resume with
 * other parameters after a kill, SIGINT, flags checked at parse time, broken frames in --stats, output errors that
 * keep their cause (read-only folder, a file-size limit).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/synthetic/dataset.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <gtest/gtest.h>

#include "dss_test_utils.h"
#include "synth_test_helpers.h"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>

extern char** environ;

namespace fs = std::filesystem;
using namespace pcl::dss;
using namespace pcl::dss::dataset;

namespace {

constexpr float kScale = 0.2f;

std::string
args (const fs::path& out, int count, std::uint64_t seed, int start = 0)
{
  return "--output '" + out.string () + "' --count " + std::to_string (count) + " --start " + std::to_string (start)
         + " --seed " + std::to_string (seed) + " --threads 2 --image-scale " + std::to_string (kScale) + " --quiet";
}

/** sh -c "<prefix> exec dss_synth <a>" with stdout + stderr into \a log; \return its pid */
pid_t
spawnSynth (const std::string& a, const fs::path& log, const std::string& prefix = "")
{
  const std::string cmd
      = prefix + " exec '" + std::string (DSS_SYNTH_EXE) + "' " + a + " > '" + log.string () + "' 2>&1";
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str (), nullptr};
  pid_t pid = -1;
  if (posix_spawn (&pid, "/bin/sh", nullptr, nullptr, const_cast<char**> (argv), environ) != 0)
    return -1;
  return pid;
}

/** wait for \a pid; \return its exit status, 128 + signal if killed */
int
waitFor (pid_t pid)
{
  int st = 0;
  if (waitpid (pid, &st, 0) != pid)
    return -1;
  return WIFEXITED (st) ? WEXITSTATUS (st) : WIFSIGNALED (st) ? 128 + WTERMSIG (st) : -1;
}

int
runSynth (const std::string& a, std::string* log = nullptr, const std::string& prefix = "")
{
  const fs::path l = pcl::dss::test::tempDir ("dss_synth_faults_log") / "log.txt";
  const int rc = waitFor (spawnSynth (a, l, prefix));
  if (log)
    *log = readFileToString (l.string ());
  fs::remove_all (l.parent_path ());
  return rc;
}

/** the visible frame folders in \a root */
std::set<std::string>
frameFoldersIn (const fs::path& root)
{
  std::set<std::string> s;
  for (const auto& e : fs::directory_iterator (root))
    if (e.is_directory () && e.path ().filename ().string ().rfind ("synth_", 0) == 0)
      s.insert (e.path ().filename ().string ());
  return s;
}

/** the names train.txt and test.txt list together */
std::set<std::string>
indexed (const fs::path& root)
{
  std::set<std::string> s;
  for (const char* f : {"train.txt", "test.txt"})
    for (const std::string& n : readSplitFile ((root / f).string ()))
      s.insert (n);
  return s;
}

using pcl::dss::test::treeOf;

SyntheticSceneGenerator
generator (std::uint64_t seed)
{
  SyntheticSceneGenerator::Params p;
  p.seed = seed;
  p.image_scale = kScale;
  return SyntheticSceneGenerator (p);
}

/** wait (up to 60 s) until \a path exists */
bool
waitForPath (const fs::path& path)
{
  for (int i = 0; i < 6000; ++i) {
    if (fs::exists (path))
      return true;
    std::this_thread::sleep_for (std::chrono::milliseconds (10));
  }
  return false;
}

} // namespace

TEST (DssSynthFaults, TheIndexCoversEveryFrameAfterARunKilledBeforeItsIndex)
{
  // the case: frames 0..k of a first run are there, its index is not; the resumed run indexes them all
  const fs::path d = pcl::dss::test::tempDir ("dss_synth_resume");
  ASSERT_EQ (runSynth (args (d, 4, 5)), 0);
  fs::remove (d / "train.txt");
  fs::remove (d / "test.txt");
  ASSERT_EQ (runSynth (args (d, 3, 5, 4)), 0);
  const SyntheticSceneGenerator gen = generator (5);
  std::set<std::string> all;
  for (std::uint64_t k = 0; k < 7; ++k)
    all.insert (gen.frameName (k));
  EXPECT_EQ (indexed (d), all);
  const std::string dj = readFileToString ((d / "dataset.json").string ());
  EXPECT_NE (dj.find ("\"frames\": 7"), std::string::npos) << dj;
  fs::remove_all (d);
}

TEST (DssSynthFaults, KillNineAtRandomMomentsThenResumeGivesTheUninterruptedDataset)
{
  const int n = 24;
  const fs::path clean = pcl::dss::test::tempDir ("dss_synth_clean");
  ASSERT_EQ (runSynth (args (clean, n, 3)), 0);
  const auto want = treeOf (clean);
  std::mt19937 rng (24);
  for (int round = 0; round < 3; ++round) {
    const fs::path d = pcl::dss::test::tempDir ("dss_synth_kill");
    const fs::path log = d.parent_path () / (d.filename ().string () + ".log");
    const pid_t pid = spawnSynth (args (d, n, 3), log);
    ASSERT_GT (pid, 0);
    ASSERT_TRUE (waitForPath (d / "dataset.json"));
    std::this_thread::sleep_for (std::chrono::milliseconds (std::uniform_int_distribution<int> (0, 600) (rng)));
    kill (pid, SIGKILL);
    waitFor (pid);
    // what a kill leaves: complete frame folders only (the half-written ones are hidden temporaries)
    for (const std::string& f : frameFoldersIn (d)) {
      EXPECT_TRUE (fs::is_regular_file (d / f / "synth_info.json")) << f;
      EXPECT_TRUE (fs::is_regular_file (d / f / "annotation3Dfinal" / "index.json")) << f;
    }
    // the same command again: the dataset of the uninterrupted run, byte for byte, no leftovers
    ASSERT_EQ (runSynth (args (d, n, 3)), 0);
    EXPECT_TRUE (treeOf (d) == want) << "round " << round;
    for (const auto& e : fs::directory_iterator (d))
      EXPECT_NE (e.path ().filename ().string ()[0], '.') << e.path ();
    fs::remove_all (d);
    fs::remove (log);
  }
  fs::remove_all (clean);
}

TEST (DssSynthFaults, AResumeWithOtherParametersAfterAKillIsRefused)
{
  const fs::path d = pcl::dss::test::tempDir ("dss_synth_kill_seed");
  const fs::path log = d.parent_path () / (d.filename ().string () + ".log");
  const pid_t pid = spawnSynth (args (d, 400, 3), log);
  ASSERT_GT (pid, 0);
  ASSERT_TRUE (waitForPath (d / "dataset.json"));
  kill (pid, SIGKILL);
  waitFor (pid);
  const auto before = frameFoldersIn (d);
  std::string out;
  EXPECT_NE (runSynth (args (d, 10, 4), &out), 0);
  EXPECT_NE (out.find ("seed: 4 given, 3 in dataset.json"), std::string::npos) << out;
  EXPECT_NE (runSynth ("--output '" + d.string () + "' --count 10 --seed 3 --image-scale 0.3 --quiet", &out), 0);
  EXPECT_NE (out.find ("image_scale"), std::string::npos) << out;
  EXPECT_EQ (frameFoldersIn (d), before); // nothing added
  // a folder with files but no dataset.json (its parameters unknown) is refused as well
  const fs::path foreign = pcl::dss::test::tempDir ("dss_synth_foreign");
  atomicWriteString ((foreign / "notes.txt").string (), "mine\n");
  EXPECT_NE (runSynth (args (foreign, 2, 3), &out), 0);
  EXPECT_NE (out.find ("no dataset.json"), std::string::npos) << out;
  for (const fs::path& p : {d, foreign})
    fs::remove_all (p);
  fs::remove (log);
}

TEST (DssSynthFaults, SigintFinishesTheFramesInFlightAndWritesTheIndex)
{
  const fs::path d = pcl::dss::test::tempDir ("dss_synth_sigint");
  const fs::path log = d.parent_path () / (d.filename ().string () + ".log");
  const pid_t pid = spawnSynth (args (d, 2000, 3), log);
  ASSERT_GT (pid, 0);
  const SyntheticSceneGenerator gen = generator (3);
  ASSERT_TRUE (waitForPath (d / gen.frameName (0)));
  kill (pid, SIGINT);
  EXPECT_EQ (waitFor (pid), 130);
  const std::string out = readFileToString (log.string ());
  EXPECT_NE (out.find ("interrupted"), std::string::npos) << out;
  const auto frames = frameFoldersIn (d);
  EXPECT_GE (frames.size (), 1u);
  EXPECT_LT (frames.size (), 2000u);
  EXPECT_EQ (indexed (d), frames);                 // every frame written, listed
  for (const auto& e : fs::directory_iterator (d)) // the frames in flight were finished: no temporaries
    EXPECT_NE (e.path ().filename ().string ()[0], '.') << e.path ();
  fs::remove_all (d);
  fs::remove (log);
}

TEST (DssSynthFaults, NumericFlagsAreCheckedAtParseTime)
{
  const fs::path d = pcl::dss::test::tempDir ("dss_synth_flags");
  const struct
  {
    const char* flags;
    const char* expect;
  } cases[] = {{"--split nan", "--split: nan is not a finite number"},
               {"--split inf", "--split: inf is not a finite number"},
               {"--split 1.5", "--split: 1.5 is outside [0, 1]"},
               {"--start -1", "--start: -1 is outside [0, "},
               {"--count 0", "--count: 0 is outside [1, "},
               {"--count 2.5", "--count: 2.5 is not an integer"},
               {"--image-scale 1e30", "--image-scale: 1e30 is outside [0.1, 2]"},
               {"--threads 100000", "--threads"},
               {"--seed -3", "--seed: -3 is outside [0, "}};
  for (const auto& c : cases) {
    std::string out;
    EXPECT_NE (runSynth ("--output '" + (d / "ds").string () + "' " + c.flags, &out), 0) << c.flags;
    EXPECT_NE (out.find (c.expect), std::string::npos) << c.flags << ": " << out;
    EXPECT_FALSE (fs::exists (d / "ds")) << c.flags;
  }
  fs::remove_all (d);
}

TEST (DssSynthFaults, StatsSkipBrokenFramesAndListThem)
{
  const fs::path d = pcl::dss::test::tempDir ("dss_synth_broken");
  ASSERT_EQ (runSynth (args (d, 4, 8)), 0);
  const SyntheticSceneGenerator gen = generator (8);
  // frame 1: a truncated depth PNG; frame 2: malformed side information
  const fs::path depth = d / gen.frameName (1) / "depth" / (gen.frameName (1) + ".png");
  const std::string png = readFileToString (depth.string ());
  atomicWriteString (depth.string (), png.substr (0, png.size () / 2));
  atomicWriteString ((d / gen.frameName (2) / kInfoFile).string (), "{ broken");
  std::string out;
  ASSERT_EQ (runSynth ("--stats --input '" + d.string () + "'", &out), 0) << out;
  EXPECT_NE (out.find ("skipped 2 frames"), std::string::npos) << out;
  EXPECT_NE (out.find (depth.string () + ": truncated PNG"), std::string::npos) << out;
  EXPECT_NE (out.find (std::string (kInfoFile) + ": malformed side information"), std::string::npos) << out;
  EXPECT_NE (runSynth ("--stats --strict --input '" + d.string () + "'", &out), 0);
  // the first broken frame in the index's order (train, then test) ends the run
  EXPECT_TRUE (out.find ("error: " + depth.string () + ": truncated PNG") != std::string::npos
               || out.find ("error: " + (d / gen.frameName (2) / kInfoFile).string () + ": malformed")
                      != std::string::npos)
      << out;
  fs::remove_all (d);
}

TEST (DssSynthFaults, OutputErrorsKeepTheirCause)
{
  // a file-size limit (a full disk as a process sees it): the write fails with the system's reason, and no
  // visible frame folder is left half-written
  const fs::path d = pcl::dss::test::tempDir ("dss_synth_fsize");
  std::string out;
  EXPECT_NE (runSynth (args (d / "ds", 3, 2), &out, "trap '' XFSZ; ulimit -f 8;"), 0);
  EXPECT_NE (out.find ("File too large"), std::string::npos) << out;
  if (fs::exists (d / "ds")) {
    for (const std::string& f : frameFoldersIn (d / "ds"))
      EXPECT_TRUE (fs::is_regular_file (d / "ds" / f / "synth_info.json")) << f;
    EXPECT_EQ (indexed (d / "ds"), frameFoldersIn (d / "ds")); // the complete frames are indexed despite the error
  }
  // a read-only folder (root may write anyway: then there is nothing to see)
  if (geteuid () != 0) {
    const fs::path ro = d / "ro";
    fs::create_directories (ro);
    fs::permissions (ro, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_NE (runSynth (args (ro / "ds", 2, 2), &out), 0);
    EXPECT_NE (out.find ("Permission denied"), std::string::npos) << out;
    fs::permissions (ro, fs::perms::owner_all);
  }
  fs::remove_all (d);
}
