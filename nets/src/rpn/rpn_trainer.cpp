/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "rpn_data_queue.h"
#include "rpn_volume.h"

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

using Clock = std::chrono::steady_clock;

double
secondsSince (Clock::time_point t0)
{
  return std::chrono::duration<double> (Clock::now () - t0).count ();
}

/** splitmix64 of a ^ mixed b: the per-image seeds and per-epoch permutations. */
std::uint64_t
hashSeed (std::uint64_t a, std::uint64_t b)
{
  std::uint64_t z = a ^ (b * 0xd6e8feb86659fd93ull + 0x632be59bd9b4e019ull);
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/** FNV-1a 64 of \a bytes as 16 hex digits: the checkpoint's checksum. */
std::string
checksum (const std::vector<std::uint8_t>& bytes)
{
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::uint8_t b : bytes)
    h = (h ^ b) * 0x100000001b3ull;
  char s[17];
  std::snprintf (s, sizeof (s), "%016llx", static_cast<unsigned long long> (h));
  return s;
}

/** The checksum of \a f without its "checksum" and "parts" entries. */
std::string
checkpointChecksum (WeightFile f)
{
  f.metadata.erase ("checksum");
  f.metadata.erase ("parts");
  return checksum (serializeSafetensors (f));
}

std::string
partPath (const std::string& path, std::size_t i)
{
  return path + ".part" + std::to_string (i);
}

/** Write \a f as <path> (every metadata entry, "parts" = N, the first tensors) and <path>.part1 .. N-1 (the
 * following tensors, in order), each at most \a limit bytes of tensor data; the parts first, the main file last. */
void
writeCheckpointParts (const std::string& path, const WeightFile& f, std::size_t limit)
{
  std::vector<WeightFile> parts (1);
  std::size_t bytes = 0;
  for (const WeightRecord& r : f.tensors) {
    if (limit > 0 && bytes > 0 && bytes + r.bytes.size () > limit) {
      parts.emplace_back ();
      bytes = 0;
    }
    parts.back ().tensors.push_back (r);
    bytes += r.bytes.size ();
  }
  for (std::size_t i = 1; i < parts.size (); ++i) {
    parts[i].metadata["part_of"] = path.substr (path.find_last_of ('/') + 1);
    parts[i].metadata["part"] = std::to_string (i);
    writeSafetensors (partPath (path, i), parts[i]);
  }
  parts[0].metadata = f.metadata;
  parts[0].metadata["parts"] = std::to_string (parts.size ());
  writeSafetensors (path, parts[0]);
}

/** The checkpoint of writeCheckpointParts, its parts joined again (checksum not checked here). */
WeightFile
readCheckpointParts (const std::string& path)
{
  WeightFile f = readSafetensors (path);
  const auto it = f.metadata.find ("parts");
  const std::size_t n = it == f.metadata.end () ? 1 : std::strtoul (it->second.c_str (), nullptr, 10);
  if (n < 1 || n > 10000)
    throw IOError (path, "bad \"parts\" metadata '" + it->second + "'");
  for (std::size_t i = 1; i < n; ++i) {
    const std::string pp = partPath (path, i);
    WeightFile p = readSafetensors (pp); // IOError naming the missing or damaged part
    for (WeightRecord& r : p.tensors)
      f.tensors.push_back (std::move (r));
  }
  return f;
}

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
    const std::size_t n = source->size ();
    const std::uint64_t epoch = static_cast<std::uint64_t> (k) / n;
    std::vector<std::size_t> perm (n);
    for (std::size_t i = 0; i < n; ++i)
      perm[i] = i;
    std::mt19937_64 rng (hashSeed (seed, epoch));
    for (std::size_t j = n; j > 1; --j)
      std::swap (perm[j - 1], perm[rng () % j]);
    return perm[static_cast<std::uint64_t> (k) % n];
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
  SolverParams sp = options_.solver;
  sp.seed = options_.seed;
  impl_->solver = std::make_unique<SGDSolver> (impl_->net, sp);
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
  rpn_detail::OrderedWorkQueue<Prepared> queue (make, options_.data_threads, options_.queue_capacity,
                                                I.solver->iteration () * B);
  std::ofstream log;
  if (!options_.log_path.empty ()) {
    log.open (options_.log_path, std::ios::app);
    if (!log)
      throw IOError (options_.log_path, "cannot open the training log for appending");
  }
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
    total_wait += st.data_wait_s;
    st.iteration = I.solver->iteration ();
    st.step_s = secondsSince (t0);
    st.time_s = secondsSince (start);
    st.total_wait_s = total_wait;
    if (log.is_open ()) {
      log << st.toJson ().dump () << "\n";
      log.flush ();
    }
    if (on_iteration)
      on_iteration (st);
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
  const std::string tmp = temporaryPathFor (path);
  WeightFile f;
  try {
    impl_->solver->saveCheckpoint (tmp);
    f = readSafetensors (tmp);
  } catch (...) {
    std::remove (tmp.c_str ());
    throw;
  }
  std::remove (tmp.c_str ());
  f.metadata["rpn_trainer"] = impl_->trainerMeta (options_).dump ();
  f.metadata["rpn_trainer_extra"] = extra.dump ();
  f.metadata["checksum"] = checkpointChecksum (f);
  writeCheckpointParts (path, f, options_.checkpoint_part_bytes);
}

