/*
 * pcl_dss: dss_tool_support (see tool_support.h).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tool_support.h"

#include <pcl/dss/common/error.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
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
                return colon == std::string::npos ? m : m.substr (colon + 2);
              }
              return std::string ();
            },
            "0..4 x cores"))
        ->capture_default_str ();
  if (!help.seed.empty ())
    app.add_option ("--seed", flags.seed, help.seed)->capture_default_str ();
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
