/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/layer.h>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief A network built from a JSON spec on a Backend (format: docs/nets.md).
 *
 * \code{.json}
 * { "name": "tiny",
 *   "layers": [
 *     {"name": "data",  "type": "Input", "tops": ["data"],  "params": {"shape": [2, 3, 8, 8, 8]}},
 *     {"name": "label", "type": "Input", "tops": ["label"], "params": {"shape": [2]}},
 *     {"name": "conv1", "type": "Conv", "bottoms": ["data"], "tops": ["conv1"],
 *      "params": {"num_output": 8, "kernel": [3, 3, 3], "pad": 1, "relu": true}},
 *     {"name": "pool1", "type": "Pool", "bottoms": ["conv1"], "tops": ["pool1"], "params": {"kernel": 2}},
 *     {"name": "fc",    "type": "InnerProduct", "bottoms": ["pool1"], "tops": ["fc"], "params": {"num_output": 4}},
 *     {"name": "loss",  "type": "SoftmaxWithLoss", "bottoms": ["fc", "label"], "tops": ["loss"]} ] }
 * \endcode
 *
 * Every blob is produced by exactly one layer (no in-place layers; Conv/InnerProduct fuse "relu": true instead).
 * The layers are topologically sorted; a cycle, an unknown type, a missing bottom, a duplicate top or a shape that
 * does not fit throws InvalidInput naming the layer. A blob read by several layers gets an automatic "Split" layer
 * (named "<blob>_split", tops "<blob>_split_<i>") so that backward sums the gradients. In Phase::Test no diffs are
 * allocated and activations whose last consumer has run share storage (a static plan made at reshape()), so after
 * forward() only inputs, outputs and keepBlobs() hold valid values. One net runs on one thread at a time.
 */
class Net
{
public:
  /** \brief Shared pointer type. */
  using Ptr = std::shared_ptr<Net>;
  /** \brief Shared pointer to const. */
  using ConstPtr = std::shared_ptr<const Net>;

  /** \brief Memory held by the net, in bytes. */
  struct MemoryReport
  {
    /** \brief Storage of activation data (after sharing). */
    std::size_t activations = 0;
    /** \brief Storage of activation diffs. */
    std::size_t activation_diffs = 0;
    /** \brief Parameter values and gradients. */
    std::size_t params = 0;
    /** \brief Layer and backend workspaces (reordered weights, scratch). */
    std::size_t workspace = 0;
    /** \brief Sum of the above. */
    std::size_t
    total () const
    {
      return activations + activation_diffs + params + workspace;
    }
    /** \brief One line, in MiB. */
    std::string
    toString () const;
  };

  /** \brief Build from a parsed spec on \a backend in \a phase, infer all shapes (reshape()) and fill the weights
   *  with initWeights(\a seed). */
  Net (const nlohmann::json& spec, Backend::Ptr backend, Phase phase = Phase::Test, std::uint64_t seed = 1);

  /** \brief Read a spec file (IOError naming the file when it is missing or not JSON) and build it. */
  static Ptr
  fromFile (const std::string& path, Backend::Ptr backend, Phase phase = Phase::Test, std::uint64_t seed = 1);

  /** \brief The spec's "name" ("" when absent). */
  const std::string&
  name () const
  {
    return name_;
  }
  /** \brief The backend. */
  Backend&
  backend () const
  {
    return *backend_;
  }
  /** \brief Current phase. */
  Phase
  phase () const
  {
    return phase_;
  }
  /** \brief Switch phase (re-plans memory: diffs allocated for Train, freed for Test). */
  void
  setPhase (Phase p);

  /** \brief Resize an input blob (an Input layer's top) and re-infer every shape. */
  void
  reshapeInput (const std::string& input, const Shape& shape);
  /** \brief Resize several input blobs at once (inputs whose batch sizes must agree) and re-infer every shape; on
   *  an error the net is left as it was. */
  void
  reshapeInputs (const std::map<std::string, Shape>& shapes);
  /** \brief Re-infer every shape from the current input shapes and re-plan memory. */
  void
  reshape ();
  /** \brief In Phase::Test, keep these blobs' values after forward() (by default only inputs and outputs keep
   *  theirs; other activations share storage once consumed). Re-plans memory. */
  void
  keepBlobs (const std::vector<std::string>& names);

  /** \brief Run every layer forward; returns the weighted sum of the loss layers' losses (0 without any). */
  float
  forward ();
  /** \brief Run every layer backward (loss top diffs set to their loss_weight), accumulating parameter gradients.
   *  Throws InvalidInput in Phase::Test. */
  void
  backward ();
  /** \brief Zero every parameter gradient. */
  void
  zeroParamDiffs ();
  /** \brief Fill weights with He-normal (std sqrt(2 / fan_in)) from \a seed and biases with 0; a layer's
   *  "weight_std" / "bias_value" params override. Also seeds the Dropout layers. */
  void
  initWeights (std::uint64_t seed);

  /** \brief True when a blob of that name exists. */
  bool
  hasBlob (const std::string& name) const;
  /** \brief The blob of that name (InvalidInput when there is none). */
  Blob&
  blob (const std::string& name);
  /** \brief The blob of that name (InvalidInput when there is none). */
  const Blob&
  blob (const std::string& name) const;
  /** \brief Names of the Input layers' tops, in spec order. */
  const std::vector<std::string>&
  inputNames () const
  {
    return inputs_;
  }
  /** \brief Names of the blobs no layer consumes (the results), in execution order. */
  const std::vector<std::string>&
  outputNames () const
  {
    return outputs_;
  }
  /** \brief Names of all activation blobs, in execution order. */
  std::vector<std::string>
  blobNames () const;
  /** \brief The layers in execution (topological) order. */
  const std::vector<Layer::Ptr>&
  layers () const
  {
    return layers_;
  }
  /** \brief The layer of that name (InvalidInput when there is none). */
  Layer&
  layer (const std::string& name) const;
  /** \brief Every parameter by blob name ("conv1.weight", "conv1.bias", ...). */
  std::map<std::string, Param>
  params () const;
  /** \brief Forward FLOPs of the whole net for the current shapes (sum of Layer::flops()). */
  double
  flops () const;
  /** \brief Memory held now. */
  MemoryReport
  memory () const;

private:
  struct Node
  {
    Layer::Ptr layer;
    std::vector<Blob*> bottoms, tops;
    std::vector<bool> propagate;
    float loss_weight = 0.f;
    bool input = false;
    bool run_backward = false;
  };
  void
  build (const nlohmann::json& spec);
  void
  planMemory ();

  std::string name_;
  Backend::Ptr backend_;
  Phase phase_ = Phase::Test;
  std::vector<Layer::Ptr> layers_;
  std::vector<Node> nodes_;
  std::map<std::string, Blob::Ptr> blobs_;
  std::vector<std::string> order_;
  std::vector<std::string> inputs_, outputs_;
  std::vector<std::string> keep_;
};

} // namespace dss
} // namespace pcl
