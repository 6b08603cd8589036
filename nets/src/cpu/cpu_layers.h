/*
 * pcl_dss: internal declarations of the CPU layers (not installed).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/layer.h>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace cpu {

/** \brief Growing scratch buffers shared by the layers of one CPU backend (layers run one at a time). */
class Workspace
{
public:
  /** \brief Buffer \a slot with at least \a bytes (contents undefined; grows, never shrinks). */
  void*
  get (int slot, std::size_t bytes);
  /** \brief Bytes held. */
  std::size_t
  bytes () const;
  /** \brief Drop every buffer. */
  void
  clear ();

private:
  std::vector<std::unique_ptr<Storage>> slots_;
};

/** \brief Layer with a Conv / InnerProduct weight and bias (shared parsing and parameter handling). */
class ParamLayerBase : public Layer
{
public:
  explicit ParamLayerBase (LayerSpec spec);
  std::vector<Param>
  params () override;

protected:
  /** \brief Create (first call) or check the parameter blobs. */
  void
  setupParams (const Shape& weight_shape);
  std::int64_t num_output_ = 0;
  bool bias_ = true;
  bool relu_ = false;
  Blob weight_, bias_blob_;
  float lr_mult_[2] = {1.f, 2.f};
  float decay_mult_[2] = {1.f, 0.f};
};

/** \brief Conv geometry common to both implementations. Spatial axes are padded to 3 (2D: depth 1). */
class ConvBase : public ParamLayerBase
{
public:
  explicit ConvBase (LayerSpec spec);
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override;
  double
  flops () const override;

protected:
  WindowParams win_;
  int spatial_ = 3;
  std::int64_t n_ = 0, c_ = 0;
  std::int64_t in_[3] = {1, 1, 1}, out_[3] = {1, 1, 1}, k_[3] = {1, 1, 1}, s_[3] = {1, 1, 1}, p_[3] = {0, 0, 0};
  Shape in_shape_;
};

/** \brief Max-pool geometry common to both implementations. */
class PoolBase : public Layer
{
public:
  explicit PoolBase (LayerSpec spec);
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override;

protected:
  WindowParams win_;
  int spatial_ = 3;
  std::int64_t n_ = 0, c_ = 0;
  std::int64_t in_[3] = {1, 1, 1}, out_[3] = {1, 1, 1}, k_[3] = {1, 1, 1}, s_[3] = {1, 1, 1}, p_[3] = {0, 0, 0};
  Shape in_shape_;
};

/** \brief InnerProduct geometry common to both implementations. */
class InnerProductBase : public ParamLayerBase
{
public:
  explicit InnerProductBase (LayerSpec spec);
  void
  reshape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override;
  double
  flops () const override
  {
    return 2.0 * static_cast<double> (n_) * static_cast<double> (k_) * static_cast<double> (num_output_);
  }

protected:
  std::int64_t n_ = 0, k_ = 0;
  Shape in_shape_;
};

/** \brief The "normalization" parameter of a loss layer (valid, batch, weights, none; \a dflt when absent); \a w
 * prefixes error messages. */
LossNormalization
parseLossNormalization (const nlohmann::json& params, const char* dflt, const std::string& w);

/** \brief What the summed loss is divided by under \a norm: the count of \a valid elements, the \a batch size, the
 * sum of the \a weights, or 1. */
double
lossNormalizer (LossNormalization norm, double valid, double batch, double weights);

/** \brief Concat parameters and shape checks common to both implementations: bottoms equal but along \a axis_
 * (negative counts from the end). */
class ConcatBase : public Layer
{
public:
  explicit ConcatBase (LayerSpec spec);

protected:
  /** \brief Check the bottoms and tops, set ax_ (the axis, non-negative) and return the top's shape (the top is not
   * sized). */
  Shape
  concatShape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top);
  int axis_ = 1, ax_ = 1;
};

