/*
 * pcl_dss: tests of pcl/dss/nets/weights.h -- safetensors, Marvin, loading into / saving from a Net.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "io_test_utils.h"

#include <pcl/dss/common/error.h>
#include <pcl/dss/nets/weights.h>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <dss_test_utils.h>

#include <cmath>
#include <limits>
#include <random>

using namespace pcl::dss;
namespace fs = std::filesystem;

namespace {

// ---- independent helpers: a little-endian byte writer and Eigen's half / bfloat16 as the reference rounding ---

struct Bytes
{
  std::vector<std::uint8_t> b;
  template <typename T>
  Bytes&
  le (T v, std::size_t n = sizeof (T))
  {
    std::uint64_t u = 0;
    std::memcpy (&u, &v, sizeof (T));
    for (std::size_t i = 0; i < n; ++i)
      b.push_back (static_cast<std::uint8_t> (u >> (8 * i)));
    return *this;
  }
  Bytes&
  str (const std::string& s)
  {
    b.insert (b.end (), s.begin (), s.end ());
    return *this;
  }
};

std::uint16_t
refHalf (float f)
{
  return Eigen::numext::bit_cast<std::uint16_t> (Eigen::half (f));
}
std::uint16_t
refBf16 (float f)
{
  return Eigen::numext::bit_cast<std::uint16_t> (Eigen::bfloat16 (f));
}
float
refHalfToFloat (std::uint16_t h)
{
  return static_cast<float> (Eigen::numext::bit_cast<Eigen::half> (h));
}
float
refBf16ToFloat (std::uint16_t h)
{
  return static_cast<float> (Eigen::numext::bit_cast<Eigen::bfloat16> (h));
}

/** A safetensors file written by hand the way Python's safetensors writes one. */
std::vector<std::uint8_t>
handSafetensors (const std::string& header, const std::vector<std::uint8_t>& data)
{
  std::string h = header;
  while (h.size () % 8)
    h += ' ';
  Bytes out;
  out.le<std::uint64_t> (h.size ()).str (h);
  out.b.insert (out.b.end (), data.begin (), data.end ());
  return out.b;
}

/** One Marvin record written by hand. */
void
marvinRecord (Bytes& out, std::uint8_t type, std::uint32_t esize, const std::string& name,
              const std::vector<int32_t>& dims, const std::vector<std::uint8_t>& data)
{
  out.le (type).le (esize).le<int32_t> (static_cast<int32_t> (name.size ())).str (name);
  out.le<int32_t> (static_cast<int32_t> (dims.size ()));
  for (int32_t d : dims)
    out.le (d);
  out.b.insert (out.b.end (), data.begin (), data.end ());
}

WeightFile
randomFile (std::mt19937_64& rng, int n_tensors)
{
  std::uniform_int_distribution<int> rank (0, 4), dim (0, 5), dt (0, 2);
  std::normal_distribution<float> val (0.f, 3.f);
  WeightFile f;
  for (int i = 0; i < n_tensors; ++i) {
    std::vector<int64_t> shape (static_cast<std::size_t> (rank (rng)));
    for (auto& d : shape)
      d = dim (rng);
    int64_t n = 1;
    for (auto d : shape)
      n *= d;
    std::vector<float> v (static_cast<std::size_t> (n));
    for (auto& x : v)
      x = val (rng);
    const DType t = dt (rng) == 0 ? DType::Float32 : (dt (rng) == 1 ? DType::Float16 : DType::BFloat16);
    f.add (WeightRecord::fromFloat ("t" + std::to_string (i) + ".w", shape, v, t));
  }
  f.metadata["seed"] = "x";
  f.metadata["unicode"] = "\xc3\xa9t\xc3\xa9";
  return f;
}

void
expectSameFile (const WeightFile& a, const WeightFile& b)
{
  ASSERT_EQ (a.tensors.size (), b.tensors.size ());
  for (const auto& t : a.tensors) {
    const WeightRecord* u = b.find (t.name);
    ASSERT_NE (u, nullptr) << t.name;
    EXPECT_EQ (u->dtype, t.dtype) << t.name;
    EXPECT_EQ (u->shape, t.shape) << t.name;
    EXPECT_EQ (u->bytes, t.bytes) << t.name;
  }
  EXPECT_EQ (a.metadata, b.metadata);
}

