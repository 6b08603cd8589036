/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/classes.h>

#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief The classes a results table shows and averages: a short name, a title and the labels of its columns. */
struct ClassLayout
{
  std::string name;        ///< short name for files and JSON keys ("sunrgbd19", "votenet10")
  std::string title;       ///< what tables call it
  std::vector<int> labels; ///< the columns, labels 1..19 in table order
};

/** \brief The paper's layout: the 19 classes, labels 1..19 (bathtub ... toilet). */
const ClassLayout&
sunrgbd19Layout ();

/** \brief The 10 classes of VoteNet-style papers on SUN RGB-D: bathtub, bed, bookshelf, chair, desk, dresser,
 * night_stand, sofa, table, toilet. */
const ClassLayout&
votenet10Layout ();

/** \brief Both layouts, the 19-class one first. */
const std::vector<ClassLayout>&
classLayouts ();

/** \brief Mean of the finite values of \a per_label (indexed by label, 20 values: 0 unused) over the layout's
 * labels; NaN if none is finite. Throws InvalidInput for another number of values. */
float
layoutMean (const ClassLayout& layout, const std::vector<float>& per_label);

/** \brief A text table in the layout of the paper's tables: one row per method, one column per class of
 * \a layout, then \a last_column, the \ref layoutMean of the row. \a values[row] holds 20 values indexed by label
 * (0 unused) in [0, 1], printed as percentages with one decimal; NaN prints as "-". Throws InvalidInput when the
 * row names and rows differ in number or a row has another number of values. */
std::string
formatLayoutTable (const ClassLayout& layout, const std::vector<std::string>& row_names,
                   const std::vector<std::vector<float>>& values, const std::string& last_column = "mAP");

} // namespace dss
} // namespace pcl
