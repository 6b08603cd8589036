/*
 * pcl_dss: the CPU backend (oneDNN primitives for Conv / Pool / InnerProduct when built with oneDNN, loops else).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_layers.h"

#include <pcl/dss/nets/backend.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl {
namespace dss {
namespace cpu {
namespace {

class CPUBackend : public Backend
{
public:
  explicit CPUBackend (int threads)
  {
#ifdef _OPENMP
    threads_ = threads > 0 ? threads : omp_get_num_procs ();
    omp_set_num_threads (threads_);
#else
    threads_ = 1;
    (void)threads;
#endif
#ifdef DSS_NETS_WITH_ONEDNN
    dnnl_ = makeDnnlContext ();
#endif
  }
  Device
  device () const override
  {
    return Device::CPU;
  }
  DType
  storage () const override
  {
    return DType::Float32;
  }
  std::string
  name () const override
  {
#ifdef DSS_NETS_WITH_ONEDNN
    return "cpu-onednn (" + std::to_string (threads_) + " threads)";
#else
    return "cpu-naive (" + std::to_string (threads_) + " threads)";
#endif
  }
  std::vector<std::string>
  layerTypes () const override
  {
    return {"Conv", "Pool", "ReLU", "InnerProduct", "Dropout", "Concat", "Split", "ROIPooling", "SoftmaxWithLoss",
            "SmoothL1Loss"};
  }
  Layer::Ptr
  createLayer (const LayerSpec& s) override
  {
#ifdef _OPENMP
    omp_set_num_threads (threads_);
#endif
    const std::string& t = s.type;
#ifdef DSS_NETS_WITH_ONEDNN
    if (t == "Conv")
      return makeDnnlConv (s, dnnl_, &ws_);
    if (t == "Pool")
      return makeDnnlPool (s, dnnl_, &ws_);
    if (t == "InnerProduct")
      return makeDnnlInnerProduct (s, dnnl_, &ws_);
#else
    if (t == "Conv")
      return makeNaiveConv (s);
    if (t == "Pool")
      return makeNaivePool (s);
    if (t == "InnerProduct")
      return makeNaiveInnerProduct (s);
#endif
    if (t == "ReLU")
      return makeReLU (s);
    if (t == "Dropout")
      return makeDropout (s);
    if (t == "Concat")
      return makeConcat (s);
    if (t == "Split")
      return makeSplit (s);
    if (t == "ROIPooling")
      return makeROIPooling (s);
    if (t == "SoftmaxWithLoss")
      return makeSoftmaxWithLoss (s);
    if (t == "SmoothL1Loss")
      return makeSmoothL1Loss (s);
    DSS_THROW (InvalidInput, "pcl::dss::CPUBackend::createLayer", "layer '" + s.name + "': unknown type '" + t + "'");
  }
  std::size_t
  workspaceBytes () const override
  {
    return ws_.bytes ();
  }

private:
  int threads_ = 1;
  Workspace ws_;
#ifdef DSS_NETS_WITH_ONEDNN
  std::shared_ptr<DnnlContext> dnnl_;
#endif
};

} // namespace
} // namespace cpu

Backend::Ptr
makeCPUBackend (int threads)
{
  return std::make_shared<cpu::CPUBackend> (threads);
}

bool
cpuBackendHasOneDNN ()
{
#ifdef DSS_NETS_WITH_ONEDNN
  return true;
#else
  return false;
#endif
}

} // namespace dss
} // namespace pcl