template <typename F>
std::string
ioErrorOf (F&& f)
{
  try {
    f ();
  }
  catch (const IOError& e) {
    return e.what ();
  }
  catch (const std::exception& e) {
    return std::string ("WRONG EXCEPTION: ") + e.what ();
  }
  return "NO EXCEPTION";
}

std::string
stErr (const std::vector<std::uint8_t>& b)
{
  return ioErrorOf ([&] { parseSafetensors (b.data (), b.size (), "x.safetensors"); });
}

std::string
mvErr (const std::vector<std::uint8_t>& b)
{
  return ioErrorOf ([&] { parseMarvin (b.data (), b.size (), "x.marvin"); });
}

} // namespace

// ---- records --------------------------------------------------------------------------------------------------

TEST (WeightRecord, FromFloatRoundsLikeEigen)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  std::normal_distribution<float> val (0.f, 100.f);
  std::vector<float> v (257);
  for (auto& x : v)
    x = val (rng);
  v[0] = 65504.f;
  v[1] = 1e-7f;
  v[2] = -0.f;
  v[3] = 70000.f; // overflows half
  const auto h = WeightRecord::fromFloat ("h", {257}, v, DType::Float16);
  const auto b = WeightRecord::fromFloat ("b", {257}, v, DType::BFloat16);
  const auto f = WeightRecord::fromFloat ("f", {257}, v, DType::Float32);
  ASSERT_EQ (h.bytes.size (), 514u);
  ASSERT_EQ (f.bytes.size (), 1028u);
  const auto hv = h.toFloat (), bv = b.toFloat (), fv = f.toFloat ();
  for (std::size_t i = 0; i < v.size (); ++i) {
    const std::uint16_t hb = static_cast<std::uint16_t> (h.bytes[2 * i] | (h.bytes[2 * i + 1] << 8));
    const std::uint16_t bb = static_cast<std::uint16_t> (b.bytes[2 * i] | (b.bytes[2 * i + 1] << 8));
    EXPECT_EQ (hb, refHalf (v[i])) << i << " " << v[i];
    EXPECT_EQ (bb, refBf16 (v[i])) << i << " " << v[i];
    EXPECT_EQ (hv[i], refHalfToFloat (refHalf (v[i])));
    EXPECT_EQ (bv[i], refBf16ToFloat (refBf16 (v[i])));
    EXPECT_EQ (fv[i], v[i]);
  }
  EXPECT_TRUE (std::isinf (hv[3]));
  EXPECT_THROW (WeightRecord::fromFloat ("bad", {2, 3}, v, DType::Float32), InvalidInput);
  WeightFile wf;
  wf.add (f);
  EXPECT_THROW (wf.add (f), InvalidInput);
  EXPECT_EQ (wf.find ("f"), &wf.tensors[0]);
  EXPECT_EQ (wf.find ("g"), nullptr);
}

// ---- safetensors --------------------------------------------------------------------------------------------

TEST (Safetensors, ParsesHandWrittenFile)
{
  // What python's safetensors.numpy.save_file({"a": float32 [2, 2], "b": float16 [3]}, metadata={"k": "v"})
  // writes (tensors in offset order, header padded with spaces).
  Bytes data;
  for (float x : {1.f, -2.f, 3.5f, 1e-3f})
    data.le (x);
  for (float x : {0.5f, -1.f, 65504.f})
    data.le (refHalf (x));
  const std::string header = R"({"__metadata__":{"k":"v"},"a":{"dtype":"F32","shape":[2,2],"data_offsets":[0,16]},)"
                             R"("b":{"dtype":"F16","shape":[3],"data_offsets":[16,22]}})";
  const auto file = handSafetensors (header, data.b);
  const WeightFile f = parseSafetensors (file.data (), file.size (), "hand.safetensors");
  ASSERT_EQ (f.tensors.size (), 2u);
  const WeightRecord* a = f.find ("a");
  const WeightRecord* b = f.find ("b");
  ASSERT_TRUE (a && b);
  EXPECT_EQ (a->dtype, DType::Float32);
  EXPECT_EQ (a->shape, (std::vector<int64_t>{2, 2}));
  EXPECT_EQ (a->toFloat (), (std::vector<float>{1.f, -2.f, 3.5f, 1e-3f}));
  EXPECT_EQ (b->dtype, DType::Float16);
  EXPECT_EQ (b->toFloat (), (std::vector<float>{0.5f, -1.f, 65504.f}));
  EXPECT_EQ (f.metadata.at ("k"), "v");

  // Our writer produces the layout a reader expects: 8-byte length, padded header, then data in order.
  const auto again = serializeSafetensors (f);
  std::uint64_t n = 0;
  std::memcpy (&n, again.data (), 8);
  EXPECT_EQ (n % 8, 0u);
  EXPECT_EQ (again.size (), 8 + n + 22);
  EXPECT_EQ (std::vector<std::uint8_t> (again.end () - 22, again.end ()), data.b);
  const auto hdr = nlohmann::json::parse (again.begin () + 8, again.begin () + 8 + static_cast<long> (n));
  EXPECT_EQ (hdr["a"]["data_offsets"], nlohmann::json ({0, 16}));
  EXPECT_EQ (hdr["b"]["dtype"], "F16");
  EXPECT_EQ (hdr["__metadata__"]["k"], "v");
}

