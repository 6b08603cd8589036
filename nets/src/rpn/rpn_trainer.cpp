/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "rpn_volume.h"
#include "training_checkpoint.h"
#include "work_queue.h"

#include <pcl/dss/common/anchor_occupancy.h>
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/device_memory.h>
#include <pcl/dss/nets/rpn/rpn_trainer.h>
#include <pcl/dss/nets/weights.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

namespace pcl {
namespace dss {

namespace {

using Clock = nets_detail::TrainingClock;
using nets_detail::secondsSince;

using nets_detail::hashSeed;

const nets_detail::CheckpointKind kCheckpointKind{"rpn_trainer", "RPN"};

/** One sampled anchor of an image: where it goes in the batch arrays of its level and what it holds. */
struct SampledAnchor
{
  int level;               ///< 0 or 1
  std::size_t label_index; ///< a P + p: the entry of label_l* (and, times 6 plus k, of target / bw)
  std::size_t a, p;        ///< type within the level, head position
  float label;             ///< 1 object, 0 background
  float target[6];         ///< regression targets (positives)
  float weight;            ///< regression weight (1 for positives, 0 else)
};

/** One prepared image: the cloud (the GPU builds its TSDF), or its CPU TSDF, and its sampled anchors (a few hundred
 * entries instead of the levels' dense arrays, 71 MB an image at the paper's size). */
struct Prepared
{
  RPNTrainingImage image;
  TSDFVolume volume; ///< CPU training only
  std::vector<SampledAnchor> sampled;
  int positives = 0, negatives = 0;
  double removed_share = 0;
};

/** The sampled anchors of \a t (sampleRpnTargets' dense arrays) as a list. */
void
sparseSample (const AnchorSet& anchors, const RpnTargets& t, Prepared& out)
{
  const std::size_t P = static_cast<std::size_t> (anchors.positions ().prod ());
  const std::size_t A1 = anchors.typesOfLevel (1).size ();
  for (const auto* list : {&t.positives, &t.negatives})
    for (std::int64_t idx : *list) {
      const std::size_t type = static_cast<std::size_t> (idx) / P;
      SampledAnchor s;
      s.level = anchors.types ()[type].level - 1;
      s.a = s.level == 0 ? type : type - A1;
      s.p = static_cast<std::size_t> (idx) % P;
      s.label_index = s.a * P + s.p;
      const RpnLevelTargets& L = t.level[s.level];
      s.label = L.label[s.label_index];
      s.weight = L.bbox_weight[6 * s.a * P + s.p];
      for (int k = 0; k < 6; ++k)
        s.target[k] = L.bbox_target[(6 * s.a + k) * P + s.p];
      out.sampled.push_back (s);
    }
  out.positives = static_cast<int> (t.positives.size ());
  out.negatives = static_cast<int> (t.negatives.size ());
}

void
copyToBlob (const std::vector<float>& v, Tensor& t, std::vector<std::uint8_t>& scratch)
{
  nets_detail::copyToBlob (v, t, scratch, "pcl::dss::RPNTrainer");
}

} // namespace

RPNTrainingImage
rpnTrainingImage (const RGBDFrame& frame, float room_yaw)
{
  RPNTrainingImage im;
  im.name = frame.name;
  im.camera = frame.camera;
  im.points.resize (3 * static_cast<std::size_t> (frame.camera.width) * frame.camera.height);
  if (frame.depth.size () * 3 != im.points.size ())
    DSS_THROW (InvalidInput, "pcl::dss::rpnTrainingImage",
               "frame '" + frame.name + "': depth has " + std::to_string (frame.depth.size ()) + " pixels, the camera "
                   + std::to_string (im.points.size () / 3));
  depthToPoints (frame.depth.data (), frame.camera, PointFrame::UPRIGHT, im.points.data ());
  im.boxes = frame.boxes;
  im.room_yaw = room_yaw;
  return im;
}

SyntheticRPNSource::SyntheticRPNSource (const SyntheticSceneGenerator::Params& params, std::size_t num_scenes)
    : generator_ (params), num_scenes_ (num_scenes)
{}

RPNTrainingImage
SyntheticRPNSource::image (std::size_t index) const
{
  SyntheticSceneInfo info;
  const RGBDFrame f = generator_.generate (index, &info);
  return rpnTrainingImage (f, info.room_yaw);
}

std::string
SyntheticRPNSource::describe () const
{
  const auto& p = generator_.getParams ();
  static const char* sensors[] = {"kv1", "kv2", "xtion", "realsense", "mixed"};
  std::ostringstream s;
  s << "synthetic scenes 0.." << num_scenes_ - 1 << " of seed " << p.seed << ", image scale " << p.image_scale
    << ", sensor " << sensors[static_cast<int> (p.sensor)];
  return s.str ();
}

nlohmann::json
RPNIterationStats::toJson () const
{
  return {{"iteration", iteration},
          {"loss", loss},
          {"cls_loss_l1", cls_loss[0]},
          {"reg_loss_l1", reg_loss[0]},
          {"cls_loss_l2", cls_loss[1]},
          {"reg_loss_l2", reg_loss[1]},
          {"lr", lr},
          {"time_s", time_s},
          {"step_s", step_s},
          {"data_wait_s", data_wait_s},
          {"positives", positives},
          {"negatives", negatives},
          {"removed_share", removed_share}};
}

struct RPNTrainer::Impl
{
  RPNTrainingSource::Ptr source;
  nlohmann::json base_spec;
  AnchorSet anchors;
  Net::Ptr net;
  std::unique_ptr<SGDSolver> solver;
  std::unique_ptr<rpn_detail::VolumeBuilder> gpu_volumes;          ///< CUDA training: the training thread's
  std::vector<std::unique_ptr<rpn_detail::VolumeBuilder>> volumes; ///< CPU training: one per data thread
  std::vector<RpnTargets> targets;               ///< per data thread: sampleRpnTargets' arrays, kept between images
  std::vector<float> label[2], target[2], bw[2]; ///< the batch's dense arrays; only sampled entries are non-default
  std::vector<std::uint8_t> upload;              ///< their conversion to the blobs' type (half on CUDA)
  std::atomic<bool> stop{false};

