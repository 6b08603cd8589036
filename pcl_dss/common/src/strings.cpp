/*
 * pcl_dss: small string helpers.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/strings.h>

namespace pcl {
namespace dss {

std::string
toLowerAscii (std::string s)
{
  for (char& c : s)
    if (c >= 'A' && c <= 'Z')
      c = static_cast<char> (c - 'A' + 'a');
  return s;
}

} // namespace dss
} // namespace pcl