TEST (Safetensors, RoundTripRandom)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  for (int trial = 0; trial < 20; ++trial) {
    const WeightFile f = randomFile (rng, trial % 7);
    const auto bytes = serializeSafetensors (f);
    const WeightFile g = parseSafetensors (bytes.data (), bytes.size ());
    expectSameFile (f, g);
    EXPECT_EQ (serializeSafetensors (g), bytes);
  }
}

TEST (Safetensors, EveryTruncationIsAnError)
{
  std::mt19937_64 rng (7);
  const WeightFile f = randomFile (rng, 4);
  const auto bytes = serializeSafetensors (f);
  ASSERT_GT (bytes.size (), 100u);
  for (std::size_t len = 0; len < bytes.size (); ++len) {
    const std::vector<std::uint8_t> cut (bytes.begin (), bytes.begin () + static_cast<long> (len));
    const std::string e = stErr (cut);
    ASSERT_EQ (e.rfind ("x.safetensors: ", 0), 0u) << "length " << len << ": " << e;
  }
  // one byte of trailing garbage
  auto longer = bytes;
  longer.push_back (0);
  EXPECT_NE (stErr (longer).find ("trailing"), std::string::npos) << stErr (longer);
}

TEST (Safetensors, ByteFlipsNeverCrash)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  const WeightFile f = randomFile (rng, 3);
  const auto bytes = serializeSafetensors (f);
  std::uint64_t hlen = 0;
  std::memcpy (&hlen, bytes.data (), 8);
  int errors = 0;
  for (std::size_t pos = 0; pos < bytes.size (); ++pos)
    for (std::uint8_t mask : {std::uint8_t (0x01), std::uint8_t (0x80), std::uint8_t (0xff)}) {
      auto b = bytes;
      b[pos] ^= mask;
      try {
        const WeightFile g = parseSafetensors (b.data (), b.size ());
        // Accepted: then it is self-consistent, and flips inside the data buffer are the only ones that keep
        // every tensor's bytes -- the parse must reproduce the flipped buffer exactly.
        const auto again = serializeSafetensors (g);
        std::size_t total = 0;
        for (const auto& t : g.tensors)
          total += t.bytes.size ();
        std::uint64_t hl = 0;
        std::memcpy (&hl, b.data (), 8);
        EXPECT_EQ (total, b.size () - 8 - hl) << pos;
        if (pos >= 8 + hlen) {
          const WeightFile g2 = parseSafetensors (again.data (), again.size ());
          expectSameFile (g, g2);
        }
      }
      catch (const IOError& e) {
        ++errors;
        EXPECT_LT (pos, 8 + hlen) << "a flip in the data buffer must not be an error: " << e.what ();
      }
    }
  EXPECT_GT (errors, 0);
}

