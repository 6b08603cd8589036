/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <system_error>

namespace pcl {
namespace dss {

int
numChannels (TSDFEncoding e)
{
  switch (e) {
  case TSDFEncoding::DIRECTIONAL:
  case TSDFEncoding::PROJECTIVE_DIRECTIONAL:
    return 3;
  case TSDFEncoding::SINGLE:
    return 1;
  case TSDFEncoding::DIRECTIONAL_RGB:
    return 6;
  }
  return 0;
}

std::string
encodingName (TSDFEncoding e)
{
  switch (e) {
  case TSDFEncoding::DIRECTIONAL:
    return "directional";
  case TSDFEncoding::PROJECTIVE_DIRECTIONAL:
    return "projective";
  case TSDFEncoding::SINGLE:
    return "single";
  case TSDFEncoding::DIRECTIONAL_RGB:
    return "directional_rgb";
  }
  return "unknown";
}

TSDFEncoding
parseEncoding (const std::string& name)
{
  for (int e = 0; e < 4; ++e)
    if (encodingName (static_cast<TSDFEncoding> (e)) == name)
      return static_cast<TSDFEncoding> (e);
  DSS_THROW (InvalidInput, "pcl::dss::parseEncoding",
             "unknown encoding '" + name + "' (directional, projective, single, directional_rgb)");
}

TSDFGrid
TSDFGrid::fromVoxelGrid (const VoxelGrid& g, float room_yaw)
{
  TSDFGrid t;
  const float c = std::cos (room_yaw), s = std::sin (room_yaw);
  t.axes << c, s, 0.f, -s, c, 0.f, 0.f, 0.f, 1.f;
  t.origin = t.axes.transpose () * g.origin;
  t.voxel_size = Eigen::Vector3f::Constant (g.voxel_size);
  return t;
}

TSDFGrid
TSDFGrid::fromBox (const OrientedBox3D& box, float padding, const Eigen::Vector3i& dims)
{
  TSDFGrid t;
  const Eigen::Vector3f h = padding * box.half_size;
  t.axes = box.basis;
  t.voxel_size = (2.f * h).cwiseQuotient (dims.cast<float> ());
  t.origin = box.centroid - box.basis.transpose () * h;
  return t;
}

// ---------------------------------------------------------------------------------------------------------------

float
TSDFVolume::at (std::size_t linear) const
{
  return half ? halfToFloat (half_data[linear]) : data[linear];
}

float
TSDFVolume::metresPerUnit (std::size_t grid, int channel) const
{
  const TSDFGrid& g = grids.at (grid);
  if (encoding == TSDFEncoding::SINGLE)
    return g.voxel_size.maxCoeff ();
  if (channel < 3)
    return g.voxel_size[channel];
  return 1.f;
}

void
TSDFVolume::resize (std::size_t n)
{
  if (grids.size () != n)
    grids.resize (n);
  const std::size_t total = n * channels * voxelsPerGrid ();
  if (half) {
    half_data.resize (total);
    data.clear ();
  } else {
    data.resize (total);
    half_data.clear ();
  }
}

std::vector<float>
TSDFVolume::toFloat () const
{
  if (!half)
    return data;
  std::vector<float> f (half_data.size ());
  for (std::size_t i = 0; i < f.size (); ++i)
    f[i] = halfToFloat (half_data[i]);
  return f;
}

// ---------------------------------------------------------------------------------------------------------------
// .tsdf files: little-endian binary, see docs/tsdf.md

namespace {

constexpr char kMagic[8] = {'D', 'S', 'S', 'T', 'S', 'D', 'F', '1'};
constexpr std::uint32_t kVersion = 1;

template <typename T>
void
put (std::string& s, const T& v)
{
  s.append (reinterpret_cast<const char*> (&v), sizeof (T));
}

/** Write \a header then \a bytes of \a payload to \a path atomically (atomicWrite: temporary file, then rename). The
 * folder must exist: a missing one is an error, as a mistyped output path should be, not created. */
void
writeAtomically (const std::string& path, const std::string& header, const char* payload, std::size_t bytes)
{
  const std::filesystem::path parent = std::filesystem::path (path).parent_path ();
  std::error_code ec;
  if (!parent.empty () && !std::filesystem::is_directory (parent, ec))
    throw IOError (path, "cannot open for writing: no folder " + parent.string ());
  atomicWrite (path, [&] (const std::string& tmp) {
    // the system's reason (errno of the failed call, else what the folder shows) instead of a guess
    auto why = [&] { return errno != 0 ? std::string (std::strerror (errno)) : writeProblem (path); };
    errno = 0;
    std::ofstream f (tmp, std::ios::binary | std::ios::trunc);
    if (!f)
      throw IOError (path, "cannot open for writing: " + why ());
    f.write (header.data (), static_cast<std::streamsize> (header.size ()));
    if (bytes)
      f.write (payload, static_cast<std::streamsize> (bytes));
    f.flush ();
    if (!f)
      throw IOError (path, "write failed: " + why ());
  });
}

struct Reader
{
  const std::uint8_t* p;
  std::size_t left;
  const std::string& name;

