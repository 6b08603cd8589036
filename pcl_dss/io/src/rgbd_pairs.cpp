/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/atomic_file.h>
#include <pcl/dss/io/rgbd_pairs.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <cctype>
#include <cmath>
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
  for (;;) {
    while (pos < b.size () && std::isspace (static_cast<unsigned char> (b[pos])))
      ++pos;
    if (pos < b.size () && b[pos] == '#') {
      while (pos < b.size () && b[pos] != '\n' && b[pos] != '\r')
        ++pos;
      continue;
    }
    break;
  }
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

void
checkSameSize (const DepthImage& d, const ColorImage& c, const std::string& depth_path, const std::string& color_path)
{
  if (d.width != c.width || d.height != c.height)
    throw IOError (color_path, "colour is " + std::to_string (c.width) + "x" + std::to_string (c.height) +
                                   " but the depth " + depth_path + " is " + std::to_string (d.width) + "x" +
                                   std::to_string (d.height) + " (the pair must have one size)");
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
    throw IOError (source, "truncated PGM data (" + std::to_string (b.size () - pos) + " of " +
                               std::to_string (need) + " bytes)");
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
  return parseNYUDepthPGM (readFileToString (path), path);
}

RGBDFrame
loadNYUFrame (const std::string& depth_path, const std::string& color_path, const CameraModel& camera)
{
  DepthImage d = loadNYUDepthPGM (depth_path);
  ColorImage c = loadColorImage (color_path);
  checkSameSize (d, c, depth_path, color_path);
  CameraModel cam = camera;
  if (!cam.isValid ()) {
    cam = nyuDepthCamera ();
    if (cam.width != d.width || cam.height != d.height)
      throw IOError (depth_path, "depth is " + std::to_string (d.width) + "x" + std::to_string (d.height) +
                                     "; NYU's default intrinsics are for 640x480 (pass a CameraModel)");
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
  if (!cam.isValid ())
    cam = tumDefaultCamera ();
  return makeFrame (std::move (d), std::move (c), cam, std::filesystem::path (depth_path).stem ().string ());
}

pcl::PointCloud<pcl::PointXYZRGB>::Ptr
loadPCD (const std::string& path)
{
  std::error_code ec;
  if (!std::filesystem::exists (path, ec))
    throw IOError (path, "file not found");
  if (!std::filesystem::is_regular_file (path, ec))
    throw IOError (path, "not a regular file");
  if (std::filesystem::file_size (path, ec) == 0)
    throw IOError (path, "empty file");
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  int res = -1;
  try {
    res = reader.read (path, blob);
  }
  catch (const std::exception& e) {
    throw IOError (path, std::string ("malformed PCD: ") + e.what ());
  }
  if (res < 0)
    throw IOError (path, "malformed PCD (PCL's reader failed, code " + std::to_string (res) + ")");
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
  pcl::fromPCLPointCloud2 (blob, *cloud);
  if (!has_rgb)
    for (auto& p : cloud->points) {
      p.r = p.g = p.b = 255;
      p.a = 255;
    }
  return cloud;
}

} // namespace dss
} // namespace pcl