TEST (Safetensors, RejectsMalformedHeaders)
{
  const std::vector<std::uint8_t> d8 (8, 0);
  auto T = [&] (const std::string& header, const std::vector<std::uint8_t>& data = std::vector<std::uint8_t> (8, 0)) {
    return stErr (handSafetensors (header, data));
  };
  const std::string ok = R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})";
  EXPECT_EQ (T (ok), "NO EXCEPTION");
  auto has = [] (const std::string& e, const std::string& what) {
    return e.rfind ("x.safetensors: ", 0) == 0 && e.find (what) != std::string::npos;
  };
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,12]}})"), "past the data buffer");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})"), "needs 12");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})"), "hole");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})"), "trailing");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[8,0]}})"), "reversed");
  EXPECT_PRED2 (has,
                T (R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                   R"("b":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})"),
                "overlaps");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"I64","shape":[1],"data_offsets":[0,8]}})"), "unsupported dtype 'I64'");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})"), "non-negative");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[2.0],"data_offsets":[0,8]}})"), "non-negative");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8.0]}})"), "non-negative");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0]}})"), "two integers");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":2,"data_offsets":[0,8]}})"), "shape");
  EXPECT_PRED2 (has, T (R"({"a":{"shape":[2],"data_offsets":[0,8]}})"), "dtype");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8],"x":1}})"), "unknown field 'x'");
  EXPECT_PRED2 (has, T (R"({"a":[1,2]})"), "not an object");
  EXPECT_PRED2 (has,
                T (R"({"a":{"dtype":"F32","shape":[4294967296,4294967296,4294967296],"data_offsets":[0,8]}})"),
                "overflows");
  EXPECT_PRED2 (has,
                T (R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                   R"("a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})"),
                "duplicate key 'a'");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","dtype":"F16","shape":[2],"data_offsets":[0,8]}})"),
                "duplicate key 'dtype'");
  EXPECT_PRED2 (has, T (R"({"__metadata__":{"k":1},"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})"),
                "not a string");
  EXPECT_PRED2 (has, T (R"({"__metadata__":[],"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})"),
                "__metadata__");
  EXPECT_PRED2 (has, T (R"([1, 2])"), "start with '{'");
  EXPECT_PRED2 (has, T (R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}} x)"), "not valid JSON");
  EXPECT_PRED2 (has, T ("{\"a\xff\":{}}"), "not valid JSON");

  // header length: zero, beyond the file, beyond the 100 MB limit, 2^64-1
  auto withLength = [] (std::uint64_t n) {
    Bytes b;
    b.le (n).str ("{}      ");
    return b.b;
  };
  EXPECT_PRED2 (has, stErr (withLength (0)), "too small");
  EXPECT_PRED2 (has, stErr (withLength (9)), "past the end");
  EXPECT_PRED2 (has, stErr (withLength (kSafetensorsMaxHeader + 1)), "exceeds the limit");
  EXPECT_PRED2 (has, stErr (withLength (std::numeric_limits<std::uint64_t>::max ())), "exceeds the limit");
  EXPECT_EQ (stErr (withLength (8)), "NO EXCEPTION"); // "{}" padded: an empty file is valid safetensors
  (void)d8;
}

TEST (Safetensors, ZeroSizedAndScalarTensors)
{
  Bytes data;
  data.le (2.5f);
  const auto file = handSafetensors (R"({"e":{"dtype":"F16","shape":[3,0],"data_offsets":[0,0]},)"
                                     R"("s":{"dtype":"F32","shape":[],"data_offsets":[0,4]}})",
                                     data.b);
  const WeightFile f = parseSafetensors (file.data (), file.size ());
  ASSERT_EQ (f.tensors.size (), 2u);
  EXPECT_EQ (f.find ("e")->numel (), 0);
  EXPECT_TRUE (f.find ("e")->bytes.empty ());
  EXPECT_EQ (f.find ("s")->numel (), 1);
  EXPECT_EQ (f.find ("s")->toFloat (), std::vector<float> ({2.5f}));
}

// ---- Marvin -------------------------------------------------------------------------------------------------

