/*
 * pcl_dss: the CUDA backend (pcl/dss/nets/cuda_backend.h) against the CPU backend, layer by layer, forward
 * and backward, in float32 (relative error < 1e-5), float16 and bfloat16 (< 1e-2); whole nets are in
 * test_cuda_net.cpp. Every GPU test skips cleanly without a GPU.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/gpu/context.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/net.h>

#include <cuda_runtime_api.h>
#include <gtest/gtest.h>

#include "cuda_test_utils.h"
#include "dss_test_utils.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace pcl::dss;

namespace {

using namespace pcl::dss::test;

std::int64_t
numel (const Shape& s)
{
  std::int64_t n = 1;
  for (auto d : s)
    n *= d;
  return n;
}

struct Case
{
  LayerSpec spec;
  std::vector<Shape> shapes;
  std::vector<Vecf> bottoms; ///< empty entries are filled with N(0, 1)
  std::vector<bool> pd;      ///< propagate_down per bottom
};

struct Result
{
  std::vector<Vecf> tops, bottom_diffs, param_diffs;
};

/** Run one layer of \a c on \a be: forward, then backward with \a top_diffs (loss tops get 0.75). Inputs are
 * converted to the backend's storage dtype and device; on the GPU the outputs are poisoned with NaN first so
 * an unwritten element fails the comparison. */
Result
runLayer (Backend& be, const Case& c, const std::vector<Vecf>& params, const std::vector<Vecf>& top_diffs,
          Phase phase = Phase::Train)
{
  Result r;
  Layer::Ptr layer = be.createLayer (c.spec);
  layer->setPhase (phase);
  const bool gpu = be.device () == Device::CUDA;
  std::vector<Blob> bl (c.shapes.size ());
  std::vector<Blob*> bottom;
  for (std::size_t i = 0; i < bl.size (); ++i) {
    bl[i].name = "b" + std::to_string (i);
    bl[i].data = Tensor::fromVector (c.shapes[i], c.bottoms[i]).to (be.device ()).cast (be.storage ());
    bl[i].diff = Tensor (c.shapes[i], be.storage (), be.device ());
    bl[i].diff.fill (12345.f); // must be overwritten where propagated
    bottom.push_back (&bl[i]);
  }
  std::vector<Blob> tl (c.spec.tops.size ());
  std::vector<Blob*> top;
  for (auto& t : tl)
    top.push_back (&t);
  layer->reshape (bottom, top);
  auto ps = layer->params ();
  EXPECT_EQ (ps.size (), params.size ());
  for (std::size_t i = 0; i < ps.size () && i < params.size (); ++i) {
    ps[i].blob->data.copyFrom (Tensor::fromVector (ps[i].blob->data.shape (), params[i]));
    ps[i].blob->diff.zero ();
  }
  if (gpu)
    for (auto* t : top)
      t->data.fill (std::numeric_limits<float>::quiet_NaN ());
  layer->forward (bottom, top);
  for (auto* t : top)
    r.tops.push_back (t->data.toVector ());
  if (top_diffs.empty ())
    return r;
  for (std::size_t t = 0; t < top.size (); ++t) {
    top[t]->diff = Tensor (top[t]->data.shape (), top[t]->data.dtype (), top[t]->data.device ());
    if (layer->isLoss ())
      top[t]->diff.fill (0.75f);
    else
      top[t]->diff.copyFrom (Tensor::fromVector (top[t]->data.shape (), top_diffs[t]));
  }
  layer->backward (top, c.pd, bottom);
  for (std::size_t i = 0; i < bl.size (); ++i)
    r.bottom_diffs.push_back (c.pd[i] ? bl[i].diff.toVector () : Vecf ());
  for (auto& p : ps)
    r.param_diffs.push_back (p.blob->diff.toVector ());
  return r;
}

class CudaLayers : public ::testing::TestWithParam<DType>
{
protected:
  void
  SetUp () override
  {
    DSS_SKIP_WITHOUT_GPU ();
    gpu_ = makeCUDABackend (GetParam ());
    cpu_ = makeCPUBackend (0);
  }

