/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "model_folder.h"
#include "tsdf_input.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/orn/object_recognition_network.h>
#include <pcl/dss/nets/rpn/rpn_model.h>
#include <pcl/dss/nets/weights.h>

#include <algorithm>
#include <chrono>

namespace pcl {
namespace dss {

namespace {

const char* const kWhere = "pcl::dss::ObjectRecognitionNetwork";

double
msSince (std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now () - t0).count ();
}

} // namespace

struct ObjectRecognitionNetwork::Impl
{
  Impl (const ORNRunOptions& o)
      : context (nets_detail::TSDFInputBuilder::contextFor (o.device, o.device_index, o.context, kWhere)),
        volumes (o.device, o.threads, context, kWhere)
  {}
  std::shared_ptr<gpu::Context> context; ///< CUDA: shared by the TSDF and the net
  nets_detail::TSDFInputBuilder volumes;
  std::vector<std::uint8_t> upload; ///< conversion scratch of the image and the regions
};

ObjectRecognitionNetwork::ObjectRecognitionNetwork (const nlohmann::json& spec, const ORNModelConfig& config,
                                                    const ORNRunOptions& options, std::uint64_t seed)
    : config_ (config), options_ (options)
{
  config_.validate ("ObjectRecognitionNetwork");
  if (options_.max_batch < 1)
    DSS_THROW (InvalidInput, kWhere, "max_batch must be at least 1");
  spec_ = ornSpecWithInputs (spec, config_, 1);
  impl_ = std::make_unique<Impl> (options_);
  Backend::Ptr backend = options_.device == TSDFDevice::CUDA ? makeCUDABackend (options_.storage, impl_->context)
                                                             : makeCPUBackend (options_.threads);
  net_ = std::make_shared<Net> (spec_, backend, Phase::Test, seed);
  checkHeads ();
}

ObjectRecognitionNetwork::~ObjectRecognitionNetwork () = default;

void
ObjectRecognitionNetwork::checkHeads () const
{
  for (const auto& h :
       {std::make_pair (kORNScoreBlob, kNumOrnClasses), std::make_pair (kORNBBoxBlob, 6 * kNumOrnClasses)}) {
    const Shape& got = net_->blob (h.first).data.shape ();
    const Shape want{batch_, h.second};
    if (got != want)
      DSS_THROW (InvalidInput, kWhere,
                 std::string ("head '") + h.first + "' is " + shapeToString (got) + ", the model needs "
                     + shapeToString (want));
  }
}

void
ObjectRecognitionNetwork::setConfig (const ORNModelConfig& config)
{
  config.validate ("ObjectRecognitionNetwork::setConfig");
  if (config.encoding != config_.encoding || config.dims != config_.dims || config.image_width != config_.image_width
      || config.image_height != config_.image_height)
    DSS_THROW (InvalidInput, "pcl::dss::ObjectRecognitionNetwork::setConfig",
               "the TSDF encoding, grid dims and image size must stay those of the net");
  config_ = config;
}

void
ObjectRecognitionNetwork::setBatch (int batch)
{
  if (batch == batch_)
    return;
  std::map<std::string, Shape> shapes{{kORNInputBlob, config_.inputShape (batch)}};
  if (config_.hasImage ())
    shapes[kORNRoisBlob] = {batch, 5};
  net_->reshapeInputs (shapes);
  batch_ = batch;
}

ObjectRecognitionNetwork::Ptr
ObjectRecognitionNetwork::load (const std::string& folder, const ORNRunOptions& options)
{
  nets_detail::requireModelFolder (folder);
  const std::string model_path = folder + "/" + kORNModelFile;
  const ORNModelConfig config = ORNModelConfig::fromJson (nets_detail::readJsonFile (model_path), model_path);
  const std::string spec_path = folder + "/" + kORNSpecFile;
  const nlohmann::json spec = nets_detail::readJsonFile (spec_path);
  Ptr orn;
  try {
    // the spec's own inputs must be those of model.json (a spec made for other grids is a mismatch, not a resize)
    const nlohmann::json checked = ornSpecWithInputs (spec, config, 1);
    const Shape data = nets_detail::specInputShape (spec, kORNInputBlob);
    if (data != config.inputShape (1))
      throw IOError (spec_path, "input '" + std::string (kORNInputBlob) + "' is " + shapeToString (data)
                                    + ", model.json's TSDF needs " + shapeToString (config.inputShape (1)));
    if (config.hasImage () && nets_detail::specInputShape (spec, kORNImageBlob) != config.imageShape ())
      throw IOError (spec_path, "input '" + std::string (kORNImageBlob) + "' is "
                                    + shapeToString (nets_detail::specInputShape (spec, kORNImageBlob))
                                    + ", model.json's image needs " + shapeToString (config.imageShape ()));
    orn = std::make_shared<ObjectRecognitionNetwork> (checked, config, options, 1);
  } catch (const InvalidInput& e) {
    throw IOError (spec_path, e.what ());
  } catch (const nlohmann::json::exception& e) {
    throw IOError (spec_path, e.what ());
  }
  loadWeights (*orn->net_, folder + "/" + kORNWeightsFile);
  return orn;
}

void
ObjectRecognitionNetwork::writeModelFiles (const std::string& folder, const nlohmann::json& spec,
                                           const ORNModelConfig& config, const Net& net)
{
  atomicWriteString (folder + "/" + kORNModelFile, config.toJson ().dump (1) + "\n");
  atomicWriteString (folder + "/" + kORNSpecFile, ornSpecWithInputs (spec, config, 1).dump (1) + "\n");
  saveWeights (net, folder + "/" + kORNWeightsFile, config.weights_storage,
               {{"format", "pcl_dss_orn"}, {"net", net.name ()}});
}

void
ObjectRecognitionNetwork::save (const std::string& folder) const
{
  atomicWriteFolder (folder, [&] (const std::string& tmp) { writeModelFiles (tmp, spec_, config_, *net_); });
}

ORNResult
ObjectRecognitionNetwork::compute (const ORNFrame& frame, const OrientedBox3DVector& proposals)
{
  static const char* where = "pcl::dss::ObjectRecognitionNetwork::compute";
  if (!frame.upright_xyz)
    DSS_THROW (InvalidInput, where, "no points");
  if (!frame.camera.isValid ())
    DSS_THROW (InvalidInput, where, "invalid camera");
  if (config_.hasImage () && !frame.rgb)
    DSS_THROW (InvalidInput, where, "the model has the 2D branch and needs the colour image; the frame has none");
  if (config_.encoding == TSDFEncoding::DIRECTIONAL_RGB && !frame.rgb)
    DSS_THROW (InvalidInput, where, "the model's TSDF encoding needs colour; the frame has none");
  ORNResult r;
  if (proposals.empty ())
    return r;
  auto t0 = std::chrono::steady_clock::now ();
  TSDFFrame tf = tsdfFrameFromUpright (frame.upright_xyz, frame.camera);
  tf.rgb = frame.rgb;
  TSDFGridVector grids;
  try {
    grids = gridsFromBoxes (proposals, config_.padding, config_.dims);
  } catch (const InvalidInput& e) {
    DSS_THROW (InvalidInput, where, std::string ("proposals: ") + e.what ());
  }
  Tensor& input = net_->blob (kORNInputBlob).data;
  impl_->volumes.compute (tf, grids, config_.dims, ornTSDFOptions (config_, options_.threads),
                          input.dtype () == DType::Float16, input.device () == Device::CPU);
  r.tsdf_ms = msSince (t0);
  t0 = std::chrono::steady_clock::now ();
  std::vector<Eigen::Vector4f> rois;
  if (config_.hasImage ()) {
    rois = proposalImageBoxes (frame.upright_xyz, frame.camera, proposals);
    nets_detail::copyToBlob (
        ornImageInput (frame.rgb, frame.camera.width, frame.camera.height, config_.image_width, config_.image_height),
        net_->blob (kORNImageBlob).data, impl_->upload, where);
  }
  const std::size_t n = proposals.size ();
  const std::size_t max_batch = static_cast<std::size_t> (options_.max_batch);
  r.scores.reserve (n * kNumOrnClasses);
  r.offsets.reserve (n * kNumOrnClasses * 6);
  const float sx = static_cast<float> (config_.image_width) / frame.camera.width;
  const float sy = static_cast<float> (config_.image_height) / frame.camera.height;
  for (std::size_t first = 0; first < n; first += max_batch) {
    const std::size_t b = std::min (max_batch, n - first);
    setBatch (static_cast<int> (b));
    impl_->volumes.copyInto (first, b, net_->blob (kORNInputBlob).data, 0);
    if (config_.hasImage ()) {
      std::vector<float> roi (5 * b);
      for (std::size_t i = 0; i < b; ++i) {
        const Eigen::Vector4f& q = rois[first + i];
        // ROIPooling takes the last column and row inclusive (Fast R-CNN): x2 = right edge - 1
        const float x1 = q[0] * sx, y1 = q[1] * sy;
        const float v[5] = {0.f, x1, y1, std::max (x1, q[2] * sx - 1.f), std::max (y1, q[3] * sy - 1.f)};
        std::copy (v, v + 5, roi.begin () + 5 * i);
      }
      nets_detail::copyToBlob (roi, net_->blob (kORNRoisBlob).data, impl_->upload, where);
    }
    net_->forward ();
    const std::vector<float> s = net_->blob (kORNScoreBlob).data.toVector ();
    const std::vector<float> o = net_->blob (kORNBBoxBlob).data.toVector ();
    r.scores.insert (r.scores.end (), s.begin (), s.end ());
    r.offsets.insert (r.offsets.end (), o.begin (), o.end ());
  }
  r.net_ms = msSince (t0);
  t0 = std::chrono::steady_clock::now ();
  r.detections = postprocessDetections (proposals, r.scores, r.offsets, config_.normalization, config_.sizes, post_);
  r.post_ms = msSince (t0);
  return r;
}

} // namespace dss
} // namespace pcl