  template <typename T>
  T
  get (const char* what)
  {
    if (left < sizeof (T))
      throw IOError (name, std::string ("truncated header (") + what + ")");
    T v;
    std::memcpy (&v, p, sizeof (T));
    p += sizeof (T);
    left -= sizeof (T);
    return v;
  }
};

} // namespace

void
saveTSDFVolume (const std::string& path, const TSDFVolume& vol)
{
  if (vol.channels != numChannels (vol.encoding)
      || (vol.half ? vol.half_data.size () : vol.data.size ()) != vol.size ())
    throw IOError (path, "volume is inconsistent (channels or storage size do not match)");
  std::string h (kMagic, 8);
  put (h, kVersion);
  put (h, static_cast<std::uint32_t> (vol.encoding));
  put (h, static_cast<std::uint32_t> (vol.channels));
  put (h, static_cast<std::uint32_t> (vol.half ? 1 : 0));
  for (int a = 0; a < 3; ++a)
    put (h, static_cast<std::int32_t> (vol.dims[a]));
  put (h, vol.truncation);
  put (h, static_cast<std::uint64_t> (vol.grids.size ()));
  for (const TSDFGrid& g : vol.grids) {
    for (int a = 0; a < 3; ++a)
      put (h, g.origin[a]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        put (h, g.axes (r, c));
    for (int a = 0; a < 3; ++a)
      put (h, g.voxel_size[a]);
  }
  if (vol.half)
    writeAtomically (path, h, reinterpret_cast<const char*> (vol.half_data.data ()), vol.half_data.size () * 2);
  else
    writeAtomically (path, h, reinterpret_cast<const char*> (vol.data.data ()), vol.data.size () * 4);
}

TSDFVolume
parseTSDFVolume (const std::uint8_t* bytes, std::size_t size, const std::string& name)
{
  Reader r{bytes, size, name};
  if (size < 8 || std::memcmp (bytes, kMagic, 8) != 0)
    throw IOError (name, "not a .tsdf file (bad magic)");
  r.p += 8;
  r.left -= 8;
  const auto version = r.get<std::uint32_t> ("version");
  if (version != kVersion)
    throw IOError (name, "unsupported .tsdf version " + std::to_string (version));
  const auto enc = r.get<std::uint32_t> ("encoding");
  if (enc > 3)
    throw IOError (name, "unknown encoding " + std::to_string (enc));
  TSDFVolume v;
  v.encoding = static_cast<TSDFEncoding> (enc);
  const auto ch = r.get<std::uint32_t> ("channels");
  if (static_cast<int> (ch) != numChannels (v.encoding))
    throw IOError (name, "channel count " + std::to_string (ch) + " does not match the encoding");
  v.channels = static_cast<int> (ch);
  const auto dtype = r.get<std::uint32_t> ("dtype");
  if (dtype > 1)
    throw IOError (name, "unknown value type " + std::to_string (dtype));
  v.half = dtype == 1;
  for (int a = 0; a < 3; ++a) {
    v.dims[a] = r.get<std::int32_t> ("dims");
    if (v.dims[a] <= 0 || v.dims[a] > kMaxTSDFDim)
      throw IOError (name, "grid dimension " + std::to_string (v.dims[a]) + " out of range");
  }
  v.truncation = r.get<float> ("truncation");
  if (!(std::isfinite (v.truncation) && v.truncation > 0.f))
    throw IOError (name, "truncation must be positive");
  const auto ng = r.get<std::uint64_t> ("grid count");
  if (ng == 0 || ng > kMaxTSDFGrids)
    throw IOError (name, "grid count " + std::to_string (ng) + " out of range");
  if (r.left / (15 * sizeof (float)) < ng)
    throw IOError (name, "truncated grid table");
  v.grids.resize (static_cast<std::size_t> (ng));
  for (TSDFGrid& g : v.grids) {
    for (int a = 0; a < 3; ++a)
      g.origin[a] = r.get<float> ("origin");
    for (int rr = 0; rr < 3; ++rr)
      for (int c = 0; c < 3; ++c)
        g.axes (rr, c) = r.get<float> ("axes");
    for (int a = 0; a < 3; ++a)
      g.voxel_size[a] = r.get<float> ("voxel size");
    if (!g.origin.allFinite () || !g.axes.allFinite () || !g.voxel_size.allFinite ()
        || (g.voxel_size.array () <= 0.f).any ())
      throw IOError (name, "grid with a non-finite or non-positive value");
  }
  const std::size_t count = v.size (); // <= 1e5 * 6 * 2048^3 fits in 64 bits
  const std::size_t elem = v.half ? 2 : 4;
  if (r.left / elem != count || r.left % elem != 0)
    throw IOError (name, "data size " + std::to_string (r.left) + " bytes does not match the header ("
                             + std::to_string (count) + " values)");
  if (v.half) {
    v.half_data.resize (count);
    std::memcpy (v.half_data.data (), r.p, count * 2);
  } else {
    v.data.resize (count);
    std::memcpy (v.data.data (), r.p, count * 4);
  }
  return v;
}

TSDFVolume
loadTSDFVolume (const std::string& path)
{
  std::ifstream f (path, std::ios::binary);
  if (!f)
    throw IOError (path, "cannot open for reading");
  std::vector<std::uint8_t> bytes ((std::istreambuf_iterator<char> (f)), std::istreambuf_iterator<char> ());
  if (f.bad ())
    throw IOError (path, "read failed");
  return parseTSDFVolume (bytes.data (), bytes.size (), path);
}

void
saveTSDFNpy (const std::string& path, const TSDFVolume& vol, std::size_t grid)
{
  if (grid >= vol.numGrids ())
    throw IOError (path,
                   "grid " + std::to_string (grid) + " out of range (" + std::to_string (vol.numGrids ()) + " grids)");
  if ((vol.half ? vol.half_data.size () : vol.data.size ()) != vol.size ())
    throw IOError (path, "volume storage size does not match its header");
  std::ostringstream d;
  d << "{'descr': '<f4', 'fortran_order': False, 'shape': (" << vol.channels << ", " << vol.dims.x () << ", "
    << vol.dims.y () << ", " << vol.dims.z () << "), }";
  std::string dict = d.str ();
  const std::size_t pre = 10; // magic(6) + version(2) + header length(2)
  std::size_t total = pre + dict.size () + 1;
  dict.append ((64 - total % 64) % 64, ' ');
  dict.push_back ('\n');
  std::string h ("\x93NUMPY\x01\x00", 8);
  put (h, static_cast<std::uint16_t> (dict.size ()));
  h += dict;
  const std::size_t n = static_cast<std::size_t> (vol.channels) * vol.voxelsPerGrid ();
  const std::size_t off = grid * n;
  if (vol.half) {
    std::vector<float> f (n);
    for (std::size_t i = 0; i < n; ++i)
      f[i] = halfToFloat (vol.half_data[off + i]);
    writeAtomically (path, h, reinterpret_cast<const char*> (f.data ()), n * 4);
  } else
    writeAtomically (path, h, reinterpret_cast<const char*> (vol.data.data () + off), n * 4);
}

TSDFSurfaceVoxelVector
nearSurfaceVoxels (const TSDFVolume& vol, std::size_t grid, float threshold)
{
  if (grid >= vol.numGrids ())
    DSS_THROW (InvalidInput, "pcl::dss::nearSurfaceVoxels",
               "grid " + std::to_string (grid) + " out of range (" + std::to_string (vol.numGrids ()) + " grids)");
  const int nd = std::min (vol.encoding == TSDFEncoding::SINGLE ? 1 : 3, vol.channels);
  TSDFSurfaceVoxelVector out;
  for (int i = 0; i < vol.dims.x (); ++i)
    for (int j = 0; j < vol.dims.y (); ++j)
      for (int k = 0; k < vol.dims.z (); ++k) {
        TSDFSurfaceVoxel s;
        bool near = false;
        for (int c = 0; c < nd; ++c) {
          const float v = vol.value (grid, c, i, j, k);
          near = near || std::abs (v) < threshold;
          s.magnitude = std::max (s.magnitude, std::abs (v));
          s.behind = std::signbit (v);
        }
        if (!near)
          continue;
        s.center = vol.grids[grid].center (i, j, k);
        out.push_back (s);
      }
  return out;
}

} // namespace dss
} // namespace pcl
