/*
 * pcl_dss: tests of samples/common/tool_support.h (dss_tool_support): the thread count, the thread pool and the
 * common flags every tool declares through it.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tool_support.h"

#include <pcl/dss/common/error.h>

#include <gtest/gtest.h>

#include <atomic>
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