  /** GPU vs CPU for \a c with random parameters and top diffs (both quantized to the storage dtype). */
  void
  check (Case c, bool backward = true, Phase phase = Phase::Train)
  {
    SCOPED_TRACE (c.spec.name + " (" + c.spec.type + ") " + toString (GetParam ()));
    const DType st = GetParam ();
    for (std::size_t i = 0; i < c.shapes.size (); ++i) {
      if (i >= c.bottoms.size ())
        c.bottoms.emplace_back ();
      if (c.bottoms[i].empty ())
        c.bottoms[i] = randn (rng_, static_cast<std::size_t> (numel (c.shapes[i])));
      c.bottoms[i] = quantize (c.bottoms[i], st);
    }
    if (c.pd.empty ())
      c.pd.assign (c.shapes.size (), true);
    // parameter shapes from a throw-away CPU layer
    std::vector<Vecf> params;
    {
      Layer::Ptr l = cpu_->createLayer (c.spec);
      std::vector<Blob> bl (c.shapes.size ()), tl (c.spec.tops.size ());
      std::vector<Blob*> b, t;
      for (std::size_t i = 0; i < bl.size (); ++i) {
        bl[i].data = Tensor::fromVector (c.shapes[i], c.bottoms[i]);
        b.push_back (&bl[i]);
      }
      for (auto& x : tl)
        t.push_back (&x);
      l->reshape (b, t);
      for (auto& p : l->params ())
        params.push_back (quantize (randn (rng_, static_cast<std::size_t> (p.blob->data.numel ()), 0.3f), st));
      top_shapes_.clear ();
      for (auto* x : t)
        top_shapes_.push_back (x->data.shape ());
    }
    std::vector<Vecf> tdiff;
    if (backward)
      for (const auto& s : top_shapes_)
        tdiff.push_back (quantize (randn (rng_, static_cast<std::size_t> (numel (s))), st));
    const Result want = runLayer (*cpu_, c, params, tdiff, phase);
    const Result got = runLayer (*gpu_, c, params, tdiff, phase);
    const double tol = tolFor (st);
    ASSERT_EQ (got.tops.size (), want.tops.size ());
    for (std::size_t t = 0; t < want.tops.size (); ++t)
      EXPECT_LT (relError (got.tops[t], want.tops[t]), tol) << "forward top " << t;
    if (!backward)
      return;
    for (std::size_t i = 0; i < want.bottom_diffs.size (); ++i)
      if (c.pd[i]) {
        EXPECT_LT (relError (got.bottom_diffs[i], want.bottom_diffs[i]), tol) << "bottom diff " << i;
      }
    ASSERT_EQ (got.param_diffs.size (), want.param_diffs.size ());
    for (std::size_t i = 0; i < want.param_diffs.size (); ++i)
      EXPECT_LT (relError (got.param_diffs[i], want.param_diffs[i]), tol) << "param diff " << i;
  }

  static LayerSpec
  spec (const std::string& name, const std::string& type, int bottoms, int tops, nlohmann::json params)
  {
    LayerSpec s;
    s.name = name;
    s.type = type;
    for (int i = 0; i < bottoms; ++i)
      s.bottoms.push_back ("b" + std::to_string (i));
    for (int i = 0; i < tops; ++i)
      s.tops.push_back ("t" + std::to_string (i));
    s.params = std::move (params);
    return s;
  }

  Backend::Ptr gpu_, cpu_;
  std::mt19937_64 rng_{pcl::dss::test::testSeed ()};
  std::vector<Shape> top_shapes_;
};

TEST_P (CudaLayers, Conv3dBiasReluPad1)
{
  check ({spec ("c", "Conv", 1, 1, {{"num_output", 8}, {"kernel", {3, 3, 3}}, {"pad", 1}, {"relu", true}}),
          {{2, 3, 9, 8, 7}},
          {},
          {}});
}

TEST_P (CudaLayers, Conv3dStride2Kernel5NoRelu)
{
  check ({spec ("c", "Conv", 1, 1, {{"num_output", 6}, {"kernel", {5, 5, 5}}, {"pad", 2}, {"stride", 2}}),
          {{1, 4, 11, 10, 9}},
          {},
          {}});
}

TEST_P (CudaLayers, Conv3dNoBiasAnisotropic)
{
  check ({spec ("c", "Conv", 1, 1,
                {{"num_output", 5}, {"kernel", {2, 3, 1}}, {"pad", {1, 0, 0}}, {"stride", {1, 2, 1}}, {"bias", false}}),
          {{2, 3, 6, 7, 5}},
          {},
          {}});
}

