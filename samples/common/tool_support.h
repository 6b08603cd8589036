/*
 * pcl_dss: dss_tool_support -- what every tool in samples/ shares: messages (say / quiet), progress with an ETA,
 * the thread count and a thread pool, and the common flags (--input, --output, --model, --device, --threads,
 * --seed, --quiet), declared once so that they mean the same in every tool.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace tools {

// ---- messages ---------------------------------------------------------------------------------------------------

/** \brief Name put in front of every message ("dss_align"); set once in main. */
void
setToolName (const std::string& name);

/** \brief The tool's name. */
const std::string&
toolName ();

/** \brief Silence \ref say and \ref Progress (errors are still printed). */
void
setQuiet (bool quiet);

/** \brief True after setQuiet (true). */
bool
isQuiet ();

/** \brief "<tool>: <message>" on stderr unless quiet; one whole line even from several threads. */
void
say (const std::string& message);

/** \brief Seconds of a monotonic clock. */
double
now ();

/** \brief \a seconds as "42s", "3m05s" or "1h02m" ("--" for a negative or infinite value). */
std::string
formatDuration (double seconds);

/** \brief \a value with \a digits decimals. */
std::string
fixed (double value, int digits);

/** \brief A progress line with rate and ETA on stderr: redrawn in place on a terminal (at most 4 times a second),
 * one line every 10% otherwise; nothing when quiet. update() may be called from any one thread at a time. */
class Progress
{
public:
  Progress (std::size_t total, std::string what);

  /** \brief \a done of the total are finished; \a final draws the last line. */
  void
  update (std::size_t done, bool final = false);

private:
  std::size_t total_;
  std::string what_;
  double t0_, last_ = -1e9;
  int last_decile_ = -1;
  bool tty_;
};

// ---- threads ----------------------------------------------------------------------------------------------------

/** \brief Hardware threads of this machine (at least 1). */
int
hardwareThreads ();

/** \brief The thread count of --threads: 0 = every hardware thread; 1 .. 4 x the hardware threads as given.
 * \throws InvalidInput naming --threads and the accepted range otherwise. */
int
resolveThreads (int requested);

/** \brief Run \a job (i) for i in [0, n) on \a threads threads (resolved with \ref resolveThreads; never more than
 * n), each taking the next index. The first exception stops the hand-out of new indices and is rethrown here
 * once the running jobs end. */
void
parallelFor (std::size_t n, int threads, const std::function<void (std::size_t)>& job);

// ---- checked numeric flags --------------------------------------------------------------------------------------

/** \brief CLI11 check of a real flag: a finite number in [\a lo, \a hi], else a one-line reason ("nan is not a
 * finite number", "1e+30 is outside [-6.3, 6.3]"); CLI11 puts the flag's name in front. */
CLI::Validator
finiteIn (double lo, double hi);

/** \brief CLI11 check of an integer flag: a whole number in [\a lo, \a hi] ("-1 is outside [0, 1e+08]", "1.5 is not
 * an integer"). Checked before conversion, so "-1" never wraps to a huge unsigned value. */
CLI::Validator
integerIn (long long lo, long long hi);

// ---- outputs ----------------------------------------------------------------------------------------------------

/** \brief Check, before any work, that the file \a path can be written: its folder exists (or \a create_parent and
 * it can be made) and is writable, and \a path is no folder. \throws IOError naming the path and the system's
 * reason (errno text: "Permission denied", "Read-only file system"). */
void
checkOutputFile (const std::string& path, bool create_parent = false);

/** \brief The output folder of a run, staged: the run writes into a temporary sibling folder (\ref path), which
 * \ref commit renames into place, so a failed or killed run leaves any earlier output as it was and a finished one
 * replaces it whole: old and new files are never mixed. An existing folder is replaced only if it is empty or an
 * earlier output of a pcl_dss tool (it holds the marker file \ref kMarker); anything else is refused up front. The
 * checks run in the constructor, before any work. Without commit the temporary folder is removed. */
class OutputFolder
{
public:
  /** \brief Marker file in every committed output folder (names the tool). */
  static constexpr const char* kMarker = ".dss_output";

  /** \brief Check \a folder and make the temporary folder beside it.
   * \throws IOError naming the folder and the reason (a file of that name, a folder that is not a tool's output,
   * a parent that cannot be made or written, with the system's errno text). */
  explicit OutputFolder (const std::string& folder);
  ~OutputFolder ();
  OutputFolder (const OutputFolder&) = delete;
  OutputFolder&
  operator= (const OutputFolder&)
      = delete;

  /** \brief Where the run writes (the temporary folder until \ref commit, then the final one). */
  const std::string&
  path () const
  {
    return committed_ ? final_ : tmp_;
  }

  /** \brief The folder given. */
  const std::string&
  finalPath () const
  {
    return final_;
  }

  /** \brief Write the marker and rename the temporary folder into place (an earlier output is replaced).
   * \throws IOError with the reason. */
  void
  commit ();

private:
  std::string final_, tmp_;
  bool committed_ = false;
};

/** \brief Output files of a run (not a folder), staged: each is written under a temporary name beside it
 * (\ref staged), and \ref commit renames those written into place together at the end and removes an earlier file of
 * the set that this run did not write, so a rerun never leaves old and new files mixed and a failed run leaves the
 * earlier ones as they were. The constructor makes missing folders and checks that they are writable, before any
 * work. Without commit the temporary files are removed. */
class OutputFiles
{
public:
  /** \throws IOError naming the file and the reason (a folder of that name, a folder that cannot be made or written,
   * with the system's errno text). */
  explicit OutputFiles (const std::vector<std::string>& paths);
  ~OutputFiles ();
  OutputFiles (const OutputFiles&) = delete;
  OutputFiles&
  operator= (const OutputFiles&)
      = delete;

  /** \brief The temporary name to write file \a i under. */
  const std::string&
  staged (std::size_t i) const
  {
    return tmp_.at (i);
  }

  /** \brief Rename the files written into place; remove the earlier version of each one not written.
   * \throws IOError with the reason. */
  void
  commit ();

private:
  std::vector<std::string> final_, tmp_;
  bool committed_ = false;
};

// ---- common flags -----------------------------------------------------------------------------------------------

/** \brief The flags every tool spells and means the same way. */
struct CommonFlags
{
  std::string input;          ///< --input: a frame, a dataset or a folder of frames (pcl::dss::FrameSource)
  std::string output;         ///< --output: the output folder or file
  std::string model;          ///< --model: a model or parameter file
  std::string device = "cpu"; ///< --device: cpu or cuda
  int threads = 1;            ///< --threads: CPU threads, 0 = all (checked by resolveThreads)
  std::uint64_t seed = 1;     ///< --seed: seed of synthetic scenes and random choices
  bool quiet = false;         ///< --quiet: no progress on stderr
};

/** \brief Which common flags a tool offers, with its own help text for each (empty text: flag not offered). */
struct CommonFlagHelp
{
  std::string input, output, model;
  std::string device;                         ///< the help text; the choices come from \a devices
  std::vector<std::string> devices = {"cpu"}; ///< accepted --device values (only what really runs)
  std::string threads = "CPU threads (0 = all)";
  std::string seed;
  std::string quiet = "no progress on stderr";
};

/** \brief Declare the offered common flags on \a app, bound to \a flags (their current values are the defaults).
 * --threads is checked with \ref resolveThreads when parsed; --quiet calls \ref setQuiet. */
void
addCommonFlags (CLI::App& app, CommonFlags& flags, const CommonFlagHelp& help);

} // namespace tools
} // namespace dss
} // namespace pcl
