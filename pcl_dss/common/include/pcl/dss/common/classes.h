/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <array>
#include <string>

namespace pcl {
namespace dss {

/** \brief Number of object classes (labels 1..19; 0 is background). */
constexpr int kNumClasses = 19;

/** \brief Class names indexed by label: 0 = "background", then the 19 SUN RGB-D classes of the paper. */
const std::array<std::string, kNumClasses + 1>&
classNames ();

/** \brief Name of \a label (1..19), "background" for 0, "unknown" otherwise. */
const std::string&
className (int label);

/** \brief Label of a class name as SUN RGB-D annotates it (case-insensitive; a few aliases such as "nightstand",
 * "garbage bin", "television" are accepted). Returns 0 for any other name. */
int
classLabel (const std::string& name);

} // namespace dss
} // namespace pcl
