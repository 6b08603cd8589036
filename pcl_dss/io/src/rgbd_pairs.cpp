/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/rgbd_pairs.h>

#include "image_codec.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>

namespace pcl {
namespace dss {

CameraModel
nyuDepthCamera ()
{
  // NYU Depth v2 toolbox, camera_params.m (depth camera)
  return CameraModel (5.8262448167737955e+02f, 5.8269103270988637e+02f, 3.1304475870804731e+02f,
                      2.3844389626620386e+02f, 640, 480, 0.f);
}

CameraModel
tumDefaultCamera ()
{
  return CameraModel (525.f, 525.f, 319.5f, 239.5f, 640, 480, 0.f);
}

namespace {

/** Reads one PGM header field (an unsigned integer), skipping whitespace and '#' comments. */
long
pgmField (const std::string& b, std::size_t& pos, const std::string& source, const char* what)
{
  detail::skipPNMSpace (b, pos);
  if (pos >= b.size ())
    throw IOError (source, std::string ("truncated PGM header (no ") + what + ")");
  if (!std::isdigit (static_cast<unsigned char> (b[pos])))
    throw IOError (source, std::string ("malformed PGM header (") + what + " is not a number)");
  long v = 0;
  while (pos < b.size () && std::isdigit (static_cast<unsigned char> (b[pos]))) {
    v = v * 10 + (b[pos] - '0');
    if (v > 1000000)
      throw IOError (source, std::string ("PGM ") + what + " out of range");
    ++pos;
  }
  return v;
}

/** A caller-given camera counts when its focal lengths and principal point are usable; its size comes from the
 * depth image. */
bool
hasIntrinsics (const CameraModel& c)
{
  return std::isfinite (c.fx) && std::isfinite (c.fy) && std::isfinite (c.cx) && std::isfinite (c.cy) && c.fx > 0.f
         && c.fy > 0.f && c.Rtilt.allFinite ();
}

void
checkSameSize (const DepthImage& d, const ColorImage& c, const std::string& depth_path, const std::string& color_path)
{
  if (d.width != c.width || d.height != c.height)
    throw IOError (color_path, "colour is " + std::to_string (c.width) + "x" + std::to_string (c.height)
                                   + " but the depth " + depth_path + " is " + std::to_string (d.width) + "x"
                                   + std::to_string (d.height) + " (the pair must have one size)");
}

RGBDFrame
makeFrame (DepthImage&& d, ColorImage&& c, const CameraModel& camera, const std::string& name)
{
  RGBDFrame f;
  f.name = name;
  f.camera = camera;
  f.camera.width = d.width;
  f.camera.height = d.height;
  f.depth = std::move (d.data);
  f.color_width = c.width;
  f.color_height = c.height;
  f.rgb = std::move (c.rgb);
  return f;
}

/** PCL's tokens of a PCD line (split at blanks, tabs and CRs, empty tokens dropped). */
std::vector<std::string>
pcdTokens (const std::string& b, std::size_t begin, std::size_t end)
{
  std::vector<std::string> tok;
  for (std::size_t i = begin; i < end;) {
    while (i < end && (b[i] == ' ' || b[i] == '\t' || b[i] == '\r'))
      ++i;
    std::size_t j = i;
    while (j < end && b[j] != ' ' && b[j] != '\t' && b[j] != '\r')
      ++j;
    if (j > i)
      tok.push_back (b.substr (i, j - i));
    i = j;
  }
  return tok;
}

/** One ascii value of a field of type \a type ('F': a number or nan; 'I': an integer; 'U': a non-negative one). */
bool
pcdAsciiValue (const std::string& t, char type)
{
  const char* b = t.data ();
  const char* e = b + t.size ();
  if (type == 'F') {
    double v = 0.0;
    const auto r = std::from_chars (b, e, v);
    return r.ec == std::errc () && r.ptr == e;
  }
  if (type == 'I') {
    long long v = 0;
    const auto r = std::from_chars (b, e, v);
    return r.ec == std::errc () && r.ptr == e;
  }
  unsigned long long v = 0;
  const auto r = std::from_chars (b, e, v);
  return r.ec == std::errc () && r.ptr == e;
}

/** What PCL 1.13 does with the bytes after the DATA line, checked before it does it: its header loop reads on after
 * DATA, skipping empty and '#' lines and taking a line that starts with a header key as more header (a bare
 * "FIELDS" there makes it crash), and it segfaults on a line of blanks. Ascii data must also be POINTS lines of
 * numbers, one per field element (PCL reads non-numbers silently as 0). */
void
checkPCDDataSection (const std::string& b, const PCDHeaderInfo& h, const std::string& source)
{
  static const char* const keys[]
      = {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  for (std::size_t p = h.header_bytes; p < b.size ();) {
    std::size_t e = b.find ('\n', p);
    if (e == std::string::npos)
      e = b.size ();
    if (e == p) { // empty line: PCL reads the next one
      p = e + 1;
      continue;
    }
    const std::vector<std::string> tok = pcdTokens (b, p, std::min (e, p + 4096));
    if (tok.empty () && b.find_first_not_of (" \t\r", p) >= e)
      throw IOError (source, "malformed PCD: a line of blanks after the DATA line (PCL cannot read it)");
    if (!tok.empty () && tok[0][0] == '#') { // a comment to PCL
      p = e + 1;
      continue;
    }
    for (const char* k : keys)
      if (!tok.empty () && tok[0].compare (0, std::strlen (k), k) == 0)
        throw IOError (source, std::string ("malformed PCD: the data starts with the header key ") + k);
    break;
  }
  if (h.data != "ascii")
    return;
  std::size_t per_line = 0;
  std::vector<char> type_of; // the type of each value on a line
  for (std::size_t i = 0; i < h.fields.size (); ++i) {
    per_line += static_cast<std::size_t> (h.counts[i]);
    type_of.insert (type_of.end (), static_cast<std::size_t> (h.counts[i]), h.types[i]);
  }
  std::size_t lines = 0, line_no = 0;
  for (std::size_t p = h.header_bytes; p < b.size ();) {
    std::size_t e = b.find ('\n', p);
    if (e == std::string::npos)
      e = b.size ();
    ++line_no;
    if (e > p) {
      const std::vector<std::string> tok = pcdTokens (b, p, e);
      if (tok.size () != per_line)
        throw IOError (source, "malformed PCD ascii data: data line " + std::to_string (line_no) + " has "
                                   + std::to_string (tok.size ()) + " values, the fields need "
                                   + std::to_string (per_line));
      for (std::size_t k = 0; k < tok.size (); ++k)
        if (!pcdAsciiValue (tok[k], type_of[k]))
          throw IOError (source, "malformed PCD ascii data: data line " + std::to_string (line_no) + " value '"
                                     + detail::oneLine (tok[k].substr (0, 24)) + "' is not a number of type "
                                     + type_of[k]);
      if (++lines > h.points)
        throw IOError (source,
                       "malformed PCD ascii data: more than POINTS (" + std::to_string (h.points) + ") data lines");
    }
    p = e + 1;
  }
  if (lines < h.points)
    throw IOError (source, "truncated PCD ascii data (" + std::to_string (lines) + " of " + std::to_string (h.points)
                               + " points)");
}

} // namespace

DepthImage
parseNYUDepthPGM (const std::string& b, const std::string& source)
{
  if (b.empty ())
    throw IOError (source, "empty file");
  if (b.size () < 2 || b[0] != 'P' || b[1] != '5')
    throw IOError (source, "not a binary PGM (magic number P5 expected)");
  std::size_t pos = 2;
  const long w = pgmField (b, pos, source, "width");
  const long h = pgmField (b, pos, source, "height");
  const long maxval = pgmField (b, pos, source, "maxval");
  if (w <= 0 || h <= 0)
    throw IOError (source, "PGM size " + std::to_string (w) + "x" + std::to_string (h) + " is empty");
  if (w * h > 100000000L)
    throw IOError (source, "PGM size " + std::to_string (w) + "x" + std::to_string (h) + " is too large");
  if (maxval <= 0 || maxval > 65535)
    throw IOError (source, "PGM maxval " + std::to_string (maxval) + " out of range 1..65535");
  if (maxval < 256)
    throw IOError (source, "8-bit PGM: NYU raw depth is 16-bit disparity");
  if (pos >= b.size () || !std::isspace (static_cast<unsigned char> (b[pos])))
    throw IOError (source, "malformed PGM header (no whitespace after maxval)");
  ++pos; // exactly one whitespace character before the raster
  const std::size_t need = static_cast<std::size_t> (w) * h * 2;
  if (b.size () - pos < need)
    throw IOError (source, "truncated PGM data (" + std::to_string (b.size () - pos) + " of " + std::to_string (need)
                               + " bytes)");
  DepthImage out;
  out.width = static_cast<int> (w);
  out.height = static_cast<int> (h);
  out.data.resize (static_cast<std::size_t> (w) * h);
  const auto* raw = reinterpret_cast<const unsigned char*> (b.data () + pos);
  for (std::size_t i = 0; i < out.data.size (); ++i) {
    const unsigned d = raw[2 * i] | (unsigned (raw[2 * i + 1]) << 8); // little-endian (NYU), not the PGM spec
    float m = 0.f;
    if (d < 2047u && d > 0u) {
      const float den = 1092.5f - static_cast<float> (d);
      if (den > 0.f) {
        m = 351.3f / den;
        if (!(m <= 10.f)) // the NYU toolbox clips at 10 m; beyond it is noise
          m = 0.f;
      }
    }
    out.data[i] = m;
  }
  return out;
}

DepthImage
loadNYUDepthPGM (const std::string& path)
{
  return parseNYUDepthPGM (readFileToString (path, detail::kMaxImageFileBytes), path);
}

RGBDFrame
loadNYUFrame (const std::string& depth_path, const std::string& color_path, const CameraModel& camera)
{
  DepthImage d = loadNYUDepthPGM (depth_path);
  ColorImage c = loadColorImage (color_path);
  checkSameSize (d, c, depth_path, color_path);
  CameraModel cam = camera;
  if (!hasIntrinsics (cam)) {
    cam = nyuDepthCamera ();
    if (cam.width != d.width || cam.height != d.height)
      throw IOError (depth_path, "depth is " + std::to_string (d.width) + "x" + std::to_string (d.height)
                                     + "; NYU's default intrinsics are for 640x480 (pass a CameraModel)");
  }
  return makeFrame (std::move (d), std::move (c), cam, std::filesystem::path (depth_path).stem ().string ());
}

RGBDFrame
loadTUMFrame (const std::string& depth_path, const std::string& color_path, const CameraModel& camera)
{
  DepthImage d = loadDepthPNG (depth_path, 5000.f);
  ColorImage c = loadColorImage (color_path);
  checkSameSize (d, c, depth_path, color_path);
  CameraModel cam = camera;
  if (!hasIntrinsics (cam))
    cam = tumDefaultCamera ();
  return makeFrame (std::move (d), std::move (c), cam, std::filesystem::path (depth_path).stem ().string ());
}

PCDHeaderInfo
parsePCDHeader (const std::string& b, const std::string& source)
{
  if (b.empty ())
    throw IOError (source, "empty file");
  PCDHeaderInfo h;
  bool have_fields = false, have_size = false, have_type = false, have_count = false, have_width = false,
       have_points = false;
  std::size_t pos = 0;
  int lines = 0;
  auto toSize = [&] (const std::string& tok, const char* key) {
    std::size_t v = 0;
    if (tok.empty () || tok.size () > 10 || tok.find_first_not_of ("0123456789") != std::string::npos)
      throw IOError (source, std::string ("malformed PCD header: ") + key + " value '" + tok.substr (0, 16)
                                 + "' is not a non-negative integer");
    v = std::stoull (tok);
    return v;
  };
  while (true) {
    if (pos >= b.size ())
      throw IOError (source, "malformed PCD: header without a DATA line");
    if (++lines > 1000 || pos > 65536)
      throw IOError (source, "malformed PCD: header too long (no DATA line)");
    std::size_t eol = b.find ('\n', pos);
    if (eol == std::string::npos)
      eol = b.size ();
    std::string line = b.substr (pos, eol - pos);
    pos = std::min (b.size (), eol + 1);
    const bool raw_empty = line.empty (); // before a CR is dropped: PCL skips only truly empty lines
    if (!line.empty () && line.back () == '\r')
      line.pop_back ();
    std::vector<std::string> tok;
    for (std::size_t i = 0; i < line.size ();) {
      while (i < line.size () && std::isspace (static_cast<unsigned char> (line[i])))
        ++i;
      std::size_t j = i;
      while (j < line.size () && !std::isspace (static_cast<unsigned char> (line[j])))
        ++j;
      if (j > i)
        tok.push_back (line.substr (i, j - i));
      i = j;
    }
    if (tok.empty () && !raw_empty)
      // PCL 1.13's header reader dereferences the first token of a line of blanks (a segfault): refuse it here
      throw IOError (source, "malformed PCD header: line " + std::to_string (lines)
                                 + " holds only blanks (PCL cannot read it)");
    if (tok.empty () || tok[0][0] == '#')
      continue;
    const std::string key = tok[0];
    const std::vector<std::string> val (tok.begin () + 1, tok.end ());
    if (val.size () > 256)
      throw IOError (source, "malformed PCD header: too many values for " + key.substr (0, 16));
    if (key == "VERSION" || key == "VIEWPOINT")
      continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      h.fields = val;
      have_fields = true;
    } else if (key == "SIZE") {
      h.sizes.clear ();
      for (const auto& v : val) {
        const std::size_t s = toSize (v, "SIZE");
        if (s != 1 && s != 2 && s != 4 && s != 8)
          throw IOError (source, "malformed PCD header: SIZE " + v + " is not 1, 2, 4 or 8");
        h.sizes.push_back (static_cast<int> (s));
      }
      have_size = true;
    } else if (key == "TYPE") {
      h.types.clear ();
      for (const auto& v : val) {
        if (v.size () != 1 || (v[0] != 'I' && v[0] != 'U' && v[0] != 'F'))
          throw IOError (source, "malformed PCD header: TYPE '" + v.substr (0, 8) + "' is not I, U or F");
        h.types.push_back (v[0]);
      }
      have_type = true;
    } else if (key == "COUNT") {
      h.counts.clear ();
      for (const auto& v : val) {
        const std::size_t c = toSize (v, "COUNT");
        if (c == 0 || c > 100000)
          throw IOError (source, "malformed PCD header: COUNT " + v + " out of range");
        h.counts.push_back (static_cast<int> (c));
      }
      have_count = true;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (val.size () != 1)
        throw IOError (source, "malformed PCD header: " + key + " needs one value");
      const std::size_t v = toSize (val[0], key.c_str ());
      if (key == "WIDTH") {
        h.width = v;
        have_width = true;
      } else if (key == "HEIGHT")
        h.height = v;
      else {
        h.points = v;
        have_points = true;
      }
    } else if (key == "DATA") {
      if (val.size () != 1 || (val[0] != "ascii" && val[0] != "binary" && val[0] != "binary_compressed"))
        throw IOError (source, "malformed PCD header: DATA must be ascii, binary or binary_compressed");
      h.data = val[0];
      break;
    } else
      throw IOError (source, "malformed PCD header: unknown key '" + key.substr (0, 24) + "'");
  }
  h.header_bytes = pos;
  if (!have_fields || h.fields.empty ())
    throw IOError (source, "malformed PCD header: no FIELDS");
  if (!have_size || !have_type)
    throw IOError (source, "malformed PCD header: no SIZE or TYPE");
  if (!have_count)
    h.counts.assign (h.fields.size (), 1);
  if (h.sizes.size () != h.fields.size () || h.types.size () != h.fields.size ()
      || h.counts.size () != h.fields.size ())
    throw IOError (source, "malformed PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths");
  for (std::size_t i = 0; i < h.fields.size (); ++i)
    if (h.types[i] == 'F' && h.sizes[i] != 4 && h.sizes[i] != 8)
      throw IOError (source, "malformed PCD header: float field " + h.fields[i].substr (0, 24) + " of size "
                                 + std::to_string (h.sizes[i]));
  if (!have_width)
    throw IOError (source, "malformed PCD header: no WIDTH");
  if (h.width > 100000000u || h.height > 100000000u)
    throw IOError (source, "malformed PCD header: WIDTH or HEIGHT too large");
  if (!have_points)
    h.points = h.width * h.height;
  if (h.width * h.height != h.points)
    throw IOError (source, "malformed PCD header: WIDTH x HEIGHT (" + std::to_string (h.width) + " x "
                               + std::to_string (h.height) + ") != POINTS (" + std::to_string (h.points) + ")");
  if (h.points > 100000000u)
    throw IOError (source, "malformed PCD header: too many points");
  if (h.points == 0)
    throw IOError (source, "malformed PCD: no points");
  for (std::size_t i = 0; i < h.fields.size (); ++i)
    h.point_bytes += static_cast<std::size_t> (h.sizes[i]) * h.counts[i];
  const std::size_t need = h.points * h.point_bytes;
  const std::size_t have = b.size () - h.header_bytes;
  if (h.data == "binary" && have < need)
    throw IOError (source,
                   "truncated PCD binary data (" + std::to_string (have) + " of " + std::to_string (need) + " bytes)");
  checkPCDDataSection (b, h, source);
  if (h.data == "binary_compressed") {
    if (have < 8)
      throw IOError (source, "truncated PCD binary_compressed data (no size words)");
    std::uint32_t csize = 0, usize = 0;
    std::memcpy (&csize, b.data () + h.header_bytes, 4);
    std::memcpy (&usize, b.data () + h.header_bytes + 4, 4);
    if (usize != need)
      throw IOError (source, "malformed PCD binary_compressed data (uncompressed size " + std::to_string (usize)
                                 + ", header says " + std::to_string (need) + ")");
    if (csize == 0 || have - 8 < csize)
      throw IOError (source, "truncated PCD binary_compressed data (" + std::to_string (have - 8) + " of "
                                 + std::to_string (csize) + " bytes)");
  }
  return h;
}

pcl::PointCloud<pcl::PointXYZRGB>::Ptr
loadPCD (const std::string& path)
{
  // validate first: PCL 1.13's PCDReader crashes on some malformed files
  const PCDHeaderInfo header = parsePCDHeader (readFileToString (path, detail::kMaxPCDBytes), path);
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  int res = -1;
  try {
    res = reader.read (path, blob);
  } catch (const std::exception& e) {
    throw IOError (path, "malformed PCD: " + detail::oneLine (e.what ()));
  }
  if (res < 0)
    throw IOError (path, "malformed PCD (PCL's reader failed, code " + std::to_string (res) + ")");
  // PCL must have read the header as we did (else its cloud is not the file's)
  if (blob.width != header.width || blob.height != header.height
      || static_cast<std::size_t> (blob.width) * blob.height == 0)
    throw IOError (path, "malformed PCD (PCL read " + std::to_string (blob.width) + "x" + std::to_string (blob.height)
                             + " points, the header says " + std::to_string (header.width) + "x"
                             + std::to_string (header.height) + ")");
  bool has_x = false, has_y = false, has_z = false, has_rgb = false;
  for (const auto& f : blob.fields) {
    has_x |= f.name == "x";
    has_y |= f.name == "y";
    has_z |= f.name == "z";
    has_rgb |= f.name == "rgb" || f.name == "rgba";
  }
  if (!has_x || !has_y || !has_z)
    throw IOError (path, "PCD has no x, y, z fields");
  if (blob.data.size () < static_cast<std::size_t> (blob.row_step) * blob.height)
    throw IOError (path, "PCD data shorter than its header says");
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  if (has_rgb) {
    pcl::fromPCLPointCloud2 (blob, *cloud);
    return cloud;
  }
  pcl::PointCloud<pcl::PointXYZ> xyz; // no colour in the file: white points (and no PCL warning about 'rgb')
  pcl::fromPCLPointCloud2 (blob, xyz);
  cloud->resize (xyz.size ());
  cloud->width = xyz.width;
  cloud->height = xyz.height;
  cloud->is_dense = xyz.is_dense;
  cloud->sensor_origin_ = xyz.sensor_origin_;
  cloud->sensor_orientation_ = xyz.sensor_orientation_;
  for (std::size_t i = 0; i < xyz.size (); ++i) {
    auto& p = (*cloud)[i];
    p.x = xyz[i].x;
    p.y = xyz[i].y;
    p.z = xyz[i].z;
    p.r = p.g = p.b = p.a = 255;
  }
  return cloud;
}

} // namespace dss
} // namespace pcl