TEST (Marvin, ParsesHandWrittenFile)
{
  Bytes data;
  Bytes w, b;
  std::vector<float> wv;
  for (int i = 0; i < 2 * 3 * 2 * 2 * 2; ++i) {
    wv.push_back (0.25f * static_cast<float> (i) - 3.f);
    w.le (refHalf (wv.back ()));
  }
  for (float x : {1.f, -1.f})
    b.le (x);
  marvinRecord (data, 0, 2, "conv1.weight", {2, 3, 2, 2, 2}, w.b);
  marvinRecord (data, 1, 4, "conv1.bias", {2}, b.b);
  const WeightFile f = parseMarvin (data.b.data (), data.b.size (), "dss.marvin");
  ASSERT_EQ (f.tensors.size (), 2u);
  EXPECT_EQ (f.tensors[0].name, "conv1.weight");
  EXPECT_EQ (f.tensors[0].dtype, DType::Float16);
  EXPECT_EQ (f.tensors[0].shape, (std::vector<int64_t>{2, 3, 2, 2, 2}));
  EXPECT_EQ (f.tensors[0].toFloat (), wv);
  EXPECT_EQ (f.tensors[1].dtype, DType::Float32);
  EXPECT_EQ (f.tensors[1].toFloat (), (std::vector<float>{1.f, -1.f}));
  EXPECT_EQ (serializeMarvin (f), data.b);
}

TEST (Marvin, RoundTripRandom)
{
  std::mt19937_64 rng (pcl::dss::test::testSeed ());
  for (int trial = 1; trial < 15; ++trial) {
    WeightFile f = randomFile (rng, trial % 6 + 1);
    f.metadata.clear ();
    const auto bytes = serializeMarvin (f);
    const WeightFile g = parseMarvin (bytes.data (), bytes.size ());
    ASSERT_EQ (g.tensors.size (), f.tensors.size ());
    for (std::size_t i = 0; i < f.tensors.size (); ++i) {
      EXPECT_EQ (g.tensors[i].name, f.tensors[i].name);
      EXPECT_EQ (g.tensors[i].shape, f.tensors[i].shape);
      EXPECT_EQ (g.tensors[i].toFloat (), f.tensors[i].toFloat ()); // bf16 -> float is exact
    }
  }
}

TEST (Marvin, TruncationGivesAnErrorOrAWholePrefix)
{
  std::mt19937_64 rng (11);
  WeightFile f = randomFile (rng, 4);
  const auto bytes = serializeMarvin (f);
  // record boundaries
  std::vector<std::size_t> ends;
  std::size_t pos = 0;
  for (const auto& t : f.tensors) {
    const WeightRecord* r = &t;
    const std::size_t es = r->dtype == DType::Float16 ? 2 : 4;
    pos += 1 + 4 + 4 + r->name.size () + 4 + 4 * r->shape.size () + es * static_cast<std::size_t> (r->numel ());
    ends.push_back (pos);
  }
  ASSERT_EQ (pos, bytes.size ());
  for (std::size_t len = 0; len < bytes.size (); ++len) {
    const auto it = std::find (ends.begin (), ends.end (), len);
    try {
      const WeightFile g = parseMarvin (bytes.data (), len, "x.marvin");
      ASSERT_NE (it, ends.end ()) << "accepted a file cut inside a record at " << len;
      EXPECT_EQ (g.tensors.size (), static_cast<std::size_t> (it - ends.begin ()) + 1);
    }
    catch (const IOError& e) {
      EXPECT_TRUE (it == ends.end () || len == 0) << len << ": " << e.what ();
      EXPECT_EQ (std::string (e.what ()).rfind ("x.marvin: marvin: ", 0), 0u) << e.what ();
    }
  }
}

