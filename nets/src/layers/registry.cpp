/*
 * pcl_dss: the registry of layer types.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layers/registry.h"
#include "layers/concat/concat.h"
#include "layers/conv/conv.h"
#include "layers/dropout/dropout.h"
#include "layers/inner_product/inner_product.h"
#include "layers/pool/pool.h"
#include "layers/relu/relu.h"
#include "layers/roi_pooling/roi_pooling.h"
#include "layers/smooth_l1_loss/smooth_l1_loss.h"
#include "layers/softmax_loss/softmax_loss.h"
#include "layers/split/split.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/backend.h>

namespace pcl {
namespace dss {
namespace layers {

#ifdef DSS_NETS_WITH_CUDA
#define DSS_CUDA_FACTORY(f) &f
#else
#define DSS_CUDA_FACTORY(f) nullptr
#endif

LayerRegistry::LayerRegistry ()
    : types_{
        {"Conv", &makeConvCpu, DSS_CUDA_FACTORY (makeConvCuda)},
        {"Pool", &makePoolCpu, DSS_CUDA_FACTORY (makePoolCuda)},
        {"ReLU", &makeReLUCpu, DSS_CUDA_FACTORY (makeReLUCuda)},
        {"InnerProduct", &makeInnerProductCpu, DSS_CUDA_FACTORY (makeInnerProductCuda)},
        {"Dropout", &makeDropoutCpu, DSS_CUDA_FACTORY (makeDropoutCuda)},
        {"Concat", &makeConcatCpu, DSS_CUDA_FACTORY (makeConcatCuda)},
        {"Split", &makeSplitCpu, DSS_CUDA_FACTORY (makeSplitCuda)},
        {"ROIPooling", &makeROIPoolingCpu, DSS_CUDA_FACTORY (makeROIPoolingCuda)},
        {"SoftmaxWithLoss", &makeSoftmaxWithLossCpu, DSS_CUDA_FACTORY (makeSoftmaxWithLossCuda)},
        {"SmoothL1Loss", &makeSmoothL1LossCpu, DSS_CUDA_FACTORY (makeSmoothL1LossCuda)},
    }
{}

#undef DSS_CUDA_FACTORY

const LayerRegistry&
LayerRegistry::instance ()
{
  static const LayerRegistry r;
  return r;
}

const LayerType*
LayerRegistry::find (const std::string& type) const
{
  for (const auto& t : types_)
    if (t.name == type)
      return &t;
  return nullptr;
}

std::vector<std::string>
LayerRegistry::types (Device device) const
{
  std::vector<std::string> r;
  for (const auto& t : types_)
    if (device == Device::CPU ? t.cpu != nullptr : t.cuda != nullptr)
      r.push_back (t.name);
  return r;
}

std::vector<std::string>
LayerRegistry::types () const
{
  std::vector<std::string> r;
  for (const auto& t : types_)
    r.push_back (t.name);
  return r;
}

namespace {
[[noreturn]] void
unknown (const char* where, const LayerSpec& spec)
{
  DSS_THROW (InvalidInput, where, "layer '" + spec.name + "': unknown type '" + spec.type + "'");
}
} // namespace

Layer::Ptr
LayerRegistry::createCpu (const LayerSpec& spec, const cpu::LayerArgs& args) const
{
  const LayerType* t = find (spec.type);
  if (!t || !t->cpu)
    unknown ("pcl::dss::CPUBackend::createLayer", spec);
  return t->cpu (spec, args);
}

Layer::Ptr
LayerRegistry::createCuda (const LayerSpec& spec, const cuda::LayerArgs& args) const
{
  const LayerType* t = find (spec.type);
  if (!t || !t->cuda)
    unknown ("pcl::dss::CUDABackend::createLayer", spec);
  return t->cuda (spec, args);
}

} // namespace layers

std::vector<std::string>
registeredLayerTypes ()
{
  return layers::LayerRegistry::instance ().types ();
}

bool
layerImplemented (const std::string& type, Device device)
{
  const layers::LayerType* t = layers::LayerRegistry::instance ().find (type);
  return t && (device == Device::CPU ? t->cpu != nullptr : t->cuda != nullptr);
}

} // namespace dss
} // namespace pcl
