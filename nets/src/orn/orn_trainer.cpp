/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "model_folder.h"
#include "training_checkpoint.h"
#include "tsdf_input.h"
#include "work_queue.h"

#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>
#include <pcl/dss/nets/cuda_backend.h>
#include <pcl/dss/nets/orn/orn_trainer.h>
#include <pcl/dss/nets/rpn/rpn_model.h>
#include <pcl/dss/nets/weights.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <random>

namespace pcl {
namespace dss {

namespace {

using Clock = nets_detail::TrainingClock;
using nets_detail::hashSeed;
using nets_detail::secondsSince;
const char* const kWhere = "pcl::dss::ORNTrainer";
const nets_detail::CheckpointKind kCheckpointKind{"orn_trainer", "ORN"};

/** One prepared image: its sampled proposals with labels, normalised targets, regions and (CPU) their TSDF. */
struct Prepared
{
  ORNTrainingImage image;
  OrientedBox3DVector sampled;
  std::vector<float> label;          ///< per sampled proposal, 0..19
  std::vector<float> target, weight; ///< per sampled proposal, 120 each
  std::vector<float> rois;           ///< per sampled proposal: x1, y1, x2, y2 in the net's image (inclusive)
  std::vector<float> image_input;    ///< the 2D branch's image [3, H, W]
  TSDFVolume volume;                 ///< CPU training only
  int positives = 0, negatives = 0;
};

} // namespace

SyntheticORNSource::SyntheticORNSource (const SyntheticSceneGenerator::Params& params, std::size_t num_scenes)
    : rpn_ (params, num_scenes), generator_ (params)
{}

ORNTrainingImage
SyntheticORNSource::image (std::size_t index) const
{
  SyntheticSceneInfo info;
  const RGBDFrame f = generator_.generate (index, &info);
  ORNTrainingImage im;
  im.image = rpnTrainingImage (f, info.room_yaw);
  if (f.colorRegistered ())
    im.rgb = f.rgb;
  return im;
}

OrientedBox3DVector
ornJitteredProposals (const OrientedBox3DVector& truth, float room_yaw, const ORNJitterOptions& o, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  std::normal_distribution<float> n01 (0.f, 1.f);
  std::uniform_real_distribution<float> u01 (0.f, 1.f);
  OrientedBox3DVector out;
  for (const OrientedBox3D& g : truth)
    for (int k = 0; k < o.per_box; ++k) {
      const Eigen::Vector3f shift (n01 (rng), n01 (rng), n01 (rng));
      const Eigen::Vector3f local = o.centre_sigma * shift.cwiseProduct (g.half_size);
      const Eigen::Vector3f half = g.half_size.cwiseProduct (Eigen::Vector3f (std::exp (o.size_sigma * n01 (rng)),
                                                                              std::exp (o.size_sigma * n01 (rng)),
                                                                              std::exp (o.size_sigma * n01 (rng))));
      out.push_back (OrientedBox3D::fromYaw (g.centroid + g.basis.transpose () * local,
                                             g.yaw () + o.yaw_sigma * n01 (rng), half.cwiseMax (0.02f)));
    }
  const std::vector<AnchorType> types = paperAnchorTypes ();
  const VoxelGrid scene = VoxelGrid::sceneDefault ();
  const Eigen::Vector3f extent = scene.voxel_size * scene.dims.cast<float> ();
  const Eigen::Matrix3f R = Eigen::AngleAxisf (rpnRoomYaw (room_yaw), Eigen::Vector3f::UnitZ ()).toRotationMatrix ();
  for (int k = 0; k < o.random_boxes; ++k) {
    const AnchorType& t = types[static_cast<std::size_t> (rng () % types.size ())];
    const Eigen::Vector3f room (scene.origin + Eigen::Vector3f (u01 (rng), u01 (rng), u01 (rng)).cwiseProduct (extent));
    const float yaw = rpnRoomYaw (room_yaw) + (rng () % 2 ? 0.f : static_cast<float> (M_PI / 2));
    out.push_back (OrientedBox3D::fromYaw (R * room, yaw, 0.5f * t.size));
  }
  return out;
}

ORNLabels
ornLabelProposals (const OrientedBox3DVector& proposals, const OrientedBox3DVector& truth, float positive_iou)
{
  ORNLabels l;
  l.label.assign (proposals.size (), 0);
  l.gt.assign (proposals.size (), -1);
  l.iou.assign (proposals.size (), 0.f);
  for (std::size_t i = 0; i < proposals.size (); ++i)
    for (std::size_t j = 0; j < truth.size (); ++j) {
      if (truth[j].label < 1 || truth[j].label > kNumClasses)
        continue;
      const float v = static_cast<float> (iou3d (proposals[i], truth[j]));
      if (v > l.iou[i]) {
        l.iou[i] = v;
        if (v >= positive_iou) {
          l.label[i] = truth[j].label;
          l.gt[i] = static_cast<int> (j);
        }
      }
    }
  return l;
}

BoxRegressionNormalization
ornTargetNormalization (const std::vector<std::pair<int, Eigen::Matrix<float, 6, 1>>>& targets, int min_samples)
{
  BoxRegressionNormalization n = BoxRegressionNormalization::identity ();
  std::vector<Eigen::Matrix<double, 6, 1>> sum (kNumOrnClasses + 1, Eigen::Matrix<double, 6, 1>::Zero ()),
      sq (kNumOrnClasses + 1, Eigen::Matrix<double, 6, 1>::Zero ());
  std::vector<int> count (kNumOrnClasses + 1, 0);
  for (const auto& t : targets) {
    if (t.first < 1 || t.first > kNumClasses || !t.second.allFinite ())
      continue;
    const Eigen::Matrix<double, 6, 1> v = t.second.cast<double> ();
    for (int c : {t.first, kNumOrnClasses}) { // the class and the pool of all classes
      sum[c] += v;
      sq[c] += v.cwiseProduct (v);
      ++count[c];
    }
  }
  if (count[kNumOrnClasses] < 2)
    return n;
  for (int c = 1; c <= kNumClasses; ++c) {
    const int s = count[c] >= std::max (2, min_samples) ? c : kNumOrnClasses;
    const Eigen::Matrix<double, 6, 1> mean = sum[s] / count[s];
    const Eigen::Matrix<double, 6, 1> var = (sq[s] / count[s] - mean.cwiseProduct (mean)).cwiseMax (0.0);
    for (int k = 0; k < 6; ++k) {
      n.mean[6 * c + k] = static_cast<float> (mean[k]);
      n.stddev[6 * c + k] = std::max (1e-3f, static_cast<float> (std::sqrt (var[k])));
    }
  }
  return n;
}

nlohmann::json
ornTrainingSpec (const nlohmann::json& spec, const ORNModelConfig& config, int batch, int images)
{
  nlohmann::json s = ornSpecWithInputs (spec, config, batch);
  if (config.hasImage ())
    s = nets_detail::specWithInputs (s, {{kORNImageBlob, {images, 3, config.image_height, config.image_width}}}, {},
                                     "pcl::dss::ornTrainingSpec");
  auto& L = s["layers"];
  for (auto& layer : L) {
    if (layer["name"] == kORNScoreBlob && !layer["params"].contains ("weight_std"))
      layer["params"]["weight_std"] = 0.01;
    if (layer["name"] == kORNBBoxBlob && !layer["params"].contains ("weight_std"))
      layer["params"]["weight_std"] = 0.001;
  }
  const Shape offsets{batch, 6 * kNumOrnClasses};
  L.push_back ({{"name", "label"}, {"type", "Input"}, {"tops", {"label"}}, {"params", {{"shape", {batch}}}}});
  L.push_back (
      {{"name", "bbox_target"}, {"type", "Input"}, {"tops", {"bbox_target"}}, {"params", {{"shape", offsets}}}});
  L.push_back (
      {{"name", "bbox_weight"}, {"type", "Input"}, {"tops", {"bbox_weight"}}, {"params", {{"shape", offsets}}}});
  L.push_back ({{"name", "cls_loss"},
                {"type", "SoftmaxWithLoss"},
                {"bottoms", {kORNScoreBlob, "label"}},
                {"tops", {"cls_loss"}},
                {"params", {{"normalization", "valid"}}}});
  L.push_back ({{"name", "reg_loss"},
                {"type", "SmoothL1Loss"},
                {"bottoms", {kORNBBoxBlob, "bbox_target", "bbox_weight"}},
                {"tops", {"reg_loss"}},
                {"params", {{"normalization", "batch"}}}});
  return s;
}

nlohmann::json
ORNIterationStats::toJson () const
{
  return {{"iteration", iteration},
          {"loss", loss},
          {"cls_loss", cls_loss},
          {"reg_loss", reg_loss},
          {"lr", lr},
          {"accuracy", accuracy},
          {"time_s", time_s},
          {"step_s", step_s},
          {"data_wait_s", data_wait_s},
          {"positives", positives},
          {"negatives", negatives}};
}

struct ORNTrainer::Impl
{
  ORNTrainingSource::Ptr source;
  RegionProposalNetwork::Ptr rpn;
  std::mutex rpn_mutex;
  nlohmann::json base_spec;
  ORNModelConfig config; ///< options.model with the statistics once computed
  bool stats_ready = false;
  Net::Ptr net;
  std::unique_ptr<SGDSolver> solver;
  std::shared_ptr<gpu::Context> context;
  std::unique_ptr<nets_detail::TSDFInputBuilder> gpu_volumes;          ///< CUDA training
  std::vector<std::unique_ptr<nets_detail::TSDFInputBuilder>> volumes; ///< CPU training: one per data thread
  std::vector<std::uint8_t> upload;
  std::atomic<bool> stop{false};

