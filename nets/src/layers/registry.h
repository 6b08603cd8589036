/*
 * pcl_dss: the registry of layer types: type name -> implementation per device, the one table both
 * backends create their layers from (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "layers/layer_args.h"

#include <pcl/dss/nets/layer.h>
#include <pcl/dss/nets/tensor.h>

#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace layers {

/** \brief A layer type: its name and its factory on each device (null where this build has no implementation). */
struct LayerType
{
  std::string name;
  Layer::Ptr (*cpu) (const LayerSpec&, const cpu::LayerArgs&) = nullptr;
  Layer::Ptr (*cuda) (const LayerSpec&, const cuda::LayerArgs&) = nullptr;
};

/** \brief Every layer type of pcl_dss_nets (Input, Data and Reshape are the Net's own), filled once from the layer
 * folders (layers/<type>/). A new layer adds its row in registry.cpp. */
class LayerRegistry
{
public:
  /** \brief The registry. */
  static const LayerRegistry&
  instance ();
  /** \brief The type named \a type, or nullptr. */
  const LayerType*
  find (const std::string& type) const;
  /** \brief The types with an implementation on \a device, in registration order. */
  std::vector<std::string>
  types (Device device) const;
  /** \brief Every registered type, in registration order. */
  std::vector<std::string>
  types () const;
  /** \brief The CPU layer of \a spec. \throw InvalidInput "[pcl::dss::CPUBackend::createLayer] layer 'x': unknown
   * type 'T'" when no CPU implementation is registered under spec.type. */
  Layer::Ptr
  createCpu (const LayerSpec& spec, const cpu::LayerArgs& args) const;
  /** \brief The CUDA layer of \a spec (the same error, from CUDABackend::createLayer). */
  Layer::Ptr
  createCuda (const LayerSpec& spec, const cuda::LayerArgs& args) const;

private:
  LayerRegistry ();
  std::vector<LayerType> types_;
};

} // namespace layers
} // namespace dss
} // namespace pcl
