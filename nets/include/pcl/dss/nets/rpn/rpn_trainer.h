/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/frame.h>
#include <pcl/dss/common/rpn_targets.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/rpn/region_proposal_network.h>
#include <pcl/dss/nets/rpn/rpn_model.h>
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

/** \brief One training image of the RPN: an organised upright cloud, its camera, the ground truth and the room yaw
 * the anchors are turned by. */
struct RPNTrainingImage
{
  std::string name;          ///< frame name (for messages)
  CameraModel camera;        ///< intrinsics and Rtilt (camera -> upright)
  std::vector<float> points; ///< 3 floats a pixel, camera.width x camera.height, upright frame, NaN = missing
  OrientedBox3DVector boxes; ///< amodal ground truth, upright frame
  float room_yaw = 0.f;      ///< radians about +z

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief The organised upright cloud of \a frame (depthToPoints, depth beyond 8 m missing) with its boxes and
 * \a room_yaw. */
RPNTrainingImage
rpnTrainingImage (const RGBDFrame& frame, float room_yaw);

/** \brief Where RPNTrainer draws its images from. image () is called from several threads at once and must be a
 * pure function of the index (the trainer's resume relies on it).
 *
 * The synthetic generator in memory is one source (SyntheticRPNSource); a reader of SUN RGB-D-layout folders
 * belongs in a library with pcl_dss_io and implements this interface there (pcl_dss_nets builds without it). */
class RPNTrainingSource
{
public:
  using Ptr = std::shared_ptr<RPNTrainingSource>;
  using ConstPtr = std::shared_ptr<const RPNTrainingSource>;
  virtual ~RPNTrainingSource () = default;
  /** \brief Number of images. */
  virtual std::size_t
  size () const = 0;
  /** \brief Image \a index in [0, size ()); throws on an image that cannot be made (naming it). */
  virtual RPNTrainingImage
  image (std::size_t index) const = 0;
  /** \brief One line naming the source and its parameters (recorded in checkpoints and model.json). */
  virtual std::string
  describe () const = 0;
};

/** \brief Scenes 0 .. N-1 of a SyntheticSceneGenerator. The room yaw is the generator's ground truth
 * (SyntheticSceneInfo::room_yaw): the room estimation of pcl_dss_filters needs PCL, which the GPU machine lacks,
 * and on synthetic scenes it is within 2 degrees of the truth (docs/status.md). */
class SyntheticRPNSource : public RPNTrainingSource
{
public:
  SyntheticRPNSource (const SyntheticSceneGenerator::Params& params, std::size_t num_scenes);
  std::size_t
  size () const override
  {
    return num_scenes_;
  }
  RPNTrainingImage
  image (std::size_t index) const override;
  std::string
  describe () const override;

private:
  SyntheticSceneGenerator generator_;
  std::size_t num_scenes_;
};

/** \brief Settings of RPNTrainer (defaults: the paper's RPN training, DESIGN.md). */
struct RPNTrainerOptions
{
  RPNModelConfig model;         ///< grid, encoding, anchors, empty anchors of the model being trained
  SolverParams solver;          ///< SGD: lr 1e-3, momentum 0.9, weight decay 5e-4, x0.1 every step_size
  int images_per_batch = 2;     ///< images a batch
  AnchorLabelOptions labels;    ///< IoU thresholds of the label assignment
  AnchorSampleOptions sampling; ///< 256 anchors an image, 1:1 (its seed is replaced per image, see seed)
  std::uint64_t seed = 1;       ///< weight initialisation, image order (a permutation per epoch), sampling
  RPNRunOptions run;            ///< device, activation storage, threads of the net
  int data_threads = 1;         ///< CPU threads preparing images (scene, labels, sampling; the CPU TSDF)
  int data_threads_inner = 1;   ///< OpenMP threads each of them uses
  int queue_capacity = 4;       ///< images prepared ahead of the training thread (a bounded queue)
  std::string log_path;         ///< JSON-lines log appended to each iteration ("": none)
  /** Largest checkpoint file: a larger checkpoint is split into <path>, <path>.part1, ... of at most this many bytes
   * each (a tensor larger than that alone in its part); 0: one file. Default 15 MiB, under the device's 16 MiB a file
   * (the compact RPN's 12.4 MiB stay one file, the paper RPN's 64 MiB become five). */
  std::size_t checkpoint_part_bytes = 15u << 20;
};

/** \brief What one iteration did (one line of the JSON log). */
struct RPNIterationStats
{
  std::int64_t iteration = 0;       ///< iterations done after this one
  float loss = 0.f;                 ///< weighted sum of the four losses
  float cls_loss[2] = {0, 0};       ///< softmax log loss per level
  float reg_loss[2] = {0, 0};       ///< smooth L1 per level
  float lr = 0.f;                   ///< learning rate this iteration used
  double time_s = 0;                ///< wall time since train () started
  double step_s = 0;                ///< wall time of this iteration
  double data_wait_s = 0;           ///< of it, time the training thread waited for prepared images
  double total_wait_s = 0;          ///< waiting since train () started
  int positives = 0, negatives = 0; ///< sampled anchors of the batch
  double removed_share = 0;         ///< mean share of empty anchors over the batch