TEST_P (CudaLayers, Conv3dPointwise)
{
  check ({spec ("c", "Conv", 1, 1, {{"num_output", 16}, {"kernel", {1, 1, 1}}, {"relu", true}}),
          {{1, 8, 6, 6, 6}},
          {},
          {}});
}

TEST_P (CudaLayers, Conv2dRelu)
{
  check ({spec ("c", "Conv", 1, 1, {{"num_output", 8}, {"kernel", {3, 3}}, {"pad", 1}, {"relu", true}}),
          {{2, 3, 12, 10}},
          {},
          {}});
}

TEST_P (CudaLayers, Conv2dFirstLayerNoBottomGrad)
{
  Case c{
      spec ("c", "Conv", 1, 1, {{"num_output", 4}, {"kernel", {5, 5}}, {"stride", 2}}), {{1, 2, 13, 11}}, {}, {false}};
  check (c);
}

TEST_P (CudaLayers, ConvBothLayouts)
{
  // the NCDHW path and the channels-last path (transposes, channel padding of C and K) each against the CPU
  for (gpu::ConvLayout layout : {gpu::ConvLayout::CHANNELS_FIRST, gpu::ConvLayout::CHANNELS_LAST}) {
    SCOPED_TRACE (layout == gpu::ConvLayout::CHANNELS_LAST ? "ndhwc" : "ncdhw");
    gpu::ContextOptions o;
    o.conv.layout = layout;
    gpu_ = makeCUDABackend (GetParam (), gpu::Context::create (o));
    check ({spec ("c", "Conv", 1, 1, {{"num_output", 10}, {"kernel", {3, 2, 3}}, {"pad", 1}, {"relu", true}}),
            {{2, 5, 7, 6, 5}},
            {},
            {}});
    check ({spec ("c", "Conv", 1, 1, {{"num_output", 3}, {"kernel", {3, 3}}, {"stride", 2}, {"pad", {0, 1}}}),
            {{3, 9, 9, 8}},
            {},
            {}});
  }
}

TEST_P (CudaLayers, ConvTapFolding)
{
  // few input channels on the channels-last path: the last one or two kernel axes folded into the channels
  for (int level : {1, 2}) {
    SCOPED_TRACE ("fold level " + std::to_string (level));
    gpu::ContextOptions o;
    o.conv.layout = gpu::ConvLayout::CHANNELS_LAST;
    o.conv.fold_level = level;
    gpu_ = makeCUDABackend (GetParam (), gpu::Context::create (o));
    check (
        {spec ("c", "Conv", 1, 1,
               {{"num_output", 7}, {"kernel", {3, 4, 5}}, {"pad", {1, 2, 2}}, {"stride", {2, 1, 1}}, {"relu", true}}),
         {{2, 3, 7, 9, 8}},
         {},
         {}});
    check ({spec ("c", "Conv", 1, 1, {{"num_output", 16}, {"kernel", 5}, {"pad", 2}}), {{1, 1, 6, 7, 9}}, {}, {}});
  }
}

TEST_P (CudaLayers, Pool3dKernel2Stride2)
{
  check ({spec ("p", "Pool", 1, 1, {{"kernel", 2}, {"stride", 2}}), {{2, 3, 8, 7, 6}}, {}, {}});
}

TEST_P (CudaLayers, Pool3dOverlappingPadded)
{
  // the RPN's pool3: kernel 2, stride 1, pad 1
  check ({spec ("p", "Pool", 1, 1, {{"kernel", 2}, {"stride", 1}, {"pad", 1}}), {{1, 4, 5, 6, 4}}, {}, {}});
}

TEST_P (CudaLayers, Pool2dKernel3Stride2Pad1)
{
  check ({spec ("p", "Pool", 1, 1, {{"kernel", {3, 3}}, {"stride", 2}, {"pad", 1}}), {{2, 3, 11, 9}}, {}, {}});
}

TEST_P (CudaLayers, ReLU)
{
  check ({spec ("r", "ReLU", 1, 1, nlohmann::json::object ()), {{3, 5, 7, 2}}, {}, {}});
}

TEST_P (CudaLayers, LeakyReLU)
{
  check ({spec ("r", "ReLU", 1, 1, {{"negative_slope", 0.1}}), {{4, 33}}, {}, {}});
}

TEST_P (CudaLayers, InnerProductRelu)
{
  check ({spec ("f", "InnerProduct", 1, 1, {{"num_output", 37}, {"relu", true}}), {{5, 3, 4, 2, 3}}, {}, {}});
}

