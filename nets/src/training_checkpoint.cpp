/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "training_checkpoint.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/weights.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <vector>

namespace pcl {
namespace dss {
namespace nets_detail {

/** splitmix64 of a ^ mixed b: per-image seeds and per-epoch permutations. */
std::uint64_t
hashSeed (std::uint64_t a, std::uint64_t b)
{
  std::uint64_t z = a ^ (b * 0xd6e8feb86659fd93ull + 0x632be59bd9b4e019ull);
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::size_t
epochOrder (std::int64_t k, std::size_t n, std::uint64_t seed)
{
  const std::uint64_t epoch = static_cast<std::uint64_t> (k) / n;
  std::vector<std::size_t> perm (n);
  for (std::size_t i = 0; i < n; ++i)
    perm[i] = i;
  std::mt19937_64 rng (hashSeed (seed, epoch));
  for (std::size_t j = n; j > 1; --j)
    std::swap (perm[j - 1], perm[rng () % j]);
  return perm[static_cast<std::uint64_t> (k) % n];
}

namespace {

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

} // namespace

void
saveTrainingCheckpoint (SGDSolver& solver, const std::string& path, const CheckpointKind& kind,
                        const nlohmann::json& meta, const nlohmann::json& extra, std::size_t part_bytes)
{
  const std::string tmp = temporaryPathFor (path);
  WeightFile f;
  try {
    solver.saveCheckpoint (tmp);
    f = readSafetensors (tmp);
  } catch (...) {
    std::remove (tmp.c_str ());
    throw;
  }
  std::remove (tmp.c_str ());
  f.metadata[kind.key] = meta.dump ();
  f.metadata[kind.key + "_extra"] = extra.dump ();
  f.metadata["checksum"] = checkpointChecksum (f);
  writeCheckpointParts (path, f, part_bytes);
}

nlohmann::json
loadTrainingCheckpoint (SGDSolver& solver, const std::string& path, const CheckpointKind& kind,
                        const nlohmann::json& ours)
{
  const WeightFile f = readCheckpointParts (path);
  const auto sum = f.metadata.find ("checksum");
  if (sum == f.metadata.end ())
    throw IOError (path, "not an " + kind.what + " training checkpoint (no checksum)");
  if (sum->second != checkpointChecksum (f))
    throw IOError (path, "checksum mismatch: the checkpoint is damaged");
  const auto meta = f.metadata.find (kind.key);
  if (meta == f.metadata.end ())
    throw IOError (path, "not an " + kind.what + " training checkpoint (no " + kind.key + " metadata)");
  nlohmann::json theirs;
  try {
    theirs = nlohmann::json::parse (meta->second);
  } catch (const nlohmann::json::exception& e) {
    throw IOError (path, "bad " + kind.key + " metadata: " + e.what ());
  }
  for (auto it = ours.begin (); it != ours.end (); ++it)
    if (!theirs.contains (it.key ()) || theirs[it.key ()] != it.value ())
      throw IOError (path, "the checkpoint was made with another " + it.key () + " ("
                               + (theirs.contains (it.key ()) ? theirs[it.key ()].dump () : std::string ("none"))
                               + ", this run: " + it.value ().dump () + "): resuming would not continue that run");
  nlohmann::json extra = nlohmann::json::object ();
  const auto ex = f.metadata.find (kind.key + "_extra");
  if (ex != f.metadata.end ())
    extra = nlohmann::json::parse (ex->second, nullptr, false);
  if (extra.is_discarded ())
    throw IOError (path, "bad " + kind.key + "_extra metadata (not JSON)");
  if (f.metadata.count ("parts") && f.metadata.at ("parts") != "1") {
    // SGDSolver reads one file: the joined checkpoint goes through a temporary file next to the parts
    const std::string tmp = temporaryPathFor (path);
    try {
      WeightFile joined = f;
      joined.metadata.erase ("parts");
      writeSafetensors (tmp, joined);
      solver.loadCheckpoint (tmp);
    } catch (...) {
      std::remove (tmp.c_str ());
      throw;
    }
    std::remove (tmp.c_str ());
  } else
    solver.loadCheckpoint (path);
  return extra;
}

void
truncateTrainingLog (const std::string& log_path, std::int64_t iteration)
{
  std::ifstream in (log_path);
  if (!in)
    return;
  std::string line, kept;
  while (std::getline (in, line)) {
    try {
      if (nlohmann::json::parse (line).at ("iteration").get<std::int64_t> () > iteration)
        continue;
    } catch (const nlohmann::json::exception&) {
      continue; // a line cut off by an interrupted run
    }
    kept += line + "\n";
  }
  in.close ();
  atomicWriteString (log_path, kept);
}

std::unique_ptr<SGDSolver>
makeTrainingSolver (const std::shared_ptr<Net>& net, SolverParams params, std::uint64_t seed)
{
  params.seed = seed;
  return std::make_unique<SGDSolver> (net, params);
}

std::ofstream
openTrainingLog (const std::string& log_path)
{
  std::ofstream log;
  if (!log_path.empty ()) {
    log.open (log_path, std::ios::app);
    if (!log)
      throw IOError (log_path, "cannot open the training log for appending");
  }
  return log;
}

} // namespace nets_detail
} // namespace dss
} // namespace pcl
