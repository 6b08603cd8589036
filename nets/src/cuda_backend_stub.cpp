/*
 * pcl_dss: makeCUDABackend when the library is built without CUDA (nets/src/cuda/ provides the real one).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#ifndef DSS_NETS_WITH_CUDA

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/cuda_backend.h>

namespace pcl {
namespace dss {

Backend::Ptr
makeCUDABackend (DType, std::shared_ptr<gpu::Context>)
{
  DSS_THROW (InvalidInput, "pcl::dss::makeCUDABackend", "pcl_dss_nets was built without CUDA");
}

std::shared_ptr<gpu::Context>
cudaBackendContext (const Backend&)
{
  return nullptr;
}

bool
cudaBackendBuilt ()
{
  return false;
}

} // namespace dss
} // namespace pcl

#endif // DSS_NETS_WITH_CUDA
