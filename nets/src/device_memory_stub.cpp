/*
 * pcl_dss: device-memory hooks when the library is built without CUDA (nets/src/cuda/ provides the real ones).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#ifndef DSS_NETS_WITH_CUDA

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/device_memory.h>

namespace pcl {
namespace dss {
namespace device {

namespace {
[[noreturn]] void
noCuda (const char* fn)
{
  DSS_THROW (InvalidInput, std::string ("pcl::dss::device::") + fn,
             "CUDA tensor requested but pcl_dss_nets was built without CUDA");
}
} // namespace

bool
available () noexcept
{
  return false;
}

void*
allocate (std::size_t)
{
  noCuda ("allocate");
}

void
free (void*) noexcept
{}

void
copyToDevice (void*, const void*, std::size_t)
{
  noCuda ("copyToDevice");
}

void
copyToHost (void*, const void*, std::size_t)
{
  noCuda ("copyToHost");
}

void
copyDeviceToDevice (void*, const void*, std::size_t)
{
  noCuda ("copyDeviceToDevice");
}

void
fill (void*, DType, std::size_t, float)
{
  noCuda ("fill");
}

void
convert (const void*, DType, void*, DType, std::size_t)
{
  noCuda ("convert");
}

} // namespace device
} // namespace dss
} // namespace pcl

#endif // DSS_NETS_WITH_CUDA