TEST (Marvin, RejectsBadRecords)
{
  auto has = [] (const std::string& e, const std::string& what) {
    return e.rfind ("x.marvin: ", 0) == 0 && e.find (what) != std::string::npos;
  };
  const std::vector<std::uint8_t> four (4, 0);
  auto one = [&] (std::uint8_t type, std::uint32_t es, const std::string& name, const std::vector<int32_t>& dims,
                  const std::vector<std::uint8_t>& data) {
    Bytes b;
    marvinRecord (b, type, es, name, dims, data);
    return mvErr (b.b);
  };
  EXPECT_EQ (one (1, 4, "a", {1}, four), "NO EXCEPTION");
  EXPECT_PRED2 (has, one (2, 8, "a", {1}, std::vector<std::uint8_t> (8, 0)), "unknown type id 2");
  EXPECT_PRED2 (has, one (1, 2, "a", {2}, four), "element size 2");
  EXPECT_PRED2 (has, one (0, 4, "a", {1}, four), "element size 4");
  EXPECT_PRED2 (has, one (1, 4, "a", {-1}, four), "negative dimension");
  EXPECT_PRED2 (has, one (1, 4, "a", {2}, four), "truncated data");
  EXPECT_PRED2 (has, one (1, 4, "a", {65536, 65536, 65536, 65536}, four), "overflows");
  EXPECT_PRED2 (has, one (1, 4, "a", {1, 1, 1, 1, 1, 1, 1, 1, 1}, four), "rank 9");
  EXPECT_PRED2 (has, mvErr ({}), "empty file");
  {
    Bytes b;
    b.le (std::uint8_t (1)).le (std::uint32_t (4)).le (int32_t (-5));
    EXPECT_PRED2 (has, mvErr (b.b), "negative name length");
  }
  {
    Bytes b;
    b.le (std::uint8_t (1)).le (std::uint32_t (4)).le (int32_t (0x7fffffff)).str ("abc");
    EXPECT_PRED2 (has, mvErr (b.b), "truncated name");
  }
  {
    Bytes b;
    b.le (std::uint8_t (1)).le (std::uint32_t (4)).le (int32_t (1)).str ("a").le (int32_t (-3));
    EXPECT_PRED2 (has, mvErr (b.b), "negative rank");
  }
  {
    Bytes b;
    b.le (std::uint8_t (1)).le (std::uint32_t (4)).le (int32_t (1)).str ("a").le (int32_t (3)).le (int32_t (1));
    EXPECT_PRED2 (has, mvErr (b.b), "truncated dims");
  }
  {
    Bytes b;
    marvinRecord (b, 1, 4, "a", {1}, four);
    marvinRecord (b, 1, 4, "a", {1}, four);
    EXPECT_PRED2 (has, mvErr (b.b), "duplicate");
    EXPECT_PRED2 (has, mvErr (b.b), "record 1 at byte 22");
  }
}

TEST (Marvin, ByteFlipsNeverCrash)
{
  std::mt19937_64 rng (5);
  WeightFile f = randomFile (rng, 3);
  const auto bytes = serializeMarvin (f);
  for (std::size_t pos = 0; pos < bytes.size (); ++pos)
    for (std::uint8_t mask : {std::uint8_t (0x01), std::uint8_t (0x80), std::uint8_t (0xff)}) {
      auto b = bytes;
      b[pos] ^= mask;
      try {
        const WeightFile g = parseMarvin (b.data (), b.size ());
        std::size_t total = 0;
        for (const auto& t : g.tensors)
          total += t.bytes.size () + 13 + t.name.size () + 4 * t.shape.size ();
        EXPECT_EQ (total, b.size ()) << pos; // a successful parse accounts for every byte
      }
      catch (const IOError&) {
      }
    }
}

// ---- files --------------------------------------------------------------------------------------------------

TEST (WeightFiles, WriteIsAtomicAndReadsBack)
{
  const fs::path dir = pcl::dss::test::tempDir ("weights_files");
  std::mt19937_64 rng (3);
  const WeightFile f = randomFile (rng, 5);
  const std::string path = (dir / "w.safetensors").string ();
  writeSafetensors (path, f);
  expectSameFile (f, readSafetensors (path));
  expectSameFile (f, readWeightFile (path));
  // overwrite in place; only the final file is left in the folder
  const WeightFile g = randomFile (rng, 2);
  writeSafetensors (path, g);
  expectSameFile (g, readSafetensors (path));
  EXPECT_EQ (pcl::dss::test::listDir (dir), std::vector<std::string> ({"w.safetensors"}));

  // Marvin through the file API (dispatch on the extension)
  WeightFile m = g;
  m.metadata.clear ();
  const fs::path mpath = dir / "w.marvin";
  writeFileAtomic (mpath.string (), serializeMarvin (m));
  EXPECT_EQ (readWeightFile (mpath.string ()).tensors.size (), m.tensors.size ());

  // a folder that does not exist: IOError naming the file, nothing written
  const std::string bad = (dir / "no" / "such" / "w.safetensors").string ();
  const std::string e = ioErrorOf ([&] { writeSafetensors (bad, f); });
  EXPECT_EQ (e.rfind (bad + ": ", 0), 0u) << e;
  EXPECT_FALSE (fs::exists (dir / "no"));
  // a missing file, a folder
  const std::string e2 = ioErrorOf ([&] { readSafetensors ((dir / "missing.safetensors").string ()); });
  EXPECT_NE (e2.find ("missing.safetensors: cannot open"), std::string::npos) << e2;
  EXPECT_NE (ioErrorOf ([&] { readMarvin (dir.string ()); }).find ("directory"), std::string::npos);
  fs::remove_all (dir);
}

