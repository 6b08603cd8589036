/*
 * pcl_dss: weights I/O -- safetensors read/write, Marvin import, loading into a Net.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/net.h>
#include <pcl/dss/nets/weights.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unistd.h>

namespace pcl {
namespace dss {

namespace {

// ---- little-endian scalars (the host may be either; the files are little-endian) ---------------------------

template <typename T>
struct Bits
{
  using type = typename std::make_unsigned<T>::type;
};
template <>
struct Bits<float>
{
  using type = std::uint32_t;
};

template <typename T>
T
readLE (const std::uint8_t* p)
{
  typename Bits<T>::type u = 0;
  for (std::size_t i = 0; i < sizeof (T); ++i)
    u |= static_cast<decltype (u)> (static_cast<decltype (u)> (p[i]) << (8 * i));
  T v;
  std::memcpy (&v, &u, sizeof (T));
  return v;
}

template <typename T>
void
appendLE (std::vector<std::uint8_t>& out, T v)
{
  typename Bits<T>::type u;
  std::memcpy (&u, &v, sizeof (T));
  for (std::size_t i = 0; i < sizeof (T); ++i)
    out.push_back (static_cast<std::uint8_t> ((u >> (8 * i)) & 0xffu));
}

bool
hostIsLittleEndian ()
{
  const std::uint16_t one = 1;
  std::uint8_t b;
  std::memcpy (&b, &one, 1);
  return b == 1;
}

/** Element count of \a shape with overflow and sign checks; returns false when invalid. */
bool
checkedNumel (const std::vector<int64_t>& shape, std::size_t elem, int64_t& numel, std::uint64_t& nbytes)
{
  std::uint64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0)
      return false;
    const auto ud = static_cast<std::uint64_t> (d);
    if (ud != 0 && n > std::numeric_limits<std::uint64_t>::max () / ud)
      return false;
    n *= ud;
  }
  if (n > static_cast<std::uint64_t> (std::numeric_limits<int64_t>::max ()) / elem)
    return false;
  numel = static_cast<int64_t> (n);
  nbytes = n * elem;
  return true;
}

float
toFloatElem (DType t, const std::uint8_t* p)
{
  switch (t) {
  case DType::Float32:
    return readLE<float> (p);
  case DType::Float16:
    return halfToFloat (readLE<std::uint16_t> (p));
  case DType::BFloat16:
    return bfloat16ToFloat (readLE<std::uint16_t> (p));
  }
  return 0.f;
}

void
appendFloatElem (std::vector<std::uint8_t>& out, DType t, float v)
{
  switch (t) {
  case DType::Float32:
    appendLE<float> (out, v);
    break;
  case DType::Float16:
    appendLE<std::uint16_t> (out, floatToHalf (v));
    break;
  case DType::BFloat16:
    appendLE<std::uint16_t> (out, floatToBFloat16 (v));
    break;
  }
}

[[noreturn]] void
fail (const std::string& origin, const std::string& problem)
{
  throw IOError (origin, problem);
}

} // namespace

// ---- records ------------------------------------------------------------------------------------------------

std::string
safetensorsDType (DType dtype)
{
  switch (dtype) {
  case DType::Float32:
    return "F32";
  case DType::Float16:
    return "F16";
  case DType::BFloat16:
    return "BF16";
  }
  return "?";
}

int64_t
WeightRecord::numel () const
{
  // a shape read from a file may be anything: refuse products beyond 2^48 elements (no overflow further on either)
  constexpr int64_t kMax = int64_t (1) << 48;
  for (int64_t d : shape)
    if (d == 0) // an empty tensor, whatever its other dimensions (the parsers accept those)
      return 0;
  int64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0 || (d > 0 && n > kMax / d))
      DSS_THROW (InvalidInput, "pcl::dss::WeightRecord::numel",
                 "weight '" + name + "' has a negative or absurdly large shape (over 2^48 elements)");
    n *= d;
  }
  return n;
}

std::vector<float>
WeightRecord::toFloat () const
{
  const std::size_t es = dtypeSize (dtype);
  std::vector<float> v (bytes.size () / es);
  if (dtype == DType::Float32 && hostIsLittleEndian ()) {
    if (!v.empty ()) // memcpy from an empty vector's null data() is undefined, even for 0 bytes
      std::memcpy (v.data (), bytes.data (), v.size () * sizeof (float));
    return v;
  }
  for (std::size_t i = 0; i < v.size (); ++i)
    v[i] = toFloatElem (dtype, bytes.data () + i * es);
  return v;
}