  /** Proposals of image \a im: the RPN's or the fallback (seeded by \a seed), and the ground truth itself. */
  OrientedBox3DVector
  proposals (const ORNTrainingImage& im, const ORNTrainerOptions& o, std::uint64_t seed)
  {
    OrientedBox3DVector p;
    if (rpn) {
      std::lock_guard<std::mutex> lk (rpn_mutex);
      p = rpn->compute (im.image.points.data (), im.image.camera, im.image.room_yaw).boxes;
    } else
      p = ornJitteredProposals (im.image.boxes, im.image.room_yaw, o.jitter, seed);
    for (const OrientedBox3D& g : im.image.boxes)
      if (g.label >= 1 && g.label <= kNumClasses)
        p.push_back (g);
    for (OrientedBox3D& b : p) {
      b.label = 0;
      b.name.clear ();
    }
    return p;
  }

  nlohmann::json
  trainerMeta (const ORNTrainerOptions& o) const
  {
    nlohmann::json model = o.model.toJson ();
    model.erase ("box_regression"); // computed by the trainer: kept in the checkpoint, not compared
    model.erase ("class_sizes");
    model.erase ("training");
    return {{"source", source->describe ()},
            {"seed", o.seed},
            {"images_per_batch", o.images_per_batch},
            {"proposals_per_batch", o.proposals_per_batch},
            {"positive_fraction", o.positive_fraction},
            {"positive_iou", o.positive_iou},
            {"stats_images", o.stats_images},
            {"net", net->name ()},
            {"proposals", rpn ? rpn->config ().toJson () : nlohmann::json ("jittered ground truth")},
            {"model", model}};
  }
};

ORNTrainer::ORNTrainer (const nlohmann::json& spec, ORNTrainingSource::Ptr source, const ORNTrainerOptions& options,
                        RegionProposalNetwork::Ptr rpn)
    : options_ (options)
{
  options_.model.validate ("ORNTrainer");
  if (!source || source->size () == 0)
    DSS_THROW (InvalidInput, kWhere, "no training images");
  if (options_.images_per_batch < 1 || options_.data_threads < 1 || options_.queue_capacity < 1
      || options_.proposals_per_batch < options_.images_per_batch
      || options_.proposals_per_batch % options_.images_per_batch != 0)
    DSS_THROW (InvalidInput, kWhere,
               "images_per_batch, data_threads and queue_capacity must be positive, proposals_per_batch a multiple "
               "of images_per_batch");
  if (!(options_.positive_fraction >= 0.f && options_.positive_fraction <= 1.f)
      || !(options_.positive_iou > 0.f && options_.positive_iou <= 1.f) || options_.stats_images < 1)
    DSS_THROW (InvalidInput, kWhere, "positive_fraction in [0, 1], positive_iou in (0, 1], stats_images >= 1");
  impl_ = std::make_unique<Impl> ();
  impl_->source = std::move (source);
  impl_->rpn = std::move (rpn);
  impl_->config = options_.model;
  impl_->base_spec = ornSpecWithInputs (spec, options_.model, 1);
  const ORNRunOptions& run = options_.run;
  impl_->context = nets_detail::TSDFInputBuilder::contextFor (run.device, run.device_index, run.context, kWhere);
  if (run.device == TSDFDevice::CUDA)
    impl_->gpu_volumes
        = std::make_unique<nets_detail::TSDFInputBuilder> (TSDFDevice::CUDA, run.threads, impl_->context, kWhere);
  else
    for (int w = 0; w < options_.data_threads; ++w)
      impl_->volumes.push_back (std::make_unique<nets_detail::TSDFInputBuilder> (
          TSDFDevice::CPU, options_.data_threads_inner, nullptr, kWhere));
  Backend::Ptr backend
      = run.device == TSDFDevice::CUDA ? makeCUDABackend (run.storage, impl_->context) : makeCPUBackend (run.threads);
  impl_->net = std::make_shared<Net> (
      ornTrainingSpec (spec, options_.model, options_.proposals_per_batch, options_.images_per_batch), backend,
      Phase::Train, options_.seed);
  impl_->solver = nets_detail::makeTrainingSolver (impl_->net, options_.solver, options_.seed);
}

ORNTrainer::~ORNTrainer () = default;

Net&
ORNTrainer::net ()
{
  return *impl_->net;
}

SGDSolver&
ORNTrainer::solver ()
{
  return *impl_->solver;
}

std::int64_t
ORNTrainer::iteration () const
{
  return impl_->solver->iteration ();
}

void
ORNTrainer::requestStop ()
{
  impl_->stop = true;
}

const ORNModelConfig&
ORNTrainer::modelConfig ()
{
  Impl& I = *impl_;
  if (I.stats_ready)
    return I.config;
  std::vector<std::pair<int, Eigen::Matrix<float, 6, 1>>> targets;
  OrientedBox3DVector boxes;
  const std::size_t n = std::min (I.source->size (), static_cast<std::size_t> (options_.stats_images));
  for (std::size_t i = 0; i < n; ++i) {
    const ORNTrainingImage im = I.source->image (i);
    const OrientedBox3DVector p = I.proposals (im, options_, hashSeed (options_.seed + 1, i));
    const ORNLabels l = ornLabelProposals (p, im.image.boxes, options_.positive_iou);
    for (std::size_t j = 0; j < p.size (); ++j)
      if (l.label[j] > 0)
        targets.emplace_back (l.label[j], AnchorSet::encode (p[j], im.image.boxes[static_cast<std::size_t> (l.gt[j])]));
    for (const OrientedBox3D& b : im.image.boxes)
      if (b.label >= 1 && b.label <= kNumClasses)
        boxes.push_back (b);
  }
  I.config.normalization = ornTargetNormalization (targets);
  I.config.sizes = ClassSizeStats::fromBoxes (boxes);
  I.stats_ready = true;
  return I.config;
}

void
ORNTrainer::train (std::int64_t until, const std::function<void (const ORNIterationStats&)>& on_iteration)
{
  Impl& I = *impl_;
  I.stop = false;
  if (I.solver->iteration () >= until)
    return;
  const ORNModelConfig cfg = modelConfig ();
  const int images = options_.images_per_batch;
  const int per_image = options_.proposals_per_batch / images;
  const bool cuda = options_.run.device == TSDFDevice::CUDA;
  const float sx = cfg.hasImage () ? static_cast<float> (cfg.image_width) : 0.f;
  const float sy = cfg.hasImage () ? static_cast<float> (cfg.image_height) : 0.f;
  auto make = [&] (std::int64_t k, int worker) {
    Prepared p;
    const std::size_t scene = nets_detail::epochOrder (k, I.source->size (), options_.seed);
    try {
      p.image = I.source->image (scene);
      const RPNTrainingImage& im = p.image.image;
      if ((cfg.hasImage () || cfg.encoding == TSDFEncoding::DIRECTIONAL_RGB)
          && p.image.rgb.size () != im.points.size ()) // 3 bytes and 3 floats a pixel
        DSS_THROW (InvalidInput, kWhere, "the model needs colour and the image has none registered to the depth");
      const std::uint64_t seed = hashSeed (options_.seed, static_cast<std::uint64_t> (k));
      const OrientedBox3DVector props = I.proposals (p.image, options_, seed);
      const ORNLabels l = ornLabelProposals (props, im.boxes, options_.positive_iou);
      std::vector<std::size_t> pos, neg;
      for (std::size_t j = 0; j < props.size (); ++j)
        (l.label[j] > 0 ? pos : neg).push_back (j);
      std::mt19937_64 rng (hashSeed (seed, 0x0511));
      std::shuffle (pos.begin (), pos.end (), rng);
      std::shuffle (neg.begin (), neg.end (), rng);
      const std::size_t want_pos = static_cast<std::size_t> (std::lround (options_.positive_fraction * per_image));
      std::vector<std::size_t> pick (pos.begin (), pos.begin () + std::min (pos.size (), want_pos));
      p.positives = static_cast<int> (pick.size ());
      // negatives fill the rest (drawn again when there are too few; positives when there are none)
      const std::vector<std::size_t>& fill = neg.empty () ? pos : neg;
      for (std::size_t j = 0; pick.size () < static_cast<std::size_t> (per_image); ++j)
        pick.push_back (j < fill.size () ? fill[j] : fill[rng () % fill.size ()]);
      p.negatives = per_image - p.positives;
      p.label.resize (pick.size ());
      p.target.assign (pick.size () * 6 * kNumOrnClasses, 0.f);
      p.weight.assign (pick.size () * 6 * kNumOrnClasses, 0.f);
      for (std::size_t j = 0; j < pick.size (); ++j) {
        const std::size_t q = pick[j];
        p.sampled.push_back (props[q]);
        const int c = l.label[q];
        p.label[j] = static_cast<float> (c);
        if (c > 0) {
          const Eigen::Matrix<float, 6, 1> t
              = AnchorSet::encode (props[q], im.boxes[static_cast<std::size_t> (l.gt[q])]);
          for (int d = 0; d < 6; ++d) {
            const std::size_t at = (j * kNumOrnClasses + c) * 6 + d;
            p.target[at] = (t[d] - cfg.normalization.mean[6 * c + d]) / cfg.normalization.stddev[6 * c + d];
            p.weight[at] = 1.f;
          }
        }
      }
      if (cfg.hasImage ()) {
        const std::vector<Eigen::Vector4f> boxes = proposalImageBoxes (im.points.data (), im.camera, p.sampled);
        const float fx = sx / im.camera.width, fy = sy / im.camera.height;
        for (const Eigen::Vector4f& b : boxes)
          p.rois.insert (p.rois.end (), {b[0] * fx, b[1] * fy, std::max (b[0] * fx, b[2] * fx - 1.f),
                                         std::max (b[1] * fy, b[3] * fy - 1.f)});
        p.image_input
            = ornImageInput (p.image.rgb.data (), im.camera.width, im.camera.height, cfg.image_width, cfg.image_height);
      }
      if (!cuda) {
        TSDFFrame tf = tsdfFrameFromUpright (im.points.data (), im.camera);
        tf.rgb = p.image.rgb.empty () ? nullptr : p.image.rgb.data ();
        I.volumes[static_cast<std::size_t> (worker)]->computeHost (
            tf, gridsFromBoxes (p.sampled, cfg.padding, cfg.dims), cfg.dims, ornTSDFOptions (cfg, 0), p.volume);
      }
    } catch (const Exception& e) {
      DSS_THROW (InvalidInput, kWhere,
                 "training image " + std::to_string (scene) + " ('" + p.image.image.name + "'): " + e.what ());
    }
    return p;
  };
  nets_detail::OrderedWorkQueue<Prepared> queue (make, options_.data_threads, options_.queue_capacity,
                                                 I.solver->iteration () * images);
  std::ofstream log = nets_detail::openTrainingLog (options_.log_path);
  Net& net = *I.net;
  const std::size_t B = static_cast<std::size_t> (options_.proposals_per_batch);
  std::vector<float> label (B), target (B * 6 * kNumOrnClasses), weight (B * 6 * kNumOrnClasses), rois, image;
  const auto start = Clock::now ();
  double total_wait = 0;
  while (I.solver->iteration () < until && !I.stop) {
    const auto t0 = Clock::now ();
    ORNIterationStats st;
    rois.clear ();
    image.clear ();
    for (int b = 0; b < images; ++b) {
      const auto tw = Clock::now ();
      Prepared p = queue.take ();
      st.data_wait_s += secondsSince (tw);
      const std::size_t first = static_cast<std::size_t> (b) * per_image;
      Tensor& input = net.blob (kORNInputBlob).data;
      if (cuda) {
        const RPNTrainingImage& im = p.image.image;
        TSDFFrame tf = tsdfFrameFromUpright (im.points.data (), im.camera);
        tf.rgb = p.image.rgb.empty () ? nullptr : p.image.rgb.data ();
        I.gpu_volumes->compute (tf, gridsFromBoxes (p.sampled, cfg.padding, cfg.dims), cfg.dims,
                                ornTSDFOptions (cfg, 0), input.dtype () == DType::Float16, false);
        I.gpu_volumes->copyInto (0, static_cast<std::size_t> (per_image), input, static_cast<int> (first));
      } else
        nets_detail::TSDFInputBuilder::copyHostInto (p.volume, 0, static_cast<std::size_t> (per_image), input,
                                                     static_cast<int> (first), kWhere);
      std::copy (p.label.begin (), p.label.end (), label.begin () + first);
      std::copy (p.target.begin (), p.target.end (), target.begin () + first * 6 * kNumOrnClasses);
      std::copy (p.weight.begin (), p.weight.end (), weight.begin () + first * 6 * kNumOrnClasses);
      if (cfg.hasImage ()) {
        for (std::size_t j = 0; j < static_cast<std::size_t> (per_image); ++j) {
          rois.push_back (static_cast<float> (b));
          rois.insert (rois.end (), p.rois.begin () + 4 * j, p.rois.begin () + 4 * j + 4);
        }
        image.insert (image.end (), p.image_input.begin (), p.image_input.end ());
      }
      st.positives += p.positives;
      st.negatives += p.negatives;
    }
    nets_detail::copyToBlob (label, net.blob ("label").data, I.upload, kWhere);
    nets_detail::copyToBlob (target, net.blob ("bbox_target").data, I.upload, kWhere);
    nets_detail::copyToBlob (weight, net.blob ("bbox_weight").data, I.upload, kWhere);
    if (cfg.hasImage ()) {
      nets_detail::copyToBlob (rois, net.blob (kORNRoisBlob).data, I.upload, kWhere);
      nets_detail::copyToBlob (image, net.blob (kORNImageBlob).data, I.upload, kWhere);
    }
    st.lr = I.solver->learningRate ();
    st.loss = I.solver->step ();
    st.cls_loss = net.blob ("cls_loss").data.toVector ()[0];
    st.reg_loss = net.blob ("reg_loss").data.toVector ()[0];
    const std::vector<float> scores = net.blob (kORNScoreBlob).data.toVector ();
    int correct = 0;
    for (std::size_t i = 0; i < B; ++i) {
      const float* s = scores.data () + i * kNumOrnClasses;
      correct += static_cast<int> (std::max_element (s, s + kNumOrnClasses) - s) == static_cast<int> (label[i]);
    }
    st.accuracy = static_cast<float> (correct) / static_cast<float> (B);
    nets_detail::finishTrainingIteration (st, *I.solver, t0, start, total_wait, log, on_iteration);
  }
}

void
ORNTrainer::saveCheckpoint (const std::string& path, const nlohmann::json& extra)
{
  const ORNModelConfig& c = modelConfig ();
  const nlohmann::json model = c.toJson ();
  const nlohmann::json wrapped
      = {{"caller", extra},
         {"stats", {{"box_regression", model["box_regression"]}, {"class_sizes", model["class_sizes"]}}}};
  nets_detail::saveTrainingCheckpoint (*impl_->solver, path, kCheckpointKind, impl_->trainerMeta (options_), wrapped,
                                       options_.checkpoint_part_bytes);
}

nlohmann::json
ORNTrainer::loadCheckpoint (const std::string& path)
{
  const nlohmann::json wrapped
      = nets_detail::loadTrainingCheckpoint (*impl_->solver, path, kCheckpointKind, impl_->trainerMeta (options_));
  if (!wrapped.contains ("stats") || !wrapped.contains ("caller"))
    throw IOError (path, "not an ORN training checkpoint (no statistics)");
  nlohmann::json model = options_.model.toJson ();
  model["box_regression"] = wrapped["stats"]["box_regression"];
  model["class_sizes"] = wrapped["stats"]["class_sizes"];
  impl_->config = ORNModelConfig::fromJson (model, path);
  impl_->stats_ready = true;
  if (!options_.log_path.empty ())
    nets_detail::truncateTrainingLog (options_.log_path, iteration ());
  return wrapped["caller"];
}

void
ORNTrainer::saveModel (const std::string& folder, const nlohmann::json& training)
{
  ORNModelConfig config = modelConfig ();
  config.training = training.is_object () ? training : nlohmann::json::object ();
  config.training["source"] = impl_->source->describe ();
  config.training["seed"] = options_.seed;
  config.training["iterations"] = iteration ();
  config.training["images_per_batch"] = options_.images_per_batch;
  config.training["proposals_per_batch"] = options_.proposals_per_batch;
  config.training["proposals"] = impl_->rpn ? "rpn" : "jittered ground truth";
  config.training["solver"] = impl_->solver->params ().toJson ();
  config.training["device"] = options_.run.device == TSDFDevice::CUDA ? "cuda" : "cpu";
  const Net& net = *impl_->net;
  atomicWriteFolder (folder, [&] (const std::string& tmp) {
    ObjectRecognitionNetwork::writeModelFiles (tmp, impl_->base_spec, config, net);
  });
}

} // namespace dss
} // namespace pcl