TEST_P (CudaLayers, InnerProductNoBias)
{
  check ({spec ("f", "InnerProduct", 1, 1, {{"num_output", 20}, {"bias", false}}), {{7, 129}}, {}, {}});
}

TEST_P (CudaLayers, ConcatChannels)
{
  check (
      {spec ("c", "Concat", 3, 1, {{"axis", 1}}), {{2, 3, 4, 5}, {2, 1, 4, 5}, {2, 6, 4, 5}}, {}, {true, false, true}});
}

TEST_P (CudaLayers, ConcatInnerAxis)
{
  check ({spec ("c", "Concat", 2, 1, {{"axis", -1}}), {{3, 2, 7}, {3, 2, 5}}, {}, {}});
}

TEST_P (CudaLayers, Split)
{
  check ({spec ("s", "Split", 1, 3, nlohmann::json::object ()), {{2, 3, 4}}, {}, {}});
}

TEST_P (CudaLayers, DropoutTestPhaseIsIdentity)
{
  check ({spec ("d", "Dropout", 1, 1, {{"ratio", 0.5}}), {{4, 50}}, {}, {}}, true, Phase::Test);
}

TEST_P (CudaLayers, ROIPooling)
{
  // features [2, 3, 12, 16]; boxes in input pixels at scale 1/4 (some partly outside, one degenerate)
  std::uniform_real_distribution<float> u (-8.f, 72.f);
  const std::int64_t R = 9;
  Vecf rois;
  for (std::int64_t r = 0; r < R; ++r) {
    float x1 = u (rng_), y1 = u (rng_) * 0.75f, x2 = u (rng_), y2 = u (rng_) * 0.75f;
    if (x2 < x1)
      std::swap (x1, x2);
    if (y2 < y1)
      std::swap (y1, y2);
    if (r == 0)
      x2 = x1, y2 = y1; // a single cell
    // whole pixels: fp16 / bf16 storage keeps them exact
    rois.insert (rois.end (),
                 {static_cast<float> (r % 2), std::round (x1), std::round (y1), std::round (x2), std::round (y2)});
  }
  check ({spec ("roi", "ROIPooling", 2, 1, {{"pooled_h", 3}, {"pooled_w", 4}, {"spatial_scale", 0.25}}),
          {{2, 3, 12, 16}, {R, 5}},
          {{}, rois},
          {true, false}});
}

TEST_P (CudaLayers, SoftmaxWithLossWeightedIgnore)
{
  const Shape s{2, 5, 3, 4, 2}; // N, C, spatial
  const std::int64_t n = 2 * 3 * 4 * 2;
  std::uniform_int_distribution<int> lab (-1, 4);
  std::uniform_real_distribution<float> w (0.f, 2.f);
  Vecf labels (static_cast<std::size_t> (n)), weights (static_cast<std::size_t> (n));
  for (auto& l : labels)
    l = static_cast<float> (lab (rng_));
  for (auto& x : weights)
    x = std::round (w (rng_) * 8.f) / 8.f;
  for (const char* norm : {"valid", "batch", "weights", "none"}) {
    check ({spec ("l", "SoftmaxWithLoss", 3, 2, {{"normalization", norm}}),
            {s, {2, 3, 4, 2}, {2, 3, 4, 2}},
            {{}, labels, weights},
            {true, false, false}});
  }
}

TEST_P (CudaLayers, SoftmaxWithLossClassesLast)
{
  // axis 2 of [3, 4, 6]: outer 12, 6 classes, no weights, custom ignore label
  std::uniform_int_distribution<int> lab (0, 6);
  Vecf labels (12);
  for (auto& l : labels) {
    l = static_cast<float> (lab (rng_));
    if (l == 6.f)
      l = 255.f;
  }
  check ({spec ("l", "SoftmaxWithLoss", 2, 1, {{"axis", 2}, {"ignore_label", 255}}),
          {{3, 4, 6}, {3, 4}},
          {{}, labels},
          {true, false}});
}

TEST_P (CudaLayers, SmoothL1LossWeighted)
{
  const Shape s{4, 6, 3, 2, 2};
  std::uniform_real_distribution<float> w (0.f, 1.f);
  Vecf weights (static_cast<std::size_t> (numel (s)));
  for (auto& x : weights)
    x = w (rng_) < 0.4f ? 0.f : std::round (w (rng_) * 4.f) / 4.f;
  for (const char* norm : {"batch", "valid", "weights", "none"})
    check ({spec ("l", "SmoothL1Loss", 3, 1, {{"sigma", 3.0}, {"normalization", norm}}),
            {s, s, s},
            {{}, {}, weights},
            {true, true, false}});
}