WeightRecord
WeightRecord::fromFloat (const std::string& name, const std::vector<int64_t>& shape,
                         const std::vector<float>& values, DType dtype)
{
  WeightRecord r;
  r.name = name;
  r.dtype = dtype;
  r.shape = shape;
  int64_t n = 0;
  std::uint64_t nb = 0;
  if (!checkedNumel (shape, dtypeSize (dtype), n, nb) || static_cast<std::size_t> (n) != values.size ())
    DSS_THROW (InvalidInput, "pcl::dss::WeightRecord::fromFloat",
               "tensor '" + name + "': " + std::to_string (values.size ()) + " values for shape " +
                   shapeToString (shape));
  r.bytes.reserve (nb);
  for (float x : values)
    appendFloatElem (r.bytes, dtype, x);
  return r;
}

const WeightRecord*
WeightFile::find (const std::string& name) const
{
  for (const auto& t : tensors)
    if (t.name == name)
      return &t;
  return nullptr;
}

void
WeightFile::add (WeightRecord record)
{
  if (find (record.name))
    DSS_THROW (InvalidInput, "pcl::dss::WeightFile::add", "duplicate tensor name '" + record.name + "'");
  tensors.push_back (std::move (record));
}

// ---- safetensors --------------------------------------------------------------------------------------------

