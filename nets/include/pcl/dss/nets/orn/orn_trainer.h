/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/detection_postprocess.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/orn/object_recognition_network.h>
#include <pcl/dss/nets/orn/orn_model.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/nets/rpn/rpn_trainer.h>
#include <pcl/dss/nets/solver.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief One ORN training image: the RPN's (the upright cloud, camera, amodal boxes, room yaw) and its colour. */
struct ORNTrainingImage
{
  RPNTrainingImage image;
  std::vector<std::uint8_t> rgb; ///< 8-bit RGB registered to the depth (3 bytes a pixel; empty: no colour)
};

/** \brief Where ORN training images come from. */
class ORNTrainingSource
{
public:
  using Ptr = std::shared_ptr<ORNTrainingSource>;
  virtual ~ORNTrainingSource () = default;
  /** \brief Number of images. */
  virtual std::size_t
  size () const = 0;
  /** \brief Image \a index in [0, size ()); throws on an image that cannot be made (naming it). */
  virtual ORNTrainingImage
  image (std::size_t index) const = 0;
  /** \brief One line naming the source and its parameters (recorded in checkpoints and model.json). */
  virtual std::string
  describe () const = 0;
};

/** \brief Synthetic scenes 0 .. n-1 of a generator, made in memory (no PCL or OpenCV: the GPU machine's source). */
class SyntheticORNSource : public ORNTrainingSource
{
public:
  SyntheticORNSource (const SyntheticSceneGenerator::Params& params, std::size_t num_scenes);
  std::size_t
  size () const override
  {
    return rpn_.size ();
  }
  ORNTrainingImage
  image (std::size_t index) const override;
  std::string
  describe () const override
  {
    return rpn_.describe ();
  }

private:
  SyntheticRPNSource rpn_;
  SyntheticSceneGenerator generator_;
};

/** \brief Proposals without an RPN (the fallback, docs/orn.md): each ground-truth box jittered, and random boxes of
 * the anchor sizes in the scene volume, oriented by the room. */
struct ORNJitterOptions
{
  int per_box = 24;           ///< jittered copies of each ground-truth box
  float centre_sigma = 0.25f; ///< centre shift, in units of the box's half-sizes (Gaussian)
  float size_sigma = 0.2f;    ///< log half-size change (Gaussian)
  float yaw_sigma = 0.15f;    ///< yaw change in radians (Gaussian)
  int random_boxes = 150;     ///< boxes of the anchor sizes anywhere in the scene volume
};

/** \brief The fallback proposals of \a truth (upright frame, room yaw \a room_yaw) drawn from \a seed. */
OrientedBox3DVector
ornJitteredProposals (const OrientedBox3DVector& truth, float room_yaw, const ORNJitterOptions& options,
                      std::uint64_t seed);

/** \brief Labels of proposals: the class of the ground truth a proposal overlaps most if that IoU is at least
 * \a positive_iou, else 0 (background); gt: that ground truth's index (-1 for background). Ground truth of label 0
 * ("other") never makes a positive. */
struct ORNLabels
{
  std::vector<int> label;
  std::vector<int> gt;
  std::vector<float> iou; ///< the best IoU with a ground truth of a class 1..19
};

ORNLabels
ornLabelProposals (const OrientedBox3DVector& proposals, const OrientedBox3DVector& truth, float positive_iou = 0.25f);

/** \brief Per-class mean and stddev of regression targets (AnchorSet::encode (proposal, gt)) per label 1..19 from
 * \a targets (label, 6 offsets); a class with fewer than \a min_samples targets takes the statistics of all
 * classes, and no targets at all give the identity. Stddevs are at least 1e-3. */
BoxRegressionNormalization
ornTargetNormalization (const std::vector<std::pair<int, Eigen::Matrix<float, 6, 1>>>& targets, int min_samples = 10);

/** \brief The training net: \a spec's inputs for \a batch proposals from \a images images (the 2D branch's image
 * [images, 3, H, W]; rois' first value is the image's index), and "label" [batch] (0..19), "bbox_target" and
 * "bbox_weight" [batch, 120] with the losses "cls_loss" (softmax log loss) and "reg_loss" (smooth L1 over the
 * weighted offsets, divided by the batch). Heads without a "weight_std" start from Gaussians of std 0.01
 * (scores) and 0.001 (offsets). */
nlohmann::json
ornTrainingSpec (const nlohmann::json& spec, const ORNModelConfig& config, int batch, int images);