INSTANTIATE_TEST_SUITE_P (Storage, CudaLayers, ::testing::Values (DType::Float32, DType::Float16, DType::BFloat16),
                          [] (const ::testing::TestParamInfo<DType>& i) { return std::string (toString (i.param)); });

// ---------------------------------------------------------------------------------------------------------------
class CudaBackendMisc : public ::testing::Test
{
protected:
  void
  SetUp () override
  {
    DSS_SKIP_WITHOUT_GPU ();
  }
};

TEST_F (CudaBackendMisc, DescribesItself)
{
  auto be = makeCUDABackend (DType::BFloat16);
  EXPECT_EQ (be->device (), Device::CUDA);
  EXPECT_EQ (be->storage (), DType::BFloat16);
  EXPECT_NE (be->name ().find ("bfloat16"), std::string::npos);
  const auto types = be->layerTypes ();
  for (const char* t :
       {"Conv", "Pool", "ReLU", "InnerProduct", "Dropout", "Concat", "ROIPooling", "SoftmaxWithLoss", "SmoothL1Loss"})
    EXPECT_NE (std::find (types.begin (), types.end (), t), types.end ()) << t;
  LayerSpec s;
  s.name = "x";
  s.type = "Bogus";
  EXPECT_THROW (be->createLayer (s), InvalidInput);
  gpu::ContextOptions no_device;
  no_device.device = 1000;
  EXPECT_THROW (makeCUDABackend (DType::Float32, gpu::Context::create (no_device)), InvalidInput);
}

TEST_F (CudaBackendMisc, DropoutTrainMaskIsConsistent)
{
  for (DType st : {DType::Float32, DType::Float16}) {
    auto be = makeCUDABackend (st);
    LayerSpec s;
    s.name = "d";
    s.type = "Dropout";
    s.bottoms = {"x"};
    s.tops = {"y"};
    const float ratio = 0.3f;
    s.params = {{"ratio", ratio}};
    auto layer = be->createLayer (s);
    layer->setPhase (Phase::Train);
    layer->setSeed (7);
    const std::int64_t n = 20000;
    std::mt19937_64 rng (pcl::dss::test::testSeed ());
    std::uniform_real_distribution<float> u (0.5f, 2.f);
    Vecf x (n), dy (n);
    for (auto& v : x)
      v = u (rng);
    for (auto& v : dy)
      v = u (rng);
    x = quantize (x, st);
    dy = quantize (dy, st);
    Blob b, t;
    b.data = Tensor::fromVector ({n}, x).to (Device::CUDA).cast (st);
    b.diff = Tensor ({n}, st, Device::CUDA);
    std::vector<Blob*> bottom{&b}, top{&t};
    layer->reshape (bottom, top);
    layer->forward (bottom, top);
    const Vecf y = t.data.toVector ();
    t.diff = Tensor::fromVector ({n}, dy).to (Device::CUDA).cast (st);
    layer->backward (top, {true}, bottom);
    const Vecf dx = b.diff.toVector ();
    std::int64_t kept = 0;
    const float scale = 1.f / (1.f - ratio);
    const float tol = st == DType::Float32 ? 1e-6f : 2e-3f;
    for (std::int64_t i = 0; i < n; ++i) {
      const bool keep = y[i] != 0.f;
      kept += keep;
      ASSERT_NEAR (y[i], keep ? x[i] * scale : 0.f, tol * 4.f) << i;
      ASSERT_NEAR (dx[i], keep ? dy[i] * scale : 0.f, tol * 4.f) << i; // same mask in backward
    }
    // binomial: mean 14000, sd ~65
    EXPECT_NEAR (static_cast<double> (kept), n * (1.0 - ratio), 5 * std::sqrt (n * ratio * (1 - ratio)));
    // a second call draws a different mask; the saved state replays it
    const nlohmann::json saved = layer->state ();
    layer->forward (bottom, top);
    const Vecf y2 = t.data.toVector ();
    EXPECT_NE (y2, y);
    layer->setState (saved);
    layer->forward (bottom, top);
    EXPECT_EQ (t.data.toVector (), y2);
    EXPECT_THROW (layer->setState (nlohmann::json{{"rng", "x"}}), InvalidInput);
  }
}

