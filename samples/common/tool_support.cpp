/*
 * pcl_dss: dss_tool_support (see tool_support.h).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tool_support.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <thread>

namespace pcl {
namespace dss {
namespace tools {

namespace {

std::string tool_name = "dss";
std::atomic<bool> quiet_flag{false};
std::mutex say_mutex;

} // namespace

void
setToolName (const std::string& name)
{
  tool_name = name;
}

const std::string&
toolName ()
{
  return tool_name;
}

void
setQuiet (bool quiet)
{
  quiet_flag = quiet;
}

bool
isQuiet ()
{
  return quiet_flag;
}

void
say (const std::string& message)
{
  if (quiet_flag)
    return;
  std::lock_guard<std::mutex> lock (say_mutex);
  std::cerr << tool_name << ": " << message << std::endl;
}

double
now ()
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now ().time_since_epoch ()).count ();
}

std::string
formatDuration (double s)
{
  if (!std::isfinite (s) || s < 0)
    return "--";
  const long t = std::lround (s);
  char buf[32];
  if (t >= 3600)
    std::snprintf (buf, sizeof (buf), "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf (buf, sizeof (buf), "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf (buf, sizeof (buf), "%lds", t);
  return buf;
}

std::string
fixed (double value, int digits)
{
  char buf[64];
  std::snprintf (buf, sizeof (buf), "%.*f", digits, value);
  return buf;
}

Progress::Progress (std::size_t total, std::string what)
    : total_ (total), what_ (std::move (what)), t0_ (now ()), tty_ (isatty (STDERR_FILENO) != 0)
{}

void
Progress::update (std::size_t done, bool final)
{
  if (quiet_flag || total_ == 0)
    return;
  const double t = now ();
  const int decile = static_cast<int> (10 * done / total_);
  if (!final && (done >= total_ || (tty_ ? t - last_ < 0.25 : decile == last_decile_)))
    return;
  last_ = t;
  last_decile_ = decile;
  const double el = t - t0_, rate = el > 0 ? done / el : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : std::numeric_limits<double>::infinity ();
  const int width = 30, fill = static_cast<int> (width * done / total_);
  char buf[320];
  std::snprintf (buf, sizeof (buf), "%s: [%s%s] %zu/%zu %3d%%  %.2f %s/s  elapsed %s  ETA %s", tool_name.c_str (),
                 std::string (fill, '#').c_str (), std::string (width - fill, '.').c_str (), done, total_,
                 static_cast<int> (100 * done / total_), rate, what_.c_str (), formatDuration (el).c_str (),
                 final ? "0s" : formatDuration (eta).c_str ());
  std::lock_guard<std::mutex> lock (say_mutex);
  if (tty_)
    std::cerr << "\r" << buf << (final ? "\n" : "") << std::flush;
  else
    std::cerr << buf << "\n";
}

int
hardwareThreads ()
{
  return std::max (1, static_cast<int> (std::thread::hardware_concurrency ()));
}

int
resolveThreads (int requested)
{
  const int hw = hardwareThreads ();
  if (requested == 0)
    return hw;
  if (requested < 0 || requested > 4 * hw)
    throw InvalidInput ("--threads " + std::to_string (requested) + ": expected 0 (all) or 1 to "
                        + std::to_string (4 * hw) + " (4 x the " + std::to_string (hw) + " hardware threads)");
  return requested;
}

void
parallelFor (std::size_t n, int threads, const std::function<void (std::size_t)>& job)
{
  const std::size_t workers = std::min<std::size_t> (n, static_cast<std::size_t> (resolveThreads (threads)));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] () {
    for (std::size_t i = next++; i < n && !failed; i = next++) {
      try {
        job (i);
      } catch (...) {
        std::lock_guard<std::mutex> lock (error_mutex);
        if (!error)
          error = std::current_exception ();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < workers; ++t)
    pool.emplace_back (work);
  work ();
  for (auto& t : pool)
    t.join ();
  if (error)
    std::rethrow_exception (error);
}

namespace {

/** "1e+30" style text of a bound */
std::string
boundText (double v)
{
  char buf[32];
  std::snprintf (buf, sizeof (buf), "%g", v);
  return buf;
}

} // namespace

CLI::Validator
finiteIn (double lo, double hi)
{
  const std::string range = "[" + boundText (lo) + ", " + boundText (hi) + "]";
  return CLI::Validator (
      [lo, hi, range] (std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod (s.c_str (), &end);
        if (s.empty () || end != s.c_str () + s.size ())
          return s + " is not a number";
        if (!std::isfinite (v))
          return s + " is not a finite number";
        if (v < lo || v > hi)
          return s + " is outside " + range;
        return std::string ();
      },
      "FINITE in " + range);
}

CLI::Validator
integerIn (long long lo, long long hi)
{
  const std::string range = "[" + std::to_string (lo) + ", " + std::to_string (hi) + "]";
  return CLI::Validator (
      [lo, hi, range] (std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll (s.c_str (), &end, 10);
        if (s.empty () || end != s.c_str () + s.size ())
          return s + " is not an integer";
        if (errno == ERANGE || v < lo || v > hi)
          return s + " is outside " + range;
        return std::string ();
      },
      "INT in " + range);
}

namespace fs = std::filesystem;

