/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace fs = std::filesystem;

namespace pcl {
namespace dss {

namespace {
std::string
uniqueTag ()
{
  static std::atomic<unsigned long> counter{0};
  return std::to_string (static_cast<long> (::getpid ())) + "-" + std::to_string (counter++);
}

void
ensureParent (const fs::path& p)
{
  const fs::path parent = p.parent_path ();
  if (parent.empty ())
    return;
  std::error_code ec;
  fs::create_directories (parent, ec);
  std::error_code ec2;
  if (ec || !fs::is_directory (parent, ec2))
    throw IOError (p.string (),
                   "cannot create parent folder " + parent.string () + (ec ? " (" + ec.message () + ")" : ""));
}

std::string
withReason (const std::string& what, const std::string& reason)
{
  return reason.empty () ? what : what + ": " + reason;
}
} // namespace

std::string
writeProblem (const std::string& path)
{
  const fs::path p (path);
  const fs::path parent = p.has_parent_path () ? p.parent_path () : fs::path (".");
  if (::access (parent.c_str (), W_OK) != 0)
    return std::strerror (errno);
  std::error_code ec;
  const fs::space_info sp = fs::space (parent, ec);
  if (!ec && sp.available == 0)
    return std::strerror (ENOSPC);
  rlimit lim{};
  if (::getrlimit (RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
    return std::string (std::strerror (EFBIG)) + "? (this process may write files of at most "
           + std::to_string (static_cast<unsigned long long> (lim.rlim_cur)) + " bytes: ulimit -f)";
  return "";
}

std::string
temporaryPathFor (const std::string& path)
{
  const fs::path p (path);
  // keep the extension: OpenCV and PCL choose the format from it
  const std::string name = "." + p.stem ().string () + ".tmp-" + uniqueTag () + p.extension ().string ();
  return (p.parent_path () / name).string ();
}

void
atomicWrite (const std::string& path, const std::function<void (const std::string&)>& writer)
{
  if (path.empty ())
    throw IOError ("<empty path>", "cannot write: empty file name");
  ensureParent (path);
  if (fs::is_directory (path))
    throw IOError (path, "cannot write: it is a folder");
  const std::string tmp = temporaryPathFor (path);
  try {
    writer (tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove (tmp, ec);
    throw;
  }
  std::error_code ec;
  if (!fs::is_regular_file (tmp, ec)) {
    fs::remove (tmp, ec);
    throw IOError (path, withReason ("writing failed (no output was produced)", writeProblem (path)));
  }
  fs::rename (tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove (tmp, ec2);
    throw IOError (path, "cannot rename the temporary file into place: " + ec.message ());
  }
}

void
atomicWriteString (const std::string& path, const std::string& data)
{
  atomicWrite (path, [&] (const std::string& tmp) {
    errno = 0;
    std::ofstream f (tmp, std::ios::binary | std::ios::trunc);
    if (!f)
      throw IOError (path, withReason ("cannot open for writing", errno ? std::strerror (errno) : writeProblem (path)));
    f.write (data.data (), static_cast<std::streamsize> (data.size ()));
    f.flush ();
    if (!f)
      throw IOError (path, withReason ("write failed", errno ? std::strerror (errno) : writeProblem (path)));
    f.close ();
    if (!f)
      throw IOError (path, withReason ("write failed on close", errno ? std::strerror (errno) : writeProblem (path)));
  });
}

void
atomicWriteFolder (const std::string& folder, const std::function<void (const std::string&)>& writer)
{
  fs::path target (folder);
  if (folder.empty ())
    throw IOError ("<empty path>", "cannot write: empty folder name");
  if (!target.has_filename ()) // "a/b/" -> "a/b"
    target = target.parent_path ();
  ensureParent (target);
  const fs::path parent = target.parent_path ();
  const std::string name = target.filename ().string ();
  const fs::path tmp = parent / ("." + name + ".tmp-" + uniqueTag ());
  std::error_code ec;
  fs::remove_all (tmp, ec);
  fs::create_directories (tmp, ec);
  if (ec)
    throw IOError (target.string (), "cannot create temporary folder " + tmp.string () + ": " + ec.message ());
  try {
    writer (tmp.string ());
  } catch (...) {
    fs::remove_all (tmp, ec);
    throw;
  }
  fs::path old;
  if (fs::exists (target, ec)) {
    if (!fs::is_directory (target, ec)) {
      fs::remove_all (tmp, ec);
      throw IOError (target.string (), "cannot write a folder: a file of that name exists");
    }
    old = parent / ("." + name + ".old-" + uniqueTag ());
    fs::rename (target, old, ec);
    if (ec) {
      std::error_code ec2;
      fs::remove_all (tmp, ec2);
      throw IOError (target.string (), "cannot move the existing folder aside: " + ec.message ());
    }
  }
  fs::rename (tmp, target, ec);
  if (ec) {
    std::error_code ec2;
    if (!old.empty ())
      fs::rename (old, target, ec2); // put the old one back
    fs::remove_all (tmp, ec2);
    throw IOError (target.string (), "cannot rename the temporary folder into place: " + ec.message ());
  }
  if (!old.empty ())
    fs::remove_all (old, ec);
}

void
createFolder (const std::string& folder)
{
  if (folder.empty ())
    throw IOError ("<empty path>", "cannot create a folder: empty name");
  std::error_code ec;
  if (fs::exists (folder, ec) && !fs::is_directory (folder, ec))
    throw IOError (folder, "cannot create the folder: a file of that name exists");
  fs::create_directories (folder, ec);
  std::error_code ec2; // a second call must not replace the reason of the first
  if (!fs::is_directory (folder, ec2))
    throw IOError (folder, "cannot create the folder" + (ec ? ": " + ec.message () : std::string ()));
}

std::string
readFileToString (const std::string& path)
{
  std::error_code ec;
  const fs::file_status st = fs::status (path, ec);
  if (!fs::exists (st))
    throw IOError (path, "file not found");
  if (!fs::is_regular_file (st))
    throw IOError (path, "not a regular file");
  std::ifstream f (path, std::ios::binary);
  if (!f)
    throw IOError (path, "cannot open for reading (permissions?)");
  std::ostringstream ss;
  ss << f.rdbuf ();
  if (f.bad ())
    throw IOError (path, "read error");
  return ss.str ();
}

std::string
readFileToString (const std::string& path, std::uintmax_t max_bytes)
{
  std::error_code ec;
  if (fs::is_regular_file (path, ec)) {
    const std::uintmax_t size = fs::file_size (path, ec);
    if (!ec && size > max_bytes)
      throw IOError (path, "file of " + std::to_string (size) + " bytes is larger than this reader's limit of "
                               + std::to_string (max_bytes) + " bytes");
  }
  return readFileToString (path); // reports a missing or irregular file
}

} // namespace dss
} // namespace pcl