TEST_F (CudaBackendMisc, BadLabelsWeightsAndBoxesThrow)
{
  auto be = makeCUDABackend (DType::Float32);
  auto run = [&] (const std::string& type, std::vector<Shape> shapes, std::vector<Vecf> values, nlohmann::json p) {
    LayerSpec s;
    s.name = "l";
    s.type = type;
    s.params = std::move (p);
    for (std::size_t i = 0; i < shapes.size (); ++i)
      s.bottoms.push_back ("b" + std::to_string (i));
    s.tops = {"t"};
    auto layer = be->createLayer (s);
    std::vector<Blob> bl (shapes.size ());
    std::vector<Blob*> bottom;
    for (std::size_t i = 0; i < shapes.size (); ++i) {
      bl[i].data = Tensor::fromVector (shapes[i], values[i]).to (Device::CUDA);
      bottom.push_back (&bl[i]);
    }
    Blob t;
    std::vector<Blob*> top{&t};
    layer->reshape (bottom, top);
    layer->forward (bottom, top);
  };
  const Vecf scores (12, 0.5f);
  EXPECT_NO_THROW (run ("SoftmaxWithLoss", {{4, 3}, {4}}, {scores, {0, 1, 2, -1}}, nlohmann::json::object ()));
  EXPECT_THROW (run ("SoftmaxWithLoss", {{4, 3}, {4}}, {scores, {0, 3, 2, 1}}, nlohmann::json::object ()),
                InvalidInput);
  EXPECT_THROW (run ("SoftmaxWithLoss", {{4, 3}, {4}}, {scores, {0, 1.5f, 2, 1}}, nlohmann::json::object ()),
                InvalidInput);
  EXPECT_THROW (
      run ("SoftmaxWithLoss", {{4, 3}, {4}, {4}}, {scores, {0, 1, 2, 1}, {1, 1, -1, 1}}, nlohmann::json::object ()),
      InvalidInput);
  EXPECT_THROW (
      run ("SmoothL1Loss", {{4}, {4}, {4}}, {{1, 2, 3, 4}, {0, 0, 0, 0}, {1, NAN, 1, 1}}, nlohmann::json::object ()),
      InvalidInput);
  const Vecf feat (2 * 1 * 4 * 4, 1.f);
  EXPECT_NO_THROW (run ("ROIPooling", {{2, 1, 4, 4}, {1, 5}}, {feat, {1, 0, 0, 3, 3}}, {{"spatial_scale", 1.0}}));
  EXPECT_THROW (run ("ROIPooling", {{2, 1, 4, 4}, {1, 5}}, {feat, {2, 0, 0, 3, 3}}, {{"spatial_scale", 1.0}}),
                InvalidInput);
  EXPECT_THROW (run ("ROIPooling", {{2, 1, 4, 4}, {1, 5}}, {feat, {0, NAN, 0, 3, 3}}, {{"spatial_scale", 1.0}}),
                InvalidInput);
  // a conv whose input is not on the GPU is refused with a message, not a crash
  auto host_input_conv = [&] {
    LayerSpec s;
    s.name = "c";
    s.type = "Conv";
    s.bottoms = {"x"};
    s.tops = {"y"};
    s.params = {{"num_output", 2}, {"kernel", 3}};
    auto layer = be->createLayer (s);
    Blob b, t;
    b.data = Tensor::zeros ({1, 1, 4, 4, 4});
    std::vector<Blob*> bottom{&b}, top{&t};
    layer->reshape (bottom, top);
    layer->forward (bottom, top);
  };
  EXPECT_THROW (host_input_conv (), InvalidInput);
}

} // namespace

// ---------------------------------------------------------------------------------------------------------------
// runs everywhere: the backend is built in, and without a GPU it refuses with InvalidInput

TEST (CudaBackendBuild, BuiltAndRefusesWithoutDevice)
{
  EXPECT_TRUE (cudaBackendBuilt ());
  int n = 0;
  if (cudaGetDeviceCount (&n) != cudaSuccess || n == 0) {
    (void)cudaGetLastError ();
    EXPECT_THROW (makeCUDABackend (DType::Float16), InvalidInput);
    EXPECT_THROW (Tensor ({4}, DType::Float32, Device::CUDA).raw (), InvalidInput);
  } else
    EXPECT_NO_THROW (makeCUDABackend (DType::Float16));
}
