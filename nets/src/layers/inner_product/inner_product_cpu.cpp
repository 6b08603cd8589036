/*
 * pcl_dss: InnerProduct through Eigen's GEMM (the CPU backend without oneDNN).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "cpu/cpu_common.h"
#include "layers/inner_product/inner_product.h"
#include <Eigen/Core>
#include <cstring>

namespace pcl {
namespace dss {
namespace cpu {
namespace {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
class NaiveInnerProduct : public layers::InnerProductBase
{
public:
  using layers::InnerProductBase::InnerProductBase;

  void
  forward (const std::vector<Blob*>& bottom, const std::vector<Blob*>& top) override
  {
    Eigen::Map<const RowMat> X (cfp (bottom[0]->data), n_, k_);
    Eigen::Map<const RowMat> W (cfp (weight_.data), num_output_, k_);
    Eigen::Map<RowMat> Y (fp (top[0]->data), n_, num_output_);
    Y.noalias () = X * W.transpose ();
    if (bias_)
      Y.rowwise () += Eigen::Map<const Eigen::RowVectorXf> (cfp (bias_blob_.data), num_output_);
    if (relu_)
      Y = Y.cwiseMax (0.f);
  }

  void
  backward (const std::vector<Blob*>& top, const std::vector<bool>& pd, const std::vector<Blob*>& bottom) override
  {
    std::vector<float> masked;
    const float* dyp = cfp (top[0]->diff);
    if (relu_) {
      masked.resize (static_cast<std::size_t> (n_ * num_output_));
      reluMask (cfp (top[0]->data), dyp, masked.data (), n_ * num_output_);
      dyp = masked.data ();
    }
    Eigen::Map<const RowMat> dY (dyp, n_, num_output_);
    Eigen::Map<const RowMat> X (cfp (bottom[0]->data), n_, k_);
    Eigen::Map<RowMat> dW (fp (weight_.diff), num_output_, k_);
    dW.noalias () += dY.transpose () * X;
    if (bias_) {
      Eigen::Map<Eigen::RowVectorXf> db (fp (bias_blob_.diff), num_output_);
      db += dY.colwise ().sum ();
    }
    if (pd[0]) {
      Eigen::Map<const RowMat> W (cfp (weight_.data), num_output_, k_);
      Eigen::Map<RowMat> dX (fp (bottom[0]->diff), n_, k_);
      dX.noalias () = dY * W;
    }
  }
};

} // namespace
} // namespace cpu

namespace layers {

Layer::Ptr
makeInnerProductCpu (const LayerSpec& spec, const cpu::LayerArgs& args)
{
#ifdef DSS_NETS_WITH_ONEDNN
  return makeInnerProductOneDnn (spec, args);
#else
  (void)args;
  return std::make_shared<cpu::NaiveInnerProduct> (spec);
#endif
}

} // namespace layers
} // namespace dss
} // namespace pcl