/** \brief What the ORN trainer does (DESIGN.md, ORN training). */
struct ORNTrainerOptions
{
  ORNModelConfig model; ///< TSDF, image size of the model being trained (the normalisation and sizes are computed)
  SolverParams solver = [] {
    SolverParams p;
    p.base_lr = 0.01f;
    return p;
  }();                             ///< SGD: lr 0.01, momentum 0.9, weight decay 5e-4
  int images_per_batch = 2;        ///< images a batch
  int proposals_per_batch = 384;   ///< proposals a batch (split evenly over the images)
  float positive_fraction = 0.25f; ///< positives : negatives 1 : 3 (fewer positives: padded with negatives)
  float positive_iou = 0.25f;      ///< IoU with a ground truth for a positive
  ORNJitterOptions jitter;         ///< the fallback proposals (no RPN)
  int stats_images = 100;          ///< images (0 ..) whose positives give the target normalisation and whose boxes
                                   ///< give the class size statistics
  std::uint64_t seed = 1;          ///< weight initialisation, image order, sampling, fallback proposals
  ORNRunOptions run;               ///< device, activation storage, threads of the net
  int data_threads = 1;            ///< CPU threads preparing images (scene, proposals, labels; the CPU TSDF)
  int data_threads_inner = 1;      ///< threads each of them uses
  int queue_capacity = 4;          ///< images prepared ahead of the training thread
  std::string log_path;            ///< JSON-lines log appended to each iteration ("": none)
  std::size_t checkpoint_part_bytes = 15u << 20; ///< largest checkpoint file (see RPNTrainerOptions)
};

/** \brief One training iteration. */
struct ORNIterationStats
{
  std::int64_t iteration = 0; ///< iterations done after this one
  float loss = 0.f, cls_loss = 0.f, reg_loss = 0.f;
  float lr = 0.f;
  float accuracy = 0.f; ///< share of the batch's proposals whose top score is their label
  double time_s = 0, step_s = 0, data_wait_s = 0, total_wait_s = 0;
  int positives = 0, negatives = 0; ///< sampled proposals of the batch

  nlohmann::json
  toJson () const;
};

/** \brief Trains an ObjectRecognitionNetwork on a source's images: per image the proposals of a trained RPN (or the
 * fallback of ornJitteredProposals), labels by IoU >= 0.25, proposals_per_batch a batch at 1 : 3, regression
 * targets normalised per class by statistics of a sample of training targets taken before training, class size
 * statistics of the training boxes; SGD; checkpoints with exact resume and a JSON-lines log as RPNTrainer. */
class ORNTrainer
{
public:
  using Ptr = std::shared_ptr<ORNTrainer>;

  /** \brief A trainer of \a spec (models/orn_*.json); \a rpn: the proposals' RPN (null: the fallback). The RPN is
   * run by the data threads one at a time. Throws InvalidInput for bad options or an empty source. */
  ORNTrainer (const nlohmann::json& spec, ORNTrainingSource::Ptr source, const ORNTrainerOptions& options,
              RegionProposalNetwork::Ptr rpn = nullptr);
  ~ORNTrainer ();
  ORNTrainer (const ORNTrainer&) = delete;
  ORNTrainer&
  operator= (const ORNTrainer&)
      = delete;

  /** \brief Train until iteration () == \a until or requestStop (); the statistics are computed first if not yet
   * (or loaded from a checkpoint). Rethrows a data thread's exception. */
  void
  train (std::int64_t until, const std::function<void (const ORNIterationStats&)>& on_iteration = {});
  void
  requestStop ();
  std::int64_t
  iteration () const;

  /** \brief The model's configuration with the normalisation and size statistics (computed when not yet). */
  const ORNModelConfig&
  modelConfig ();

  /** \brief Checkpoint as RPNTrainer's (the statistics included, so that a resumed run uses the same). */
  void
  saveCheckpoint (const std::string& path, const nlohmann::json& extra = nlohmann::json::object ());
  /** \brief Continue from a checkpoint; IOError naming the file for a damaged or foreign one. Returns its extra. */
  nlohmann::json
  loadCheckpoint (const std::string& path);
  /** \brief Write the model folder (ObjectRecognitionNetwork's format) atomically. */
  void
  saveModel (const std::string& folder, const nlohmann::json& training = nlohmann::json::object ());

  Net&
  net ();
  SGDSolver&
  solver ();
  const ORNTrainerOptions&
  options () const
  {
    return options_;
  }

private:
  struct Impl;
  ORNTrainerOptions options_;
  std::unique_ptr<Impl> impl_;
};

} // namespace dss
} // namespace pcl