OutputFolder::OutputFolder (const std::string& folder)
{
  fs::path target (folder);
  if (folder.empty ())
    throw IOError ("(empty path)", "no output folder given");
  if (!target.has_filename ()) // "a/b/" -> "a/b"
    target = target.parent_path ();
  final_ = target.string ();
  std::error_code ec;
  const fs::file_status st = fs::status (target, ec);
  if (fs::exists (st)) {
    if (!fs::is_directory (st))
      throw IOError (final_, "cannot write the output folder: a file of that name exists");
    const bool marked = fs::is_regular_file (target / kMarker, ec);
    if (!marked && !fs::is_empty (target, ec))
      throw IOError (final_, "the output folder exists, is not empty and is no earlier output of a pcl_dss tool (no "
                                 + std::string (kMarker) + "): choose another folder or empty it");
  }
  const fs::path parent = target.has_parent_path () ? target.parent_path () : fs::path (".");
  createFolder (parent.string ());
  if (::access (parent.c_str (), W_OK) != 0)
    throw IOError (final_, "cannot write into " + parent.string () + ": " + std::strerror (errno));
  tmp_ = (parent / ("." + target.filename ().string () + ".tmp-" + std::to_string (::getpid ()))).string ();
  fs::remove_all (tmp_, ec);
  fs::create_directory (tmp_, ec);
  if (ec)
    throw IOError (final_, "cannot create the temporary output folder " + tmp_ + ": " + ec.message ());
}

OutputFolder::~OutputFolder ()
{
  if (committed_)
    return;
  std::error_code ec;
  fs::remove_all (tmp_, ec);
}

void
OutputFolder::commit ()
{
  if (committed_)
    return;
  atomicWriteString ((fs::path (tmp_) / kMarker).string (), toolName () + "\n");
  std::error_code ec;
  fs::path old;
  if (fs::exists (final_, ec)) {
    old = fs::path (final_).parent_path ()
          / ("." + fs::path (final_).filename ().string () + ".old-" + std::to_string (::getpid ()));
    fs::remove_all (old, ec);
    fs::rename (final_, old, ec);
    if (ec)
      throw IOError (final_, "cannot move the earlier output aside: " + ec.message ());
  }
  fs::rename (tmp_, final_, ec);
  if (ec) {
    std::error_code ec2;
    if (!old.empty ())
      fs::rename (old, final_, ec2); // the earlier output stays
    throw IOError (final_, "cannot rename the temporary output folder into place: " + ec.message ());
  }
  committed_ = true;
  if (!old.empty ())
    fs::remove_all (old, ec);
}

OutputFiles::OutputFiles (const std::vector<std::string>& paths) : final_ (paths)
{
  for (const std::string& p : paths) {
    if (p.empty ())
      throw IOError ("(empty path)", "no output file given");
    std::error_code ec;
    if (fs::is_directory (p, ec))
      throw IOError (p, "cannot write the output file: a folder of that name exists");
    const fs::path parent = fs::path (p).has_parent_path () ? fs::path (p).parent_path () : fs::path (".");
    createFolder (parent.string ());
    if (::access (parent.c_str (), W_OK) != 0)
      throw IOError (p, "cannot write into " + parent.string () + ": " + std::strerror (errno));
    tmp_.push_back (temporaryPathFor (p));
  }
}

OutputFiles::~OutputFiles ()
{
  if (committed_)
    return;
  std::error_code ec;
  for (const std::string& t : tmp_)
    fs::remove (t, ec);
}

void
OutputFiles::commit ()
{
  for (std::size_t i = 0; i < final_.size (); ++i) {
    std::error_code ec;
    if (fs::exists (tmp_[i], ec)) {
      fs::rename (tmp_[i], final_[i], ec);
      if (ec)
        throw IOError (final_[i], "cannot rename the temporary file into place: " + ec.message ());
    } else if (fs::exists (final_[i], ec)) {
      fs::remove (final_[i], ec); // an earlier run's file of the set that this run did not write
      if (ec)
        throw IOError (final_[i], "cannot remove the earlier run's file: " + ec.message ());
    }
  }
  committed_ = true;
}

void
addCommonFlags (CLI::App& app, CommonFlags& flags, const CommonFlagHelp& help)
{
  if (!help.input.empty ())
    app.add_option ("--input", flags.input, help.input);
  if (!help.output.empty ())
    app.add_option ("--output", flags.output, help.output);
  if (!help.model.empty ())
    app.add_option ("--model", flags.model, help.model)->check (CLI::ExistingFile);
  if (!help.device.empty ())
    app.add_option ("--device", flags.device, help.device)
        ->check (CLI::IsMember (help.devices))
        ->capture_default_str ();
  if (!help.threads.empty ())
    app.add_option ("--threads", flags.threads, help.threads)
        ->check (CLI::Validator (
            [] (std::string& s) -> std::string {
              std::size_t used = 0;
              int value = 0;
              try {
                value = std::stoi (s, &used);
              } catch (const std::exception&) {
                used = 0;
              }
              if (used == 0 || used != s.size ())
                return s + " is not an integer";
              try {
                resolveThreads (value);
              } catch (const std::exception& e) { // CLI11 names the option itself
                const std::string m = e.what ();
                const auto colon = m.find (": ");
                return s + ": " + (colon == std::string::npos ? m : m.substr (colon + 2));
              }
              return std::string ();
            },
            "0..4 x cores"))
        ->capture_default_str ();
  if (!help.seed.empty ())
    app.add_option ("--seed", flags.seed, help.seed)
        ->check (integerIn (0, std::numeric_limits<long long>::max ()))
        ->capture_default_str ();
  if (!help.quiet.empty ())
    app.add_flag_callback (
        "--quiet",
        [&flags] () {
          flags.quiet = true;
          setQuiet (true);
        },
        help.quiet);
}

} // namespace tools
} // namespace dss
} // namespace pcl
