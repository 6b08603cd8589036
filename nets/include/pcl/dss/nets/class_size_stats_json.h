/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/class_size_stats.h>

#include <string>

namespace pcl {
namespace dss {

/** \brief JSON text of \a stats: {"percentiles": [low, high], "features": [...], "classes": {name: {"count", "low",
 * "high"}}}, classes in label order, those without boxes left out. Every number is the double nearest the float's
 * shortest text, so \ref classSizeStatsFromJSON reads back the same floats bit for bit. */
std::string
classSizeStatsToJSON (const ClassSizeStats& stats);

/** \brief Parses the text of \ref classSizeStatsToJSON; \a source names the text in errors. Throws IOError
 * "source: problem" for malformed JSON (with nlohmann's line and column, a member given twice or nesting over 64
 * levels included) and, naming the field ("classes.chair.low"), for a missing or mistyped field, a feature list of
 * another version, an unknown class, a count below 1, arrays of other lengths, values that are no finite float and
 * bounds with low > high. */
ClassSizeStats
classSizeStatsFromJSON (const std::string& text, const std::string& source = "<json>");

/** \brief Writes \ref classSizeStatsToJSON of \a stats to \a path atomically. */
void
saveClassSizeStats (const ClassSizeStats& stats, const std::string& path);

/** \brief Reads a file written by \ref saveClassSizeStats (IOError naming \a path, as \ref classSizeStatsFromJSON,
 * also for a missing or unreadable file). */
ClassSizeStats
loadClassSizeStats (const std::string& path);

} // namespace dss
} // namespace pcl