  explicit Impl (const AnchorSet& a) : anchors (a) {}

  std::size_t
  sceneOf (std::int64_t k, std::uint64_t seed) const
  {
    return nets_detail::epochOrder (k, source->size (), seed);
  }

  nlohmann::json
  trainerMeta (const RPNTrainerOptions& o) const
  {
    return {{"source", source->describe ()},
            {"seed", o.seed},
            {"images_per_batch", o.images_per_batch},
            {"net", net->name ()},
            {"model", o.model.toJson ()}};
  }
};

RPNTrainer::RPNTrainer (const nlohmann::json& spec, RPNTrainingSource::Ptr source, const RPNTrainerOptions& options)
    : options_ (options)
{
  static const char* where = "pcl::dss::RPNTrainer";
  options_.model.validate ("RPNTrainer");
  if (!source || source->size () == 0)
    DSS_THROW (InvalidInput, where, "no training images");
  if (options_.images_per_batch < 1 || options_.data_threads < 1 || options_.queue_capacity < 1)
    DSS_THROW (InvalidInput, where, "images_per_batch, data_threads and queue_capacity must be positive");
  impl_ = std::make_unique<Impl> (options_.model.anchorSet ());
  impl_->source = std::move (source);
  impl_->targets.resize (static_cast<std::size_t> (options_.data_threads));
  impl_->base_spec = rpnSpecWithInput (spec, options_.model.inputShape (1));
  const RPNRunOptions& run = options_.run;
  const std::shared_ptr<gpu::Context> context = rpn_detail::VolumeBuilder::contextFor (run);
  if (run.device == TSDFDevice::CUDA)
    impl_->gpu_volumes
        = std::make_unique<rpn_detail::VolumeBuilder> (options_.model, TSDFDevice::CUDA, run.threads, context);
  else
    for (int w = 0; w < options_.data_threads; ++w)
      impl_->volumes.push_back (
          std::make_unique<rpn_detail::VolumeBuilder> (options_.model, TSDFDevice::CPU, options_.data_threads_inner));
  Backend::Ptr backend
      = run.device == TSDFDevice::CUDA ? makeCUDABackend (run.storage, context) : makeCPUBackend (run.threads);
  impl_->net = std::make_shared<Net> (rpnTrainingSpec (spec, options_.model, options_.images_per_batch), backend,
                                      Phase::Train, options_.seed);
  impl_->solver = nets_detail::makeTrainingSolver (impl_->net, options_.solver, options_.seed);
}

RPNTrainer::~RPNTrainer () = default;

Net&
RPNTrainer::net ()
{
  return *impl_->net;
}

SGDSolver&
RPNTrainer::solver ()
{
  return *impl_->solver;
}

std::int64_t
RPNTrainer::iteration () const
{
  return impl_->solver->iteration ();
}

void
RPNTrainer::train (std::int64_t until, const std::function<void (const RPNIterationStats&)>& on_iteration)
{
  Impl& I = *impl_;
  I.stop = false;
  if (I.solver->iteration () >= until)
    return;
  const int B = options_.images_per_batch;
  const bool cuda = options_.run.device == TSDFDevice::CUDA;
  auto make = [&] (std::int64_t k, int worker) {
    Prepared p;
    const std::size_t scene = I.sceneOf (k, options_.seed);
    try {
      p.image = I.source->image (scene);
      p.image.room_yaw = rpnRoomYaw (p.image.room_yaw);
      const RPNTrainingImage& im = p.image;
      const std::vector<Eigen::Vector3f> pts = finitePoints (im.points.data (), im.points.size () / 3);
      EmptyAnchors empty;
      if (options_.model.remove_empty) {
        EmptyAnchorOptions eo = options_.model.empty;
        eo.threads = options_.data_threads_inner;
        empty = findEmptyAnchors (I.anchors, pts, im.room_yaw, eo);
        p.removed_share = empty.removed_share;
      }
      AnchorLabelOptions lo = options_.labels;
      lo.threads = options_.data_threads_inner;
      const AnchorLabels labels = assignAnchorLabels (I.anchors, empty.non_empty, im.boxes, im.room_yaw, lo);
      AnchorSampleOptions so = options_.sampling;
      so.seed = hashSeed (options_.seed, static_cast<std::uint64_t> (k));
      RpnTargets& t = I.targets[static_cast<std::size_t> (worker)];
      sampleRpnTargets (I.anchors, labels, im.boxes, im.room_yaw, so, t);
      sparseSample (I.anchors, t, p);
      if (!cuda)
        I.volumes[static_cast<std::size_t> (worker)]->buildHost (im.points.data (), im.camera, im.room_yaw, p.volume);
    } catch (const Exception& e) {
      DSS_THROW (InvalidInput, "pcl::dss::RPNTrainer",
                 "training image " + std::to_string (scene) + " ('" + p.image.name + "'): " + e.what ());
    }
    return p;
  };
  nets_detail::OrderedWorkQueue<Prepared> queue (make, options_.data_threads, options_.queue_capacity,
                                                 I.solver->iteration () * B);
  std::ofstream log = nets_detail::openTrainingLog (options_.log_path);
  Net& net = *I.net;
  const std::size_t P = static_cast<std::size_t> (I.anchors.positions ().prod ());
  std::size_t per_image[2];
  for (int l = 0; l < 2; ++l) {
    per_image[l] = static_cast<std::size_t> (options_.model.typesOfLevel (l + 1)) * P;
    I.label[l].assign (B * per_image[l], -1.f);
    I.target[l].assign (B * 6 * per_image[l], 0.f);
    I.bw[l].assign (B * 6 * per_image[l], 0.f);
  }
  const auto start = Clock::now ();
  double total_wait = 0;
  while (I.solver->iteration () < until && !I.stop) {
    const auto t0 = Clock::now ();
    RPNIterationStats st;
    std::vector<Prepared> batch;
    for (int b = 0; b < B; ++b) {
      const auto tw = Clock::now ();
      batch.push_back (queue.take ());
      st.data_wait_s += secondsSince (tw);
      Prepared& p = batch.back ();
      Tensor& input = net.blob (kRPNInputBlob).data;
      if (cuda)
        I.gpu_volumes->buildInto (p.image.points.data (), p.image.camera, p.image.room_yaw, input, b);
      else
        rpn_detail::VolumeBuilder::copyInto (p.volume, input, b);
      // the sampled entries into the batch arrays (reset again after the copy below)
      for (const SampledAnchor& s : p.sampled) {
        const std::size_t n = per_image[s.level];
        I.label[s.level][b * n + s.label_index] = s.label;
        for (int k = 0; k < 6; ++k) {
          const std::size_t i = b * 6 * n + (6 * s.a + k) * P + s.p;
          I.target[s.level][i] = s.target[k];
          I.bw[s.level][i] = s.weight;
        }
      }
      st.positives += p.positives;
      st.negatives += p.negatives;
      st.removed_share += p.removed_share / B;
    }
    for (int l = 0; l < 2; ++l) {
      const std::string s = "_l" + std::to_string (l + 1);
      copyToBlob (I.label[l], net.blob ("label" + s).data, I.upload);
      copyToBlob (I.target[l], net.blob ("target" + s).data, I.upload);
      copyToBlob (I.bw[l], net.blob ("bw" + s).data, I.upload);
    }
    for (int b = 0; b < B; ++b)
      for (const SampledAnchor& s : batch[static_cast<std::size_t> (b)].sampled) {
        const std::size_t n = per_image[s.level];
        I.label[s.level][b * n + s.label_index] = -1.f;
        for (int k = 0; k < 6; ++k) {
          const std::size_t i = b * 6 * n + (6 * s.a + k) * P + s.p;
          I.target[s.level][i] = 0.f;
          I.bw[s.level][i] = 0.f;
        }
      }
    st.lr = I.solver->learningRate ();
    st.loss = I.solver->step ();
    for (int l = 0; l < 2; ++l) {
      const std::string s = "_l" + std::to_string (l + 1);
      st.cls_loss[l] = net.blob ("cls_loss" + s).data.toVector ()[0];
      st.reg_loss[l] = net.blob ("reg_loss" + s).data.toVector ()[0];
    }
    nets_detail::finishTrainingIteration (st, *I.solver, t0, start, total_wait, log, on_iteration);
  }
}

void
RPNTrainer::requestStop ()
{
  impl_->stop = true;
}

void
RPNTrainer::saveCheckpoint (const std::string& path, const nlohmann::json& extra) const
{
  nets_detail::saveTrainingCheckpoint (*impl_->solver, path, kCheckpointKind, impl_->trainerMeta (options_), extra,
                                       options_.checkpoint_part_bytes);
}

nlohmann::json
RPNTrainer::loadCheckpoint (const std::string& path)
{
  const nlohmann::json extra
      = nets_detail::loadTrainingCheckpoint (*impl_->solver, path, kCheckpointKind, impl_->trainerMeta (options_));
  if (!options_.log_path.empty ())
    nets_detail::truncateTrainingLog (options_.log_path, iteration ());
  return extra;
}

void
RPNTrainer::saveModel (const std::string& folder, const nlohmann::json& training) const
{
  RPNModelConfig config = options_.model;
  config.training = training.is_object () ? training : nlohmann::json::object ();
  config.training["source"] = impl_->source->describe ();
  config.training["seed"] = options_.seed;
  config.training["iterations"] = iteration ();
  config.training["images_per_batch"] = options_.images_per_batch;
  config.training["solver"] = impl_->solver->params ().toJson ();
  config.training["device"] = options_.run.device == TSDFDevice::CUDA ? "cuda" : "cpu";
  const Net& net = *impl_->net;
  atomicWriteFolder (folder, [&] (const std::string& tmp) {
    RegionProposalNetwork::writeModelFiles (tmp, impl_->base_spec, config, net);
  });
}

} // namespace dss
} // namespace pcl
