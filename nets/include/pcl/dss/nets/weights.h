/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/nets/tensor.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

class Net;

/** \brief One tensor of a weights file, independent of any Net: name, element type, shape and its raw
 * little-endian bytes (row-major, last dimension fastest). */
struct WeightRecord
{
  std::string name;                ///< tensor name (e.g. "conv1.weight")
  DType dtype = DType::Float32;    ///< element type of \a bytes
  std::vector<int64_t> shape;      ///< dimensions; empty = a scalar (one element)
  std::vector<std::uint8_t> bytes; ///< numel x element size bytes, little-endian

  /** \brief Number of elements (product of \a shape, 1 for a scalar). */
  int64_t
  numel () const;

  /** \brief The values as float (half / bfloat16 converted). */
  std::vector<float>
  toFloat () const;

  /** \brief A record holding \a values stored as \a dtype (rounded to nearest even for half / bfloat16).
   * \throw InvalidInput when values.size() does not match the shape. */
  static WeightRecord
  fromFloat (const std::string& name, const std::vector<int64_t>& shape, const std::vector<float>& values,
             DType dtype = DType::Float32);
};

/** \brief The content of a weights file: tensors in file order plus string metadata
 * (safetensors' "__metadata__"; empty for Marvin files). Names are unique. */
struct WeightFile
{
  using Ptr = std::shared_ptr<WeightFile>;
  using ConstPtr = std::shared_ptr<const WeightFile>;

  std::vector<WeightRecord> tensors;           ///< tensors, in the order of their data in the file
  std::map<std::string, std::string> metadata; ///< free-form string metadata

  /** \brief The tensor called \a name, or nullptr. */
  const WeightRecord*
  find (const std::string& name) const;

  /** \brief Appends \a record. \throw InvalidInput when a tensor of that name exists already. */
  void
  add (WeightRecord record);
};

/** \brief The safetensors dtype string of \a dtype: "F32", "F16", "BF16". */
std::string
safetensorsDType (DType dtype);

// ---------------------------------------------------------------------------------------------------------------
// safetensors (https://github.com/huggingface/safetensors): 8-byte little-endian header length N, N bytes of JSON
// {"name": {"dtype": "F32"|"F16"|"BF16", "shape": [...], "data_offsets": [begin, end]}, ..., "__metadata__": {...}}
// (padded with spaces), then the byte buffer; offsets are relative to the buffer start.

/** \brief Largest JSON header accepted (the reference implementation's limit, 100 MB). */
constexpr std::uint64_t kSafetensorsMaxHeader = 100000000ull;

/** \brief Parses a safetensors file held in memory.
 *
 * Strict: the header length must fit the buffer and the limit, the header must be one JSON object whose entries
 * have exactly dtype/shape/data_offsets of the right types, every tensor's byte range must match its shape and
 * dtype, the ranges must not overlap and must cover the data buffer exactly (no holes, no trailing bytes), names
 * must be unique and metadata values strings.
 * \param[in] data, size the file content
 * \param[in] origin the file name used in error messages
 * \throw IOError naming \a origin and the problem. */
WeightFile
parseSafetensors (const std::uint8_t* data, std::size_t size, const std::string& origin = "<memory>");

/** \brief Serializes \a file as safetensors (header padded to a multiple of 8 bytes, tensors in order). */
std::vector<std::uint8_t>
serializeSafetensors (const WeightFile& file);

/** \brief Reads a safetensors file. \throw IOError when it cannot be read or is malformed. */
WeightFile
readSafetensors (const std::string& path);

/** \brief Writes a safetensors file atomically (temporary file in the same folder, then rename).
 * \throw IOError when it cannot be written (no partial file is left behind). */
void
writeSafetensors (const std::string& path, const WeightFile& file);

// ---------------------------------------------------------------------------------------------------------------
// Marvin (Princeton's original DSS framework): a sequence of records
//   uint8 type id (0 = half, 1 = float), uint32 element size, int32 name length, name bytes, int32 rank,
//   int32 dims[rank], row-major data (numel x element size bytes); all little-endian.

/** \brief Largest rank accepted in a Marvin record. */
constexpr int kMarvinMaxRank = 8;

/** \brief Parses a Marvin weights file held in memory.
 * \throw IOError naming \a origin, the record (index and offset) and the problem: unknown type id, element size
 * not matching the type, negative / oversized name length or rank, negative dims, truncated data, duplicate
 * names, empty file. */
WeightFile
parseMarvin (const std::uint8_t* data, std::size_t size, const std::string& origin = "<memory>");

/** \brief Serializes \a file in the Marvin format (Float32 and Float16 tensors only; BFloat16 is converted to
 * float). Used to make test files and to hand weights back to Marvin. */
std::vector<std::uint8_t>
serializeMarvin (const WeightFile& file);

/** \brief Reads a Marvin .marvin file. \throw IOError. */
WeightFile
readMarvin (const std::string& path);

/** \brief Reads a weights file of either format: Marvin when the name ends in ".marvin", safetensors otherwise.
 * \throw IOError. */
WeightFile
readWeightFile (const std::string& path);

// ---------------------------------------------------------------------------------------------------------------
// Files

/** \brief Reads a whole file into memory. \throw IOError when it cannot be opened or read. */
std::vector<std::uint8_t>
readFileBytes (const std::string& path);

/** \brief Writes \a bytes to \a path atomically: a temporary file in the same folder, flushed, then renamed over
 * \a path. On any failure the temporary file is removed and \a path is left as it was.
 * \throw IOError naming \a path and the problem. */
void
writeFileAtomic (const std::string& path, const std::vector<std::uint8_t>& bytes);

// ---------------------------------------------------------------------------------------------------------------
// Nets

/** \brief How loadWeights() treats names that do not match. */
struct LoadWeightsOptions
{
  bool allow_missing = false; ///< parameters of the net absent from the file keep their values (else an error)
  bool allow_unused = false;  ///< tensors of the file that the net has no parameter for are skipped (else error)
  /** \brief Prefix removed from file tensor names before matching (e.g. "model."); empty = none. */
  std::string strip_prefix;
};

/** \brief What loadWeights() did. */
struct LoadWeightsReport
{
  std::vector<std::string> loaded;  ///< parameters set from the file
  std::vector<std::string> missing; ///< parameters absent from the file (only with allow_missing)
  std::vector<std::string> unused;  ///< file tensors without a parameter (only with allow_unused)
};

/** \brief Copies the tensors of \a file into the parameters of \a net with the same names, converting the element
 * type and moving them to the net's device as needed.
 * \param[in] origin file name for messages
 * \throw IOError naming the tensor, \a origin and both shapes when a shape differs, or naming the missing /
 * unused tensor; nothing is modified when an error is thrown. */
LoadWeightsReport
loadWeights (Net& net, const WeightFile& file, const std::string& origin,
             const LoadWeightsOptions& options = LoadWeightsOptions ());

/** \brief Reads \a path (safetensors, or Marvin for ".marvin") and loads it into \a net; see the overload above. */
LoadWeightsReport
loadWeights (Net& net, const std::string& path, const LoadWeightsOptions& options = LoadWeightsOptions ());

/** \brief The parameters of \a net as a WeightFile (values stored as \a storage), sorted by name. */
WeightFile
collectWeights (const Net& net, DType storage = DType::Float32);

/** \brief Writes the parameters of \a net to a safetensors file atomically, stored as \a storage.
 * \param[in] metadata extra string metadata for the header
 * \throw IOError. */
void
saveWeights (const Net& net, const std::string& path, DType storage = DType::Float32,
             const std::map<std::string, std::string>& metadata = {});

} // namespace dss
} // namespace pcl
