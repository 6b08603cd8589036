/*
 * pcl_dss: the CPU backend (oneDNN primitives for Conv / Pool / InnerProduct when built with oneDNN, loops else).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/registry.h"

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
    dnnl_ = makeDnnlContext ();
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
    return layers::LayerRegistry::instance ().types (Device::CPU);
  }
  Layer::Ptr
  createLayer (const LayerSpec& s) override
  {
#ifdef _OPENMP
    omp_set_num_threads (threads_);
#endif
    return layers::LayerRegistry::instance ().createCpu (s, LayerArgs{dnnl_, &ws_});
  }
  std::size_t
  workspaceBytes () const override
  {
    return ws_.bytes ();
  }

private:
  int threads_ = 1;
  Workspace ws_;
  std::shared_ptr<DnnlContext> dnnl_; ///< null without oneDNN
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
