/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/class_layout.h>
#include <pcl/dss/common/error.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

namespace pcl {
namespace dss {

namespace {

void
checkPerLabel (const std::vector<float>& v, const char* where, const std::string& what)
{
  if (v.size () != static_cast<std::size_t> (kNumClasses + 1))
    DSS_THROW (InvalidInput, where,
               what + " has " + std::to_string (v.size ()) + " values (need " + std::to_string (kNumClasses + 1)
                   + ", indexed by label)");
}

/** \a s right-aligned (or left-aligned) in \a width columns. */
std::string
cell (const std::string& s, std::size_t width, bool right)
{
  const std::string fill (width > s.size () ? width - s.size () : 0, ' ');
  return right ? fill + s : s + fill;
}

std::string
percent (float v)
{
  if (!std::isfinite (v))
    return "-";
  char buf[32];
  std::snprintf (buf, sizeof (buf), "%.1f", 100.0 * v);
  return buf;
}

} // namespace

const ClassLayout&
sunrgbd19Layout ()
{
  static const ClassLayout l{"sunrgbd19", "19 classes (Deep Sliding Shapes)", [] {
                               std::vector<int> v (kNumClasses);
                               std::iota (v.begin (), v.end (), 1);
                               return v;
                             }()};
  return l;
}

const ClassLayout&
votenet10Layout ()
{
  static const ClassLayout l{"votenet10",
                             "10 classes (VoteNet-style)",
                             {classLabel ("bathtub"), classLabel ("bed"), classLabel ("bookshelf"),
                              classLabel ("chair"), classLabel ("desk"), classLabel ("dresser"),
                              classLabel ("night_stand"), classLabel ("sofa"), classLabel ("table"),
                              classLabel ("toilet")}};
  return l;
}

const std::vector<ClassLayout>&
classLayouts ()
{
  static const std::vector<ClassLayout> all = {sunrgbd19Layout (), votenet10Layout ()};
  return all;
}

float
layoutMean (const ClassLayout& layout, const std::vector<float>& per_label)
{
  checkPerLabel (per_label, "pcl::dss::layoutMean", "the row");
  double s = 0.0;
  int n = 0;
  for (int l : layout.labels)
    if (std::isfinite (per_label[static_cast<std::size_t> (l)])) {
      s += per_label[static_cast<std::size_t> (l)];
      ++n;
    }
  return n > 0 ? static_cast<float> (s / n) : std::numeric_limits<float>::quiet_NaN ();
}

std::string
formatLayoutTable (const ClassLayout& layout, const std::vector<std::string>& row_names,
                   const std::vector<std::vector<float>>& values, const std::string& last_column)
{
  static const char* where = "pcl::dss::formatLayoutTable";
  if (row_names.size () != values.size ())
    DSS_THROW (InvalidInput, where,
               std::to_string (row_names.size ()) + " row names for " + std::to_string (values.size ()) + " rows");
  std::vector<std::string> heads;
  for (int l : layout.labels)
    heads.push_back (className (l));
  heads.push_back (last_column);
  std::size_t name_w = 6;
  for (const std::string& n : row_names)
    name_w = std::max (name_w, n.size ());
  std::string out = cell ("method", name_w, false);
  for (const std::string& h : heads)
    out += ' ' + cell (h, std::max<std::size_t> (5, h.size ()), true);
  out += '\n';
  for (std::size_t r = 0; r < values.size (); ++r) {
    checkPerLabel (values[r], where, "row " + std::to_string (r));
    out += cell (row_names[r], name_w, false);
    for (std::size_t c = 0; c < heads.size (); ++c) {
      const float v = c < layout.labels.size () ? values[r][static_cast<std::size_t> (layout.labels[c])]
                                                : layoutMean (layout, values[r]);
      out += ' ' + cell (percent (v), std::max<std::size_t> (5, heads[c].size ()), true);
    }
    out += '\n';
  }
  return out;
}

} // namespace dss
} // namespace pcl
