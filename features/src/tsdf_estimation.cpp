/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/features/impl/tsdf_estimation.hpp>
#include <pcl/dss/features/tsdf_estimation.h>

#ifdef DSS_FEATURES_WITH_CUDA
#include <pcl/dss/features/tsdf_cuda.h>
#endif

#include <pcl/point_types.h>

namespace pcl {
namespace dss {

bool
tsdfCudaCompiledIn ()
{
#ifdef DSS_FEATURES_WITH_CUDA
  return true;
#else
  return false;
#endif
}

void
computeTSDFOnDevice (TSDFDevice device, const TSDFFrame& frame, const TSDFGridVector& grids,
                     const Eigen::Vector3i& dims, const TSDFOptions& opt, TSDFVolume& out, TSDFWorkspace* workspace)
{
  if (device == TSDFDevice::CPU) {
    if (workspace)
      computeTSDF (frame, grids, dims, opt, out, *workspace);
    else
      computeTSDF (frame, grids, dims, opt, out);
    return;
  }
#ifdef DSS_FEATURES_WITH_CUDA
  validateTSDFInput (frame, grids, dims, opt, "pcl::dss::TSDFEstimation::compute");
  if (!TSDFCudaContext::deviceAvailable ())
    DSS_THROW (InvalidInput, "pcl::dss::TSDFEstimation::compute", "device cuda asked for, but no CUDA device found");
  if (workspace)
    computeTSDFCuda (frame, grids, dims, opt, out, *workspace);
  else
    computeTSDFCuda (frame, grids, dims, opt, out);
#else
  DSS_THROW (InvalidInput, "pcl::dss::TSDFEstimation::compute",
             "device cuda asked for, but this build has no CUDA (DSS_WITH_CUDA=OFF)");
#endif
}

} // namespace dss
} // namespace pcl

// the supported point types (others: define PCL_NO_PRECOMPILE and include the header, which then includes the impl)
template class PCL_EXPORTS pcl::dss::TSDFEstimation<pcl::PointXYZ>;
template class PCL_EXPORTS pcl::dss::TSDFEstimation<pcl::PointXYZRGB>;