// ---- nets ---------------------------------------------------------------------------------------------------

TEST (NetWeights, SaveLoadRoundTripIsExact)
{
  const fs::path dir = pcl::dss::test::tempDir ("weights_net");
  auto a = pcl::dss::test::makeTinyNet (1, Phase::Test);
  auto b = pcl::dss::test::makeTinyNet (2, Phase::Test);
  const auto pa = a->params ();
  ASSERT_FALSE (pa.empty ());
  ASSERT_FALSE (pcl::dss::test::bitEqual (pa.at ("conv1.weight").blob->data, b->params ().at ("conv1.weight").blob->data));
  const std::string path = (dir / "tiny.safetensors").string ();
  saveWeights (*a, path, DType::Float32, {{"note", "test"}});
  const WeightFile f = readSafetensors (path);
  EXPECT_EQ (f.metadata.at ("note"), "test");
  EXPECT_EQ (f.tensors.size (), pa.size ());
  const auto rep = loadWeights (*b, path);
  EXPECT_EQ (rep.loaded.size (), pa.size ());
  EXPECT_TRUE (rep.missing.empty () && rep.unused.empty ());
  for (const auto& kv : pa)
    EXPECT_TRUE (pcl::dss::test::bitEqual (kv.second.blob->data, b->params ().at (kv.first).blob->data)) << kv.first;
  // same outputs on the same input
  std::mt19937_64 r1 (9), r2 (9);
  pcl::dss::test::fillInputs (*a, r1);
  pcl::dss::test::fillInputs (*b, r2);
  EXPECT_EQ (a->forward (), b->forward ());
  EXPECT_TRUE (pcl::dss::test::bitEqual (a->blob ("fc2").data, b->blob ("fc2").data));
  fs::remove_all (dir);
}

TEST (NetWeights, HalfAndMarvinImportRoundToStorage)
{
  auto a = pcl::dss::test::makeTinyNet (3, Phase::Test);
  auto b = pcl::dss::test::makeTinyNet (4, Phase::Test);
  for (DType t : {DType::Float16, DType::BFloat16}) {
    const WeightFile f = collectWeights (*a, t);
    for (const auto& r : f.tensors)
      EXPECT_EQ (r.dtype, t);
    loadWeights (*b, f, "mem");
    for (const auto& kv : a->params ()) {
      const auto va = kv.second.blob->data.toVector ();
      const auto vb = b->params ().at (kv.first).blob->data.toVector ();
      ASSERT_EQ (va.size (), vb.size ());
      for (std::size_t i = 0; i < va.size (); ++i)
        ASSERT_EQ (vb[i], t == DType::Float16 ? refHalfToFloat (refHalf (va[i])) : refBf16ToFloat (refBf16 (va[i])))
            << kv.first << " " << i;
    }
  }
  // Marvin (half) -> net: the same values as the half safetensors
  const WeightFile h = collectWeights (*a, DType::Float16);
  loadWeights (*b, h, "mem");
  const auto bytes = serializeMarvin (h);
  const WeightFile m = parseMarvin (bytes.data (), bytes.size (), "tiny.marvin");
  auto c = pcl::dss::test::makeTinyNet (5, Phase::Test);
  loadWeights (*c, m, "tiny.marvin");
  for (const auto& kv : b->params ())
    EXPECT_TRUE (pcl::dss::test::bitEqual (kv.second.blob->data, c->params ().at (kv.first).blob->data)) << kv.first;
}