/** \brief ROIPooling parameters and shape checks common to both implementations: bottoms features [N, C, H, W]
 * and rois [R, 5] (batch, x1, y1, x2, y2), top [R, C, ph_, pw_]. */
class ROIPoolingBase : public Layer
{
public:
  explicit ROIPoolingBase (LayerSpec spec);

protected:
  /** \brief Check the bottoms and tops and return the top's shape (the top is not sized). */
  Shape
  pooledShape (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top);
  std::int64_t ph_ = 7, pw_ = 7;
  float scale_ = 1.f / 16.f;
};

/** \brief A loss layer: its normalisation and the divisor of the last forward pass. */
class LossBase : public Layer
{
public:
  explicit LossBase (LayerSpec spec) : Layer (std::move (spec)) {}
  bool
  isLoss () const override
  {
    return true;
  }

protected:
  LossNormalization norm_ = LossNormalization::Valid;
  double norm_value_ = 0.0;
};

/** \brief SoftmaxWithLoss parameters and shape checks common to both implementations: bottoms scores, labels
 * [, weights], tops loss [, prob], softmax over \a axis_; normalisation "valid" by default. */
class SoftmaxLossBase : public LossBase
{
public:
  explicit SoftmaxLossBase (LayerSpec spec);

protected:
  /** \brief Check the bottoms and tops and set outer_, inner_ and classes_ (the tops are not sized). */
  void
  checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top);
  int axis_ = 1, ignore_ = -1;
  std::int64_t outer_ = 0, inner_ = 0, classes_ = 0;
};

/** \brief SmoothL1Loss parameters and shape checks common to both implementations: bottoms predictions, targets
 * [, weights] of equal size, top loss; normalisation "batch" by default. */
class SmoothL1LossBase : public LossBase
{
public:
  explicit SmoothL1LossBase (LayerSpec spec);

protected:
  /** \brief Check the bottoms and tops (the top is not sized). */
  void
  checkShapes (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top);
  float sigma_ = 1.f;
};

/** \brief dy masked by the fused ReLU (y > 0) into \a out (may equal dy's buffer only when not const). */
void
reluMask (const float* y, const float* dy, float* out, std::int64_t n);

// factories (cpu_layers.cpp: device-agnostic-by-loop layers; naive_layers.cpp / onednn_layers.cpp: Conv, Pool,
// InnerProduct)
Layer::Ptr makeReLU (const LayerSpec&);
Layer::Ptr makeDropout (const LayerSpec&);
Layer::Ptr makeConcat (const LayerSpec&);
Layer::Ptr makeSplit (const LayerSpec&);
Layer::Ptr makeROIPooling (const LayerSpec&);
Layer::Ptr makeSoftmaxWithLoss (const LayerSpec&);
Layer::Ptr makeSmoothL1Loss (const LayerSpec&);
Layer::Ptr makeNaiveConv (const LayerSpec&);
Layer::Ptr makeNaivePool (const LayerSpec&);
Layer::Ptr makeNaiveInnerProduct (const LayerSpec&);
#ifdef DSS_NETS_WITH_ONEDNN
/** \brief Opaque oneDNN context (engine, stream) of a backend. */
struct DnnlContext;
std::shared_ptr<DnnlContext> makeDnnlContext ();
Layer::Ptr makeDnnlConv (const LayerSpec&, std::shared_ptr<DnnlContext>, Workspace*);
Layer::Ptr makeDnnlPool (const LayerSpec&, std::shared_ptr<DnnlContext>, Workspace*);
Layer::Ptr makeDnnlInnerProduct (const LayerSpec&, std::shared_ptr<DnnlContext>, Workspace*);
#endif

/** \brief Checked float host pointer of a blob's data (the CPU backend stores float32). */
inline float*
fp (Tensor& t)
{
  return t.data<float> ();
}
/** \brief Checked const float host pointer. */
inline const float*
cfp (const Tensor& t)
{
  return t.data<float> ();
}

} // namespace cpu
} // namespace dss
} // namespace pcl