WeightFile
parseSafetensors (const std::uint8_t* data, std::size_t size, const std::string& origin)
{
  using nlohmann::json;
  if (size < 8)
    fail (origin, "safetensors: file of " + std::to_string (size) + " bytes is shorter than the 8-byte header length");
  const auto n = readLE<std::uint64_t> (data);
  if (n < 2)
    fail (origin, "safetensors: header length " + std::to_string (n) + " is too small for a JSON object");
  if (n > kSafetensorsMaxHeader)
    fail (origin, "safetensors: header length " + std::to_string (n) + " exceeds the limit of " +
                      std::to_string (kSafetensorsMaxHeader) + " bytes");
  if (n > size - 8)
    fail (origin, "safetensors: header length " + std::to_string (n) + " runs past the end of the file (" +
                      std::to_string (size) + " bytes)");
  const char* hb = reinterpret_cast<const char*> (data + 8);
  if (hb[0] != '{')
    fail (origin, "safetensors: header does not start with '{'");

  // Parse, rejecting duplicate keys at the two object levels we read (tensor names, entry fields).
  std::vector<std::set<std::string>> keys;
  std::string dup;
  json::parser_callback_t cb = [&] (int depth, json::parse_event_t ev, json& parsed) {
    if (ev == json::parse_event_t::object_start) {
      if (static_cast<int> (keys.size ()) <= depth)
        keys.resize (static_cast<std::size_t> (depth) + 1);
      keys[static_cast<std::size_t> (depth)].clear ();
    }
    else if (ev == json::parse_event_t::key && depth >= 1 && depth <= static_cast<int> (keys.size ())) {
      auto& s = keys[static_cast<std::size_t> (depth - 1)];
      if (parsed.is_string () && !s.insert (parsed.get<std::string> ()).second && dup.empty ())
        dup = parsed.get<std::string> ();
    }
    return true;
  };
  json h;
  try {
    h = json::parse (hb, hb + n, cb, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  }
  catch (const json::exception& e) {
    fail (origin, std::string ("safetensors: header is not valid JSON: ") + e.what ());
  }
  if (!dup.empty ())
    fail (origin, "safetensors: duplicate key '" + dup + "' in the header");
  if (!h.is_object ())
    fail (origin, "safetensors: header is not a JSON object");

  const std::uint64_t buf_size = size - 8 - n;
  const std::uint8_t* buf = data + 8 + n;

  struct Entry
  {
    std::string name;
    DType dtype;
    std::vector<int64_t> shape;
    std::uint64_t begin, end;
  };
  std::vector<Entry> entries;
  WeightFile out;
  for (auto it = h.begin (); it != h.end (); ++it) {
    const std::string& name = it.key ();
    const json& v = it.value ();
    if (name == "__metadata__") {
      if (!v.is_object ())
        fail (origin, "safetensors: __metadata__ is not an object");
      for (auto m = v.begin (); m != v.end (); ++m) {
        if (!m.value ().is_string ())
          fail (origin, "safetensors: __metadata__ value of '" + m.key () + "' is not a string");
        out.metadata[m.key ()] = m.value ().get<std::string> ();
      }
      continue;
    }
    const std::string where = "safetensors: tensor '" + name + "': ";
    if (!v.is_object ())
      fail (origin, where + "entry is not an object");
    for (auto f = v.begin (); f != v.end (); ++f)
      if (f.key () != "dtype" && f.key () != "shape" && f.key () != "data_offsets")
        fail (origin, where + "unknown field '" + f.key () + "'");
    if (!v.contains ("dtype") || !v["dtype"].is_string ())
      fail (origin, where + "missing or non-string dtype");
    if (!v.contains ("shape") || !v["shape"].is_array ())
      fail (origin, where + "missing or non-array shape");
    if (!v.contains ("data_offsets") || !v["data_offsets"].is_array () || v["data_offsets"].size () != 2)
      fail (origin, where + "data_offsets must be an array of two integers");
    Entry e;
    e.name = name;
    const std::string dt = v["dtype"].get<std::string> ();
    if (dt == "F32")
      e.dtype = DType::Float32;
    else if (dt == "F16")
      e.dtype = DType::Float16;
    else if (dt == "BF16")
      e.dtype = DType::BFloat16;
    else
      fail (origin, where + "unsupported dtype '" + dt + "' (F32, F16, BF16 are read)");
    for (const json& d : v["shape"]) {
      if (!d.is_number_unsigned ())
        fail (origin, where + "shape entries must be non-negative integers");
      const auto u = d.get<std::uint64_t> ();
      if (u > static_cast<std::uint64_t> (std::numeric_limits<int64_t>::max ()))
        fail (origin, where + "shape entry out of range");
      e.shape.push_back (static_cast<int64_t> (u));
    }
    for (const json& o : v["data_offsets"])
      if (!o.is_number_unsigned ())
        fail (origin, where + "data_offsets must be non-negative integers");
    e.begin = v["data_offsets"][0].get<std::uint64_t> ();
    e.end = v["data_offsets"][1].get<std::uint64_t> ();
    int64_t numel = 0;
    std::uint64_t nbytes = 0;
    if (!checkedNumel (e.shape, dtypeSize (e.dtype), numel, nbytes))
      fail (origin, where + "shape " + shapeToString (e.shape) + " overflows");
    if (e.end < e.begin)
      fail (origin, where + "data_offsets [" + std::to_string (e.begin) + ", " + std::to_string (e.end) +
                        "] are reversed");
    if (e.end > buf_size)
      fail (origin, where + "data_offsets end " + std::to_string (e.end) + " is past the data buffer (" +
                        std::to_string (buf_size) + " bytes)");
    if (e.end - e.begin != nbytes)
      fail (origin, where + "data_offsets span " + std::to_string (e.end - e.begin) + " bytes but shape " +
                        shapeToString (e.shape) + " of " + dt + " needs " + std::to_string (nbytes));
    entries.push_back (std::move (e));
  }

  // The ranges, in order, must tile the buffer exactly: no overlap, no hole, no trailing bytes.
  std::stable_sort (entries.begin (), entries.end (), [] (const Entry& a, const Entry& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  std::uint64_t pos = 0;
  for (const Entry& e : entries) {
    if (e.begin < pos)
      fail (origin, "safetensors: tensor '" + e.name + "' overlaps the previous tensor (offset " +
                        std::to_string (e.begin) + " < " + std::to_string (pos) + ")");
    if (e.begin > pos)
      fail (origin, "safetensors: hole of " + std::to_string (e.begin - pos) + " bytes before tensor '" + e.name +
                        "'");
    pos = e.end;
  }
  if (pos != buf_size)
    fail (origin, "safetensors: " + std::to_string (buf_size - pos) +
                      " trailing bytes after the last tensor (the data buffer is not fully covered)");

  out.tensors.reserve (entries.size ());
  for (Entry& e : entries) {
    WeightRecord r;
    r.name = std::move (e.name);
    r.dtype = e.dtype;
    r.shape = std::move (e.shape);
    r.bytes.assign (buf + e.begin, buf + e.end);
    out.tensors.push_back (std::move (r));
  }
  return out;
}

std::vector<std::uint8_t>
serializeSafetensors (const WeightFile& file)
{
  nlohmann::json h = nlohmann::json::object ();
  std::uint64_t off = 0;
  std::set<std::string> names;
  for (const auto& t : file.tensors) {
    int64_t numel = 0;
    std::uint64_t nbytes = 0;
    if (t.name == "__metadata__" || !names.insert (t.name).second)
      DSS_THROW (InvalidInput, "pcl::dss::serializeSafetensors", "invalid or duplicate tensor name '" + t.name + "'");
    if (!checkedNumel (t.shape, dtypeSize (t.dtype), numel, nbytes) || nbytes != t.bytes.size ())
      DSS_THROW (InvalidInput, "pcl::dss::serializeSafetensors",
                 "tensor '" + t.name + "': " + std::to_string (t.bytes.size ()) + " bytes do not match shape " +
                     shapeToString (t.shape));
    h[t.name] = {{"dtype", safetensorsDType (t.dtype)}, {"shape", t.shape}, {"data_offsets", {off, off + nbytes}}};
    off += nbytes;
  }
  if (!file.metadata.empty ())
    h["__metadata__"] = file.metadata;
  std::string hs = h.dump ();
  while (hs.size () % 8 != 0)
    hs.push_back (' ');
  std::vector<std::uint8_t> out;
  out.reserve (8 + hs.size () + off);
  appendLE<std::uint64_t> (out, hs.size ());
  out.insert (out.end (), hs.begin (), hs.end ());
  for (const auto& t : file.tensors)
    out.insert (out.end (), t.bytes.begin (), t.bytes.end ());
  return out;
}

WeightFile
readSafetensors (const std::string& path)
{
  const auto bytes = readFileBytes (path);
  return parseSafetensors (bytes.data (), bytes.size (), path);
}

void
writeSafetensors (const std::string& path, const WeightFile& file)
{
  writeFileAtomic (path, serializeSafetensors (file));
}

// ---- Marvin -------------------------------------------------------------------------------------------------

WeightFile
parseMarvin (const std::uint8_t* data, std::size_t size, const std::string& origin)
{
  WeightFile out;
  if (size == 0)
    fail (origin, "marvin: empty file");
  std::size_t pos = 0;
  int index = 0;
  auto need = [&] (std::size_t n, const std::string& what, std::size_t rec_start) {
    if (size - pos < n)
      fail (origin, "marvin: record " + std::to_string (index) + " at byte " + std::to_string (rec_start) +
                        ": truncated " + what + " (needs " + std::to_string (n) + " bytes, " +
                        std::to_string (size - pos) + " left)");
  };
  while (pos < size) {
    const std::size_t rec = pos;
    const std::string where = "marvin: record " + std::to_string (index) + " at byte " + std::to_string (rec) + ": ";
    need (1 + 4 + 4, "record header", rec);
    const std::uint8_t type = data[pos];
    const auto esize = readLE<std::uint32_t> (data + pos + 1);
    const auto nlen = readLE<int32_t> (data + pos + 5);
    pos += 9;
    DType dt;
    if (type == 0)
      dt = DType::Float16;
    else if (type == 1)
      dt = DType::Float32;
    else
      fail (origin, where + "unknown type id " + std::to_string (type) + " (0 = half, 1 = float)");
    if (esize != dtypeSize (dt))
      fail (origin, where + "element size " + std::to_string (esize) + " does not match type id " +
                        std::to_string (type) + " (" + std::to_string (dtypeSize (dt)) + " bytes)");
    if (nlen < 0)
      fail (origin, where + "negative name length " + std::to_string (nlen));
    need (static_cast<std::size_t> (nlen), "name", rec);
    std::string name (reinterpret_cast<const char*> (data + pos), static_cast<std::size_t> (nlen));
    pos += static_cast<std::size_t> (nlen);
    const std::string wname = where + "tensor '" + name + "': ";
    need (4, "rank", rec);
    const auto rank = readLE<int32_t> (data + pos);
    pos += 4;
    if (rank < 0)
      fail (origin, wname + "negative rank " + std::to_string (rank));
    if (rank > kMarvinMaxRank)
      fail (origin, wname + "rank " + std::to_string (rank) + " exceeds " + std::to_string (kMarvinMaxRank));
    need (4u * static_cast<std::size_t> (rank), "dims", rec);
    std::vector<int64_t> shape;
    for (int32_t i = 0; i < rank; ++i) {
      const auto d = readLE<int32_t> (data + pos);
      pos += 4;
      if (d < 0)
        fail (origin, wname + "negative dimension " + std::to_string (d));
      shape.push_back (d);
    }
    int64_t numel = 0;
    std::uint64_t nbytes = 0;
    if (!checkedNumel (shape, esize, numel, nbytes))
      fail (origin, wname + "shape " + shapeToString (shape) + " overflows");
    if (nbytes > size - pos)
      fail (origin, wname + "truncated data: shape " + shapeToString (shape) + " needs " + std::to_string (nbytes) +
                        " bytes, " + std::to_string (size - pos) + " left");
    if (out.find (name))
      fail (origin, wname + "duplicate tensor name");
    WeightRecord r;
    r.name = std::move (name);
    r.dtype = dt;
    r.shape = std::move (shape);
    r.bytes.assign (data + pos, data + pos + nbytes);
    pos += static_cast<std::size_t> (nbytes);
    out.tensors.push_back (std::move (r));
    ++index;
  }
  return out;
}

std::vector<std::uint8_t>
serializeMarvin (const WeightFile& file)
{
  std::vector<std::uint8_t> out;
  for (const auto& t : file.tensors) {
    const WeightRecord* r = &t;
    WeightRecord conv;
    if (t.dtype == DType::BFloat16) {
      conv = WeightRecord::fromFloat (t.name, t.shape, t.toFloat (), DType::Float32);
      r = &conv;
    }
    if (r->shape.size () > static_cast<std::size_t> (kMarvinMaxRank) ||
        r->name.size () > static_cast<std::size_t> (std::numeric_limits<int32_t>::max ()))
      DSS_THROW (InvalidInput, "pcl::dss::serializeMarvin", "tensor '" + t.name + "' cannot be stored as Marvin");
    out.push_back (r->dtype == DType::Float16 ? 0 : 1);
    appendLE<std::uint32_t> (out, static_cast<std::uint32_t> (dtypeSize (r->dtype)));
    appendLE<int32_t> (out, static_cast<int32_t> (r->name.size ()));
    out.insert (out.end (), r->name.begin (), r->name.end ());
    appendLE<int32_t> (out, static_cast<int32_t> (r->shape.size ()));
    for (int64_t d : r->shape) {
      if (d < 0 || d > std::numeric_limits<int32_t>::max ())
        DSS_THROW (InvalidInput, "pcl::dss::serializeMarvin", "tensor '" + t.name + "': dimension out of range");
      appendLE<int32_t> (out, static_cast<int32_t> (d));
    }
    out.insert (out.end (), r->bytes.begin (), r->bytes.end ());
  }
  return out;
}

WeightFile
readMarvin (const std::string& path)
{
  const auto bytes = readFileBytes (path);
  return parseMarvin (bytes.data (), bytes.size (), path);
}

WeightFile
readWeightFile (const std::string& path)
{
  const std::string ext = std::filesystem::path (path).extension ().string ();
  if (ext == ".marvin")
    return readMarvin (path);
  return readSafetensors (path);
}

// ---- files --------------------------------------------------------------------------------------------------

std::vector<std::uint8_t>
readFileBytes (const std::string& path)
{
  std::error_code ec;
  if (std::filesystem::is_directory (path, ec))
    fail (path, "is a directory, not a file");
  std::ifstream in (path, std::ios::binary);
  if (!in)
    fail (path, std::string ("cannot open for reading: ") + std::strerror (errno));
  in.seekg (0, std::ios::end);
  const std::streamoff len = in.tellg ();
  if (len < 0)
    fail (path, "cannot determine the file size");
  in.seekg (0, std::ios::beg);
  std::vector<std::uint8_t> bytes (static_cast<std::size_t> (len));
  if (len > 0 && !in.read (reinterpret_cast<char*> (bytes.data ()), len))
    fail (path, "read error after " + std::to_string (in.gcount ()) + " of " + std::to_string (len) + " bytes");
  return bytes;
}

void
writeFileAtomic (const std::string& path, const std::vector<std::uint8_t>& bytes)
{
  // temporary file + rename (pcl::dss::atomicWrite); the bytes reach the disk (fsync) before the rename, so a crash
  // leaves either the old file or the new one. A missing folder is an error, not created (atomicWrite would).
  if (!path.empty ()) {
    const std::filesystem::path parent = std::filesystem::path (path).parent_path ();
    std::error_code ec;
    if (!parent.empty () && !std::filesystem::is_directory (parent, ec))
      fail (path, "cannot write: the folder '" + parent.string () + "' does not exist");
  }
  atomicWrite (path, [&] (const std::string& tmp) {
    std::FILE* f = std::fopen (tmp.c_str (), "wb");
    if (!f)
      fail (path, std::string ("cannot create temporary file '") + tmp + "': " + std::strerror (errno));
    bool ok = bytes.empty () || std::fwrite (bytes.data (), 1, bytes.size (), f) == bytes.size ();
    ok = (std::fflush (f) == 0) && ok;
    ok = (::fsync (::fileno (f)) == 0) && ok;
    const int err = errno;
    ok = (std::fclose (f) == 0) && ok;
    if (!ok)
      fail (path, std::string ("write error: ") + std::strerror (err));
  });
}

// ---- nets ---------------------------------------------------------------------------------------------------

LoadWeightsReport
loadWeights (Net& net, const WeightFile& file, const std::string& origin, const LoadWeightsOptions& options)
{
  const auto params = net.params ();
  std::map<std::string, const WeightRecord*> by_name;
  for (const auto& t : file.tensors) {
    std::string name = t.name;
    if (!options.strip_prefix.empty () && name.rfind (options.strip_prefix, 0) == 0)
      name = name.substr (options.strip_prefix.size ());
    if (!by_name.emplace (name, &t).second)
      fail (origin, "tensor name '" + name + "' occurs twice (after removing the prefix '" + options.strip_prefix +
                        "')");
  }
  LoadWeightsReport report;
  std::vector<std::pair<Blob*, const WeightRecord*>> todo;
  for (const auto& kv : params) {
    const Tensor& w = kv.second.blob->data;
    auto it = by_name.find (kv.first);
    if (it == by_name.end ()) {
      if (!options.allow_missing)
        fail (origin, "parameter '" + kv.first + "' " + shapeToString (w.shape ()) + " of net '" + net.name () +
                          "' is missing from the file");
      report.missing.push_back (kv.first);
      continue;
    }
    const WeightRecord& r = *it->second;
    if (r.shape != w.shape ())
      fail (origin, "tensor '" + kv.first + "' has shape " + shapeToString (r.shape) + " in the file but " +
                        shapeToString (w.shape ()) + " in net '" + net.name () + "'");
    todo.emplace_back (kv.second.blob, &r);
  }
  for (const auto& kv : by_name)
    if (!params.count (kv.first)) {
      if (!options.allow_unused)
        fail (origin, "tensor '" + kv.first + "' " + shapeToString (kv.second->shape) +
                          " of the file is no parameter of net '" + net.name () + "'");
      report.unused.push_back (kv.first);
    }
  for (auto& [blob, rec] : todo) {
    Tensor host;
    if (hostIsLittleEndian ()) {
      host = Tensor (rec->shape, rec->dtype, Device::CPU);
      if (!rec->bytes.empty ())
        std::memcpy (host.raw (), rec->bytes.data (), rec->bytes.size ());
    }
    else
      host = Tensor::fromVector (rec->shape, rec->toFloat ());
    blob->data.copyFrom (host);
    report.loaded.push_back (blob->name);
  }
  return report;
}

LoadWeightsReport
loadWeights (Net& net, const std::string& path, const LoadWeightsOptions& options)
{
  return loadWeights (net, readWeightFile (path), path, options);
}

WeightFile
collectWeights (const Net& net, DType storage)
{
  WeightFile f;
  for (const auto& kv : net.params ()) {
    const Tensor host = kv.second.blob->data.to (Device::CPU).cast (storage);
    WeightRecord r;
    r.name = kv.first;
    r.dtype = storage;
    r.shape = host.shape ();
    if (hostIsLittleEndian ()) {
      r.bytes.resize (host.bytes ());
      if (host.bytes ())
        std::memcpy (r.bytes.data (), host.raw (), host.bytes ());
    }
    else
      r = WeightRecord::fromFloat (kv.first, host.shape (), host.toVector (), storage);
    f.add (std::move (r));
  }
  return f;
}

void
saveWeights (const Net& net, const std::string& path, DType storage, const std::map<std::string, std::string>& metadata)
{
  WeightFile f = collectWeights (net, storage);
  f.metadata = metadata;
  if (!net.name ().empty () && !f.metadata.count ("net"))
    f.metadata["net"] = net.name ();
  writeSafetensors (path, f);
}

} // namespace dss
} // namespace pcl
