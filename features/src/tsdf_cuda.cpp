/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cuda/tsdf_launch.h"
#include "tsdf_plan.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_cuda.h>
#include <pcl/dss/gpu/device.h>

namespace pcl {
namespace dss {

struct TSDFCudaContext::Impl
{
  gpu::Context::Ptr context;
  detail::TSDFCudaState* state = nullptr;
  TSDFFrame frame; // camera and transform of the uploaded frame (arrays not kept)
  bool has_frame = false;
  bool has_result = false;
  TSDFGridVector grids; // metadata of the last run
  Eigen::Vector3i dims = Eigen::Vector3i::Zero ();
  TSDFOptions opt;
};

TSDFCudaContext::TSDFCudaContext (gpu::Context::Ptr context) : impl_ (new Impl)
{
  if (!context) {
    if (!gpu::deviceAvailable ())
      DSS_THROW (InvalidInput, "pcl::dss::TSDFCudaContext", "no CUDA device available");
    context = gpu::Context::create ();
  }
  impl_->context = std::move (context);
  impl_->state = detail::tsdfCudaCreate (impl_->context->stream ());
}

TSDFCudaContext::~TSDFCudaContext ()
{
  try {
    gpu::Context::DeviceGuard guard (impl_->context->device ());
    detail::tsdfCudaDestroy (impl_->state);
  } catch (...) { // no current device could be set (the runtime shutting down): free without it
    detail::tsdfCudaDestroy (impl_->state);
  }
}

bool
TSDFCudaContext::deviceAvailable ()
{
  return gpu::deviceAvailable ();
}

const gpu::Context::Ptr&
TSDFCudaContext::context () const
{
  return impl_->context;
}

void
TSDFCudaContext::upload (const TSDFFrame& frame)
{
  if (!frame.points || !frame.camera.isValid ())
    DSS_THROW (InvalidInput, "pcl::dss::TSDFCudaContext::upload", "frame without points or with an invalid camera");
  detail::checkHasValidPoint (frame, "pcl::dss::TSDFCudaContext::upload");
  gpu::Context::DeviceGuard guard (impl_->context->device ());
  detail::tsdfCudaUpload (impl_->state, frame.points, frame.rgb, frame.numPixels ());
  impl_->frame = frame;
  impl_->has_frame = true;
  impl_->has_result = false;
}

void
TSDFCudaContext::run (const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt)
{
  if (!impl_->has_frame)
    DSS_THROW (InvalidInput, "pcl::dss::TSDFCudaContext::run", "no frame uploaded");
  // the host arrays of the frame may be gone: validate everything but the points (checked at upload)
  const detail::TSDFPlan plan
      = detail::makeTSDFPlan (impl_->frame, grids, dims, opt, "pcl::dss::TSDFCudaContext::run", false, true);
  gpu::Context::DeviceGuard guard (impl_->context->device ());
  detail::tsdfCudaRun (impl_->state, plan.camera, plan.cells, plan.num_cells, plan.grids.data (), plan.grids.size (),
                       plan.params, opt.half);
  impl_->grids = grids;
  impl_->dims = dims;
  impl_->opt = opt;
  impl_->has_result = true;
}

void
TSDFCudaContext::synchronize ()
{
  impl_->context->synchronize ("pcl::dss::TSDFCudaContext::synchronize");
}

void
TSDFCudaContext::download (TSDFVolume& out)
{
  if (!impl_->has_result)
    DSS_THROW (InvalidInput, "pcl::dss::TSDFCudaContext::download", "nothing computed yet");
  detail::prepareTSDFVolume (impl_->grids, impl_->dims, impl_->opt, out);
  gpu::Context::DeviceGuard guard (impl_->context->device ());
  if (out.half)
    detail::tsdfCudaDownload (impl_->state, out.half_data.data (), out.half_data.size () * 2);
  else
    detail::tsdfCudaDownload (impl_->state, out.data.data (), out.data.size () * 4);
  impl_->context->synchronize ("pcl::dss::TSDFCudaContext::download");
}

const void*
TSDFCudaContext::deviceResultAsync () const
{
  if (!impl_->has_result)
    DSS_THROW (InvalidInput, "pcl::dss::TSDFCudaContext::deviceResult", "nothing computed yet");
  std::size_t bytes = 0;
  return detail::tsdfCudaResult (impl_->state, bytes);
}

const void*
TSDFCudaContext::deviceResult ()
{
  const void* result = deviceResultAsync ();
  synchronize ();
  return result;
}

std::size_t
TSDFCudaContext::resultBytes () const
{
  if (!impl_->has_result)
    return 0;
  std::size_t bytes = 0;
  detail::tsdfCudaResult (impl_->state, bytes);
  return bytes;
}

void
TSDFCudaContext::compute (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                          const TSDFOptions& opt, TSDFVolume& out)
{
  validateTSDFInput (frame, grids, dims, opt, "pcl::dss::TSDFCudaContext::compute");
  upload (frame);
  run (grids, dims, opt);
  download (out);
}

void
computeTSDFCuda (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                 const TSDFOptions& opt, TSDFVolume& out)
{
  TSDFCudaContext ctx;
  ctx.compute (frame, grids, dims, opt, out);
}

void
computeTSDFCuda (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                 const TSDFOptions& opt, TSDFVolume& out, TSDFWorkspace& workspace)
{
  std::shared_ptr<void>& slot = workspace.deviceContext ();
  if (!slot)
    slot = std::make_shared<TSDFCudaContext> ();
  static_cast<TSDFCudaContext*> (slot.get ())->compute (frame, grids, dims, opt, out);
}

} // namespace dss
} // namespace pcl