TEST (NetWeights, ShapeMismatchNamesTensorFileAndShapes)
{
  auto a = pcl::dss::test::makeTinyNet (1, Phase::Test, /*conv_out=*/4);
  auto b = pcl::dss::test::makeTinyNet (2, Phase::Test, /*conv_out=*/5);
  const auto before = b->params ().at ("fc2.weight").blob->data.clone ();
  const WeightFile f = collectWeights (*a);
  const std::string e = ioErrorOf ([&] { loadWeights (*b, f, "model_a.safetensors"); });
  EXPECT_EQ (e.rfind ("model_a.safetensors: ", 0), 0u) << e;
  EXPECT_NE (e.find ("'conv1.bias'"), std::string::npos) << e; // the first mismatch in name order
  EXPECT_NE (e.find ("has shape [4] in the file but [5] in net 'tiny'"), std::string::npos) << e;
  // only the weight differs: the message names it with both shapes
  WeightFile g = collectWeights (*b);
  for (auto& t : g.tensors)
    if (t.name == "conv1.weight")
      t = *f.find ("conv1.weight");
  const std::string e2 = ioErrorOf ([&] { loadWeights (*b, g, "model_b.safetensors"); });
  EXPECT_NE (e2.find ("model_b.safetensors: tensor 'conv1.weight' has shape [4, 2, 3, 3, 3] in the file but "
                      "[5, 2, 3, 3, 3] in net 'tiny'"),
             std::string::npos)
      << e2;
  // nothing was changed, not even the tensors whose shapes match
  EXPECT_TRUE (pcl::dss::test::bitEqual (before, b->params ().at ("fc2.weight").blob->data));
}

TEST (NetWeights, MissingAndUnusedTensors)
{
  auto a = pcl::dss::test::makeTinyNet (1, Phase::Test);
  WeightFile f = collectWeights (*a);
  WeightFile less;
  for (const auto& t : f.tensors)
    if (t.name != "fc1.bias")
      less.add (t);
  auto b = pcl::dss::test::makeTinyNet (2, Phase::Test);
  std::string e = ioErrorOf ([&] { loadWeights (*b, less, "less.safetensors"); });
  EXPECT_NE (e.find ("'fc1.bias'"), std::string::npos) << e;
  EXPECT_NE (e.find ("missing"), std::string::npos) << e;
  LoadWeightsOptions o;
  o.allow_missing = true;
  const auto rep = loadWeights (*b, less, "less.safetensors", o);
  EXPECT_EQ (rep.missing, std::vector<std::string> ({"fc1.bias"}));

  WeightFile more = f;
  more.add (WeightRecord::fromFloat ("extra.weight", {2}, {1.f, 2.f}));
  e = ioErrorOf ([&] { loadWeights (*b, more, "more.safetensors"); });
  EXPECT_NE (e.find ("'extra.weight'"), std::string::npos) << e;
  o = LoadWeightsOptions ();
  o.allow_unused = true;
  EXPECT_EQ (loadWeights (*b, more, "more.safetensors", o).unused, std::vector<std::string> ({"extra.weight"}));

  // a prefix as PyTorch state dicts carry
  WeightFile pre;
  for (auto t : f.tensors) {
    t.name = "model." + t.name;
    pre.add (t);
  }
  o = LoadWeightsOptions ();
  o.strip_prefix = "model.";
  EXPECT_EQ (loadWeights (*b, pre, "pre.safetensors", o).loaded.size (), f.tensors.size ());
  EXPECT_THROW (loadWeights (*b, pre, "pre.safetensors"), IOError);
}

TEST (NetWeights, CorruptFilesLeaveTheNetUnchanged)
{
  const fs::path dir = pcl::dss::test::tempDir ("weights_corrupt");
  auto a = pcl::dss::test::makeTinyNet (1, Phase::Test);
  auto b = pcl::dss::test::makeTinyNet (2, Phase::Test);
  const std::string path = (dir / "a.safetensors").string ();
  saveWeights (*a, path);
  const auto bytes = pcl::dss::test::slurp (path);
  const auto ref = collectWeights (*b);
  const std::string cut = (dir / "cut.safetensors").string ();
  for (std::size_t len : {std::size_t (0), std::size_t (7), std::size_t (8), std::size_t (100), bytes.size () / 2,
                          bytes.size () - 1}) {
    pcl::dss::test::spit (cut, std::vector<std::uint8_t> (bytes.begin (), bytes.begin () + static_cast<long> (len)));
    const std::string e = ioErrorOf ([&] { loadWeights (*b, cut); });
    EXPECT_EQ (e.rfind (cut + ": ", 0), 0u) << e;
  }
  expectSameFile (ref, collectWeights (*b));
  fs::remove_all (dir);
}