nlohmann::json
RPNTrainer::loadCheckpoint (const std::string& path)
{
  const WeightFile f = readCheckpointParts (path);
  const auto sum = f.metadata.find ("checksum");
  if (sum == f.metadata.end ())
    throw IOError (path, "not an RPN training checkpoint (no checksum)");
  if (sum->second != checkpointChecksum (f))
    throw IOError (path, "checksum mismatch: the checkpoint is damaged");
  const auto meta = f.metadata.find ("rpn_trainer");
  if (meta == f.metadata.end ())
    throw IOError (path, "not an RPN training checkpoint (no rpn_trainer metadata)");
  nlohmann::json theirs;
  try {
    theirs = nlohmann::json::parse (meta->second);
  } catch (const nlohmann::json::exception& e) {
    throw IOError (path, std::string ("bad rpn_trainer metadata: ") + e.what ());
  }
  const nlohmann::json ours = impl_->trainerMeta (options_);
  for (auto it = ours.begin (); it != ours.end (); ++it)
    if (!theirs.contains (it.key ()) || theirs[it.key ()] != it.value ())
      throw IOError (path, "the checkpoint was made with another " + it.key () + " ("
                               + (theirs.contains (it.key ()) ? theirs[it.key ()].dump () : std::string ("none"))
                               + ", this run: " + it.value ().dump () + "): resuming would not continue that run");
  nlohmann::json extra = nlohmann::json::object ();
  const auto ex = f.metadata.find ("rpn_trainer_extra");
  if (ex != f.metadata.end ())
    extra = nlohmann::json::parse (ex->second, nullptr, false);
  if (extra.is_discarded ())
    throw IOError (path, "bad rpn_trainer_extra metadata (not JSON)");
  if (f.metadata.count ("parts") && f.metadata.at ("parts") != "1") {
    // SGDSolver reads one file: the joined checkpoint goes through a temporary file next to the parts
    const std::string tmp = temporaryPathFor (path);
    try {
      WeightFile joined = f;
      joined.metadata.erase ("parts");
      writeSafetensors (tmp, joined);
      impl_->solver->loadCheckpoint (tmp);
    } catch (...) {
      std::remove (tmp.c_str ());
      throw;
    }
    std::remove (tmp.c_str ());
  } else
    impl_->solver->loadCheckpoint (path);
  if (options_.log_path.empty ())
    return extra;
  std::ifstream in (options_.log_path);
  if (!in)
    return extra;
  std::string line, kept;
  while (std::getline (in, line)) {
    try {
      if (nlohmann::json::parse (line).at ("iteration").get<std::int64_t> () > iteration ())
        continue;
    } catch (const nlohmann::json::exception&) {
      continue; // a line cut off by an interrupted run
    }
    kept += line + "\n";
  }
  in.close ();
  atomicWriteString (options_.log_path, kept);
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
