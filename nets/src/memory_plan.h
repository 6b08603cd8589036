/*
 * pcl_dss: the memory planner of Net (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/layer.h>

#include <vector>

namespace pcl {
namespace dss {

/** \brief One layer of a net as the planner sees it. */
struct PlanStep
{
  Layer* layer = nullptr;
  const std::vector<Blob*>* bottoms = nullptr;
  const std::vector<Blob*>* tops = nullptr;
  bool input = false; ///< an Input / Data layer (its top's values belong to the caller)
};

/** \brief Plans the storage of \a blobs for \a steps (in execution order). Phase::Test: blobs that only layers
 *  supporting it read stay in the backend's native layout (Layer::setNativeLayout), and activations share storage
 *  once their last reader has run; a blob that aliases a bottom (Split, Reshape) belongs to the bottom's group.
 *  Phase::Train: every blob gets its own storage and a diff. Inputs and the \a pinned blobs (outputs, kept blobs)
 *  keep their values and plain layout. */
void
planMemory (const std::vector<PlanStep>& steps, const std::vector<Blob*>& blobs, const std::vector<const Blob*>& pinned,
            Phase phase);

} // namespace dss
} // namespace pcl
