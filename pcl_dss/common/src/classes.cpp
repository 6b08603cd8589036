/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/strings.h>

#include <algorithm>
#include <unordered_map>

namespace pcl {
namespace dss {

const std::array<std::string, kNumClasses + 1>&
classNames ()
{
  static const std::array<std::string, kNumClasses + 1> names = {
      "background", "bathtub", "bed",  "bookshelf", "box",    "chair",  "counter", "desk",   "door",  "dresser",
      "garbage_bin", "lamp",   "monitor", "night_stand", "pillow", "sink", "sofa", "table", "tv", "toilet"};
  return names;
}

const std::string&
className (int label)
{
  static const std::string unknown = "unknown";
  if (label < 0 || label > kNumClasses)
    return unknown;
  return classNames ()[label];
}

int
classLabel (const std::string& raw)
{
  std::string n = toLowerAscii (raw);
  std::replace (n.begin (), n.end (), ' ', '_');
  std::replace (n.begin (), n.end (), '-', '_');
  static const std::unordered_map<std::string, int> lut = [] {
    std::unordered_map<std::string, int> m;
    for (int i = 1; i <= kNumClasses; ++i)
      m[classNames ()[i]] = i;
    m["nightstand"] = 13;
    m["night_table"] = 13;
    m["garbagebin"] = 10;
    m["garbage_can"] = 10;
    m["trash_can"] = 10;
    m["recycle_bin"] = 10;
    m["television"] = 18;
    m["book_shelf"] = 3;
    m["bookcase"] = 3;
    m["tv_stand"] = 0; // explicitly not a tv
    return m;
  }();
  const auto it = lut.find (n);
  return it == lut.end () ? 0 : it->second;
}

} // namespace dss
} // namespace pcl
