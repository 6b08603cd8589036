/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_nets: what the RPN and ORN trainers share besides the work queue: seeds, the image order, and
// checkpoints (the solver's state, the trainer's settings, the caller's extra, a checksum; split into parts) with
// exact resume and the JSON-lines log cut back to the checkpoint.

#include <pcl/dss/nets/solver.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

namespace pcl {
namespace dss {
namespace nets_detail {

/** splitmix64 of a ^ mixed b: per-image seeds and per-epoch permutations. */
std::uint64_t
hashSeed (std::uint64_t a, std::uint64_t b);

/** The image of step \a k of a run over \a n images: a permutation of 0 .. n-1 per epoch, drawn from \a seed. */
std::size_t
epochOrder (std::int64_t k, std::size_t n, std::uint64_t seed);

/** Names of a trainer's checkpoint: \a key the metadata entry of its settings ("rpn_trainer"), \a what the net in
 * messages ("RPN"). */
struct CheckpointKind
{
  std::string key;
  std::string what;
};

/** Write the checkpoint of \a solver to \a path atomically, with \a meta (the trainer's settings, compared on
 * load) and \a extra (the caller's) and a checksum; split into parts of at most \a part_bytes (0: one file). */
void
saveTrainingCheckpoint (SGDSolver& solver, const std::string& path, const CheckpointKind& kind,
                        const nlohmann::json& meta, const nlohmann::json& extra, std::size_t part_bytes);

/** Load a checkpoint of saveTrainingCheckpoint into \a solver after checking its checksum and that its settings are
 * \a meta; throws IOError naming the file otherwise (nothing changes then). Returns its extra. */
nlohmann::json
loadTrainingCheckpoint (SGDSolver& solver, const std::string& path, const CheckpointKind& kind,
                        const nlohmann::json& meta);

/** Drop the lines of the JSON-lines log \a log_path after \a iteration (and lines cut off by an interrupted run);
 * nothing when the log does not exist. */
void
truncateTrainingLog (const std::string& log_path, std::int64_t iteration);

/** The trainers' clock. */
using TrainingClock = std::chrono::steady_clock;

/** Seconds from \a t0 to now. */
inline double
secondsSince (TrainingClock::time_point t0)
{
  return std::chrono::duration<double> (TrainingClock::now () - t0).count ();
}

/** The SGD solver of a training net: \a params with the trainer's \a seed. */
std::unique_ptr<SGDSolver>
makeTrainingSolver (const std::shared_ptr<Net>& net, SolverParams params, std::uint64_t seed);

/** The JSON-lines training log \a log_path opened for appending; not open when the path is empty. Throws IOError
 * naming the file when it cannot be opened. */
std::ofstream
openTrainingLog (const std::string& log_path);

/** The end of one training iteration: stamp \a st (iteration, step and total times, the data wait so far, summed in
 * \a total_wait), append it to \a log when open, then hand it to \a on_iteration when set. \a Stats is one of the
 * trainers' iteration statistics (data_wait_s, iteration, step_s, time_s, total_wait_s, toJson). */
template <typename Stats>
void
finishTrainingIteration (Stats& st, const SGDSolver& solver, TrainingClock::time_point t0,
                         TrainingClock::time_point start, double& total_wait, std::ofstream& log,
                         const std::function<void (const Stats&)>& on_iteration)
{
  total_wait += st.data_wait_s;
  st.iteration = solver.iteration ();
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

} // namespace nets_detail
} // namespace dss
} // namespace pcl