  /** \brief The log line's object. */
  nlohmann::json
  toJson () const;
};

/** \brief Trains a RegionProposalNetwork: images from an RPNTrainingSource prepared on CPU threads ahead of the
 * training thread (bounded queue), per image the upright cloud -> empty anchors (3D integral image) -> labels ->
 * 256 sampled anchors (1:1) and their targets; the scene TSDF on the CPU workers, or on the GPU in the training
 * thread when the device is CUDA (fed to the net device to device); two images a batch through the two-level loss
 * (rpnTrainingSpec) and SGDSolver.
 *
 * Image k (k = iteration x images_per_batch + b) is scene perm_e (k mod N) of epoch e = k / N, perm_e a
 * permutation drawn from (seed, e), and its anchors are sampled with the seed (seed, k): the data is a pure
 * function of (seed, k), so a run resumed from a checkpoint sees exactly the images and samples an uninterrupted
 * run would, and (on the same device and threads) ends with bit-identical weights.
 */
class RPNTrainer
{
public:
  using Ptr = std::shared_ptr<RPNTrainer>;

  /** \brief A trainer of the net \a spec (models/rpn_*.json; its input is set from options.model) with weights
   * initialised from options.seed. Throws InvalidInput for bad options or an empty source. */
  RPNTrainer (const nlohmann::json& spec, RPNTrainingSource::Ptr source, const RPNTrainerOptions& options);
  ~RPNTrainer ();
  RPNTrainer (const RPNTrainer&) = delete;
  RPNTrainer&
  operator= (const RPNTrainer&)
      = delete;

  /** \brief Train until iteration () == \a until (nothing if it already is) or until requestStop (), calling
   * \a on_iteration after every iteration. The data threads run only inside this call. Rethrows a data thread's
   * exception. */
  void
  train (std::int64_t until, const std::function<void (const RPNIterationStats&)>& on_iteration = {});

  /** \brief Make a running train () return after the iteration in progress (from a callback, another thread or a
   * signal handler: only an atomic flag is set). */
  void
  requestStop ();

  /** \brief Iterations done. */
  std::int64_t
  iteration () const;

  /** \brief Write a checkpoint atomically: master weights, momentum, iteration, the solver's RNG and layer states
   * (SGDSolver::saveCheckpoint), the trainer's data settings, \a extra (the caller's, e.g. the commands of the
   * run so far) and a checksum over all of it; split into parts of options ().checkpoint_part_bytes. */
  void
  saveCheckpoint (const std::string& path, const nlohmann::json& extra = nlohmann::json::object ()) const;

  /** \brief Continue from a checkpoint of saveCheckpoint (its parts are read from beside \a path). Throws IOError
   * naming the file: a missing part, a checksum mismatch (a damaged or truncated file, parts of another save), a
   * checkpoint of another net, source or seed; nothing changes then. A log file (options.log_path) loses its lines
   * after the checkpoint's iteration. Returns the \a extra saved with it. */
  nlohmann::json
  loadCheckpoint (const std::string& path);

  /** \brief Write the model folder (RegionProposalNetwork's format) atomically, \a training recorded in model.json
   * next to the trainer's own settings. */
  void
  saveModel (const std::string& folder, const nlohmann::json& training = nlohmann::json::object ()) const;

  /** \brief The training net. */
  Net&
  net ();
  /** \brief The solver. */
  SGDSolver&
  solver ();
  /** \brief The settings. */
  const RPNTrainerOptions&
  options () const
  {
    return options_;
  }

private:
  struct Impl;
  RPNTrainerOptions options_;
  std::unique_ptr<Impl> impl_;
};

} // namespace dss
} // namespace pcl
