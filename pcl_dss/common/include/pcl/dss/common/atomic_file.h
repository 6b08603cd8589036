/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace pcl {
namespace dss {

/** \brief A temporary name next to \a path (same folder, so a rename is atomic): "<path>.tmp-<pid>-<n>". */
std::string
temporaryPathFor (const std::string& path);

/** \brief Write \a path atomically: \a writer is called with a temporary name in the same folder and must create
 * that file; on success the temporary file is renamed over \a path, on any exception it is removed and the
 * exception is passed on (then \a path is left as it was). Throws IOError if the writer made no file or the rename
 * fails. The parent folder must exist.
 */
void
atomicWrite (const std::string& path, const std::function<void (const std::string& tmp_path)>& writer);

/** \brief Write \a data to \a path atomically (temporary file + rename). Throws IOError on failure. */
void
atomicWriteString (const std::string& path, const std::string& data);

/** \brief Create the folder \a folder atomically: \a writer fills a temporary sibling folder, which is then renamed
 * to \a folder. An existing \a folder is replaced (moved aside first, removed after the rename). On an exception
 * the temporary folder is removed and \a folder is left as it was.
 */
void
atomicWriteFolder (const std::string& folder, const std::function<void (const std::string& tmp_folder)>& writer);

/** \brief Create the folder \a folder and its missing parents (an output folder of a tool). Nothing happens if it
 * exists as a folder; throws IOError naming it and the reason if it cannot be made (a file of that name, no
 * permission, an empty name).
 */
void
createFolder (const std::string& folder);

/** \brief The whole content of a file. Throws IOError if it is missing, not a regular file or unreadable. */
std::string
readFileToString (const std::string& path);

/** \brief As \ref readFileToString, but a file larger than \a max_bytes is refused before it is read (IOError naming
 * its size and the limit), so that no reader loads an unbounded amount. */
std::string
readFileToString (const std::string& path, std::uintmax_t max_bytes);

/** \brief Why a file cannot be written at \a path, as the system says it for its folder ("Permission denied",
 * "Read-only file system", "No space left on device"), or "" if nothing is seen to be wrong. For error messages. */
std::string
writeProblem (const std::string& path);

} // namespace dss
} // namespace pcl
