/*
 * pcl_dss: helpers shared by the weights / solver / spec tests (nets-io).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/weights.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace test {

/** \brief A tiny trainable 3D net: conv(3^3, relu) -> pool -> ip -> [dropout] -> ip -> softmax loss. */
inline nlohmann::json
tinySpec (int conv_out = 4, int classes = 3, bool dropout = true, int batch = 4)
{
  using nlohmann::json;
  json layers = json::array ();
  layers.push_back ({{"name", "data"}, {"type", "Input"}, {"tops", {"data"}},
                     {"params", {{"shape", {batch, 2, 6, 6, 6}}}}});
  layers.push_back ({{"name", "label"}, {"type", "Input"}, {"tops", {"label"}}, {"params", {{"shape", {batch}}}}});
  layers.push_back ({{"name", "conv1"}, {"type", "Conv"}, {"bottoms", {"data"}}, {"tops", {"conv1"}},
                     {"params", {{"num_output", conv_out}, {"kernel", {3, 3, 3}}, {"pad", 1}, {"relu", true}}}});
  layers.push_back ({{"name", "pool1"}, {"type", "Pool"}, {"bottoms", {"conv1"}}, {"tops", {"pool1"}},
                     {"params", {{"kernel", 2}}}});
  layers.push_back ({{"name", "fc1"}, {"type", "InnerProduct"}, {"bottoms", {"pool1"}}, {"tops", {"fc1"}},
                     {"params", {{"num_output", 8}, {"relu", true}}}});
  std::string feat = "fc1";
  if (dropout) {
    layers.push_back ({{"name", "drop1"}, {"type", "Dropout"}, {"bottoms", {"fc1"}}, {"tops", {"drop1"}},
                       {"params", {{"ratio", 0.5}}}});
    feat = "drop1";
  }
  layers.push_back ({{"name", "fc2"}, {"type", "InnerProduct"}, {"bottoms", {feat}}, {"tops", {"fc2"}},
                     {"params", {{"num_output", classes}}}});
  layers.push_back ({{"name", "loss"}, {"type", "SoftmaxWithLoss"}, {"bottoms", {"fc2", "label"}},
                     {"tops", {"loss"}}});
  return {{"name", "tiny"}, {"layers", layers}};
}

/** \brief The tiny net on the CPU backend (one thread, so results are reproducible). */
inline Net::Ptr
makeTinyNet (std::uint64_t seed, Phase phase = Phase::Train, int conv_out = 4, bool dropout = true)
{
  return std::make_shared<Net> (tinySpec (conv_out, 3, dropout), makeCPUBackend (1), phase, seed);
}

/** \brief Fill every Input of \a net with values from \a rng (labels: integers in [0, classes)). */
inline void
fillInputs (Net& net, std::mt19937_64& rng, int classes = 3)
{
  std::uniform_real_distribution<float> u (-1.f, 1.f);
  std::uniform_int_distribution<int> c (0, classes - 1);
  for (const auto& name : net.inputNames ()) {
    Tensor& t = net.blob (name).data;
    std::vector<float> v (static_cast<std::size_t> (t.numel ()));
    for (auto& x : v)
      x = name == "label" ? static_cast<float> (c (rng)) : u (rng);
    t.copyFrom (Tensor::fromVector (t.shape (), v));
  }
}

/** \brief The bytes of a file. */
inline std::vector<std::uint8_t>
slurp (const std::filesystem::path& p)
{
  std::ifstream in (p, std::ios::binary);
  return std::vector<std::uint8_t> ((std::istreambuf_iterator<char> (in)), std::istreambuf_iterator<char> ());
}

/** \brief Write bytes to a file (test fixtures only; not atomic). */
inline void
spit (const std::filesystem::path& p, const std::vector<std::uint8_t>& b)
{
  std::ofstream out (p, std::ios::binary);
  out.write (reinterpret_cast<const char*> (b.data ()), static_cast<std::streamsize> (b.size ()));
}

/** \brief True when both tensors hold exactly the same bits (after moving to the host). */
inline bool
bitEqual (const Tensor& a, const Tensor& b)
{
  if (a.shape () != b.shape () || a.dtype () != b.dtype ())
    return false;
  const Tensor ha = a.to (Device::CPU), hb = b.to (Device::CPU);
  return a.bytes () == 0 || std::memcmp (ha.raw (), hb.raw (), a.bytes ()) == 0;
}

/** \brief Names of the files in \a dir. */
inline std::vector<std::string>
listDir (const std::filesystem::path& dir)
{
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator (dir))
    out.push_back (e.path ().filename ().string ());
  return out;
}

} // namespace test
} // namespace dss
} // namespace pcl
