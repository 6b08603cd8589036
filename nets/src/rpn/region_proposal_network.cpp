/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "model_folder.h"
#include "rpn_volume.h"

#include <pcl/dss/common/anchor_occupancy.h>
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/rpn_proposals.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/nets/weights.h>

#include <chrono>

namespace pcl {
namespace dss {

namespace {

double
msSince (std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now () - t0).count ();
}

using nets_detail::readJsonFile;

} // namespace

struct RegionProposalNetwork::Impl
{
  Impl (const RPNModelConfig& c, const RPNRunOptions& o)
      : context (rpn_detail::VolumeBuilder::contextFor (o)), volumes (c, o.device, o.threads, context)
  {}
  std::shared_ptr<gpu::Context> context; ///< CUDA: shared by the TSDF and the net
  rpn_detail::VolumeBuilder volumes;
};

RegionProposalNetwork::RegionProposalNetwork (const nlohmann::json& spec, const RPNModelConfig& config,
                                              const RPNRunOptions& options, std::uint64_t seed)
    : config_ (config), options_ (options)
{
  config_.validate ("RegionProposalNetwork");
  spec_ = rpnSpecWithInput (spec, config_.inputShape (1));
  impl_ = std::make_unique<Impl> (config_, options_);
  Backend::Ptr backend = options_.device == TSDFDevice::CUDA ? makeCUDABackend (options_.storage, impl_->context)
                                                             : makeCPUBackend (options_.threads);
  net_ = std::make_shared<Net> (spec_, backend, Phase::Test, seed);
  checkHeads ();
}

RegionProposalNetwork::~RegionProposalNetwork () = default;

void
RegionProposalNetwork::checkHeads () const
{
  const Eigen::Vector3i pos = config_.anchorSet ().positions ();
  for (int l = 0; l < 2; ++l) {
    const std::int64_t A = config_.typesOfLevel (l + 1);
    for (int h = 0; h < 2; ++h) {
      const char* name = h == 0 ? kRPNScoreBlob[l] : kRPNBBoxBlob[l];
      const Shape want{1, (h == 0 ? 2 : 6) * A, pos.x (), pos.y (), pos.z ()};
      const Shape& got = net_->blob (name).data.shape ();
      if (got != want)
        DSS_THROW (InvalidInput, "pcl::dss::RegionProposalNetwork",
                   std::string ("head '") + name + "' is " + shapeToString (got) + ", the anchors of the model need "
                       + shapeToString (want));
    }
  }
}

RegionProposalNetwork::Ptr
RegionProposalNetwork::load (const std::string& folder, const RPNRunOptions& options)
{
  nets_detail::requireModelFolder (folder);
  const std::string model_path = folder + "/" + kRPNModelFile;
  const RPNModelConfig config = RPNModelConfig::fromJson (readJsonFile (model_path), model_path);
  const std::string spec_path = folder + "/" + kRPNSpecFile;
  const nlohmann::json spec = readJsonFile (spec_path);
  Ptr rpn;
  try {
    // the spec's own input must be the grid of model.json (a spec made for another grid is a mismatch, not a resize)
    const nlohmann::json checked = rpnSpecWithInput (spec, config.inputShape (1));
    for (const auto& l : spec["layers"])
      if (l.value ("type", "") == "Input" && l["tops"][0] == kRPNInputBlob
          && l["params"]["shape"].get<Shape> () != config.inputShape (1))
        throw IOError (spec_path, "input '" + std::string (kRPNInputBlob) + "' is "
                                      + shapeToString (l["params"]["shape"].get<Shape> ())
                                      + ", model.json's grid needs " + shapeToString (config.inputShape (1)));
    rpn = std::make_shared<RegionProposalNetwork> (checked, config, options, 1);
  } catch (const InvalidInput& e) {
    throw IOError (spec_path, e.what ());
  } catch (const nlohmann::json::exception& e) {
    throw IOError (spec_path, e.what ());
  }
  loadWeights (*rpn->net_, folder + "/" + kRPNWeightsFile);
  return rpn;
}

void
RegionProposalNetwork::writeModelFiles (const std::string& folder, const nlohmann::json& spec,
                                        const RPNModelConfig& config, const Net& net)
{
  atomicWriteString (folder + "/" + kRPNModelFile, config.toJson ().dump (1) + "\n");
  atomicWriteString (folder + "/" + kRPNSpecFile, rpnSpecWithInput (spec, config.inputShape (1)).dump (1) + "\n");
  saveWeights (net, folder + "/" + kRPNWeightsFile, config.weights_storage,
               {{"format", "pcl_dss_rpn"}, {"net", net.name ()}});
}

void
RegionProposalNetwork::save (const std::string& folder) const
{
  atomicWriteFolder (folder, [&] (const std::string& tmp) { writeModelFiles (tmp, spec_, config_, *net_); });
}

RPNResult
RegionProposalNetwork::compute (const TSDFVolume& volume, const std::vector<Eigen::Vector3f>& upright_points,
                                float room_yaw)
{
  if (volume.encoding != config_.encoding || volume.dims != config_.grid.dims || volume.numGrids () != 1)
    DSS_THROW (InvalidInput, "pcl::dss::RegionProposalNetwork::compute",
               "the volume (" + encodingName (volume.encoding) + ", " + std::to_string (volume.numGrids ())
                   + " grids) is not one scene grid of the model (" + encodingName (config_.encoding) + ", dims "
                   + shapeToString (config_.inputShape (1)) + ")");
  rpn_detail::VolumeBuilder::copyInto (volume, net_->blob (kRPNInputBlob).data, 0);
  return decodeHeads (upright_points, room_yaw);
}

RPNResult
RegionProposalNetwork::compute (const float* upright_xyz, const CameraModel& camera, float room_yaw)
{
  if (!upright_xyz)
    DSS_THROW (InvalidInput, "pcl::dss::RegionProposalNetwork::compute", "no points");
  const auto t0 = std::chrono::steady_clock::now ();
  impl_->volumes.buildInto (upright_xyz, camera, room_yaw, net_->blob (kRPNInputBlob).data, 0);
  const double tsdf_ms = msSince (t0);
  const std::size_t n = static_cast<std::size_t> (camera.width) * camera.height;
  RPNResult r = decodeHeads (finitePoints (upright_xyz, n), room_yaw);
  r.tsdf_ms = tsdf_ms;
  return r;
}

RPNResult
RegionProposalNetwork::decodeHeads (const std::vector<Eigen::Vector3f>& upright_points, float yaw)
{
  const float room_yaw = rpnRoomYaw (yaw);
  auto t0 = std::chrono::steady_clock::now ();
  net_->forward ();
  RPNResult r;
  const AnchorSet anchors = config_.anchorSet ();
  const std::size_t P = static_cast<std::size_t> (anchors.positions ().prod ());
  std::vector<float> prob[2], bbox[2];
  for (int l = 0; l < 2; ++l) {
    const std::vector<float> score = net_->blob (kRPNScoreBlob[l]).data.toVector ();
    bbox[l] = net_->blob (kRPNBBoxBlob[l]).data.toVector ();
    prob[l].resize (score.size ());
    rpnSoftmax (score.data (), config_.typesOfLevel (l + 1), P, prob[l].data ());
  }
  r.net_ms = msSince (t0);
  t0 = std::chrono::steady_clock::now ();
  r.num_anchors = anchors.numAnchors ();
  std::vector<std::uint8_t> non_empty;
  if (config_.remove_empty) {
    EmptyAnchorOptions eo = config_.empty;
    eo.threads = options_.threads;
    EmptyAnchors e = findEmptyAnchors (anchors, upright_points, room_yaw, eo);
    r.num_non_empty = e.num_non_empty;
    non_empty = std::move (e.non_empty);
  } else
    r.num_non_empty = r.num_anchors;
  RpnHeadOutputs heads;
  for (int l = 0; l < 2; ++l) {
    heads.score[l] = prob[l].data ();
    heads.bbox[l] = bbox[l].data ();
  }
  RpnProposalOptions po = config_.proposals;
  po.threads = options_.threads;
  RpnProposals p = decodeRpnProposals (anchors, heads, non_empty, room_yaw, po);
  r.boxes = std::move (p.boxes);
  r.anchor = std::move (p.anchor);
  r.anchor_type.reserve (r.anchor.size ());
  for (std::int64_t a : r.anchor)
    r.anchor_type.push_back (static_cast<int> (a / static_cast<std::int64_t> (P)));
  r.decode_ms = msSince (t0);
  return r;
}

} // namespace dss
} // namespace pcl
