/*
 * pcl_dss: the oneDNN context of a CPU backend.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#ifdef DSS_NETS_WITH_ONEDNN

#include "cpu/onednn_common.h"

namespace pcl {
namespace dss {
namespace cpu {

std::shared_ptr<DnnlContext>
makeDnnlContext ()
{
  return std::make_shared<DnnlContext> ();
}

} // namespace cpu
} // namespace dss
} // namespace pcl

#endif // DSS_NETS_WITH_ONEDNN
