/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/layer.h>
#include <pcl/dss/nets/tensor.h>

#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Makes the layers of a net for one device. A Net asks its backend for every layer of its spec. */
class Backend
{
public:
  /** \brief Shared pointer type. */
  using Ptr = std::shared_ptr<Backend>;
  /** \brief Shared pointer to const. */
  using ConstPtr = std::shared_ptr<const Backend>;

  virtual ~Backend () = default;

  /** \brief Where the layers keep their blobs. */
  virtual Device
  device () const = 0;
  /** \brief Storage dtype of activations (Float32 on the CPU; Float16/BFloat16 possible on CUDA). Parameters are
   *  always Float32 (master weights). */
  virtual DType
  storage () const = 0;
  /** \brief Human-readable name, e.g. "cpu-onednn (2 threads)" or "cpu-naive". */
  virtual std::string
  name () const = 0;
  /** \brief Create the layer for \a spec; throws InvalidInput "[...createLayer] layer 'x': unknown type 'T'" for
   *  a type this backend does not implement, or on bad parameters. */
  virtual Layer::Ptr
  createLayer (const LayerSpec& spec)
      = 0;
  /** \brief Layer types this backend implements. */
  virtual std::vector<std::string>
  layerTypes () const = 0;
  /** \brief Wait for queued device work (no-op on the CPU). */
  virtual void
  synchronize ()
  {}
  /** \brief Bytes of scratch memory the backend holds for its layers (shared workspaces). */
  virtual std::size_t
  workspaceBytes () const
  {
    return 0;
  }
};

/** \brief The CPU backend: oneDNN primitives (fp32) when the library is built with oneDNN (DSS_NETS_WITH_ONEDNN),
 *  else straightforward C++ loops. \a threads <= 0 uses every core (OpenMP). */
Backend::Ptr
makeCPUBackend (int threads = 0);

/** \brief True when makeCPUBackend uses oneDNN. */
bool
cpuBackendHasOneDNN ();

/** \brief Every layer type the backends create, in a fixed order: the one registry both backends draw their layers
 *  from (nets/src/layers/registry.cpp). Input, Data and Reshape are the Net's own and not listed. */
std::vector<std::string>
registeredLayerTypes ();

/** \brief True when \a type has an implementation on \a device in this build (CUDA ones only with CUDA). */
bool
layerImplemented (const std::string& type, Device device);

} // namespace dss
} // namespace pcl
