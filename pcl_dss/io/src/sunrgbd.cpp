/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/strings.h>
#include <pcl/dss/io/image.h>
#include <pcl/dss/io/sunrgbd.h>

#include "image_codec.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>

namespace fs = std::filesystem;
using nlohmann::json;

namespace pcl {
namespace dss {

namespace {

/** Whitespace- or comma-separated numbers; throws IOError on a token that is not a finite number. */
std::vector<double>
parseNumbers (const std::string& text, const std::string& source)
{
  std::vector<double> values;
  std::size_t i = 0, token = 0;
  const std::size_t n = text.size ();
  while (i < n) {
    while (i < n && (std::isspace (static_cast<unsigned char> (text[i])) || text[i] == ','))
      ++i;
    if (i >= n)
      break;
    std::size_t j = i;
    while (j < n && !std::isspace (static_cast<unsigned char> (text[j])) && text[j] != ',')
      ++j;
    ++token;
    const char* b = text.data () + i;
    const char* e = text.data () + j;
    if (*b == '+') // from_chars does not take a leading '+'
      ++b;
    double v = 0.0;
    const auto r = std::from_chars (b, e, v);
    if (r.ec != std::errc () || r.ptr != e || b == e) {
      std::string tok = text.substr (i, std::min<std::size_t> (j - i, 32));
      for (char& c : tok)
        if (!std::isprint (static_cast<unsigned char> (c)))
          c = '?';
      throw IOError (source, "non-numeric value '" + tok + "' (number " + std::to_string (token) + ")");
    }
    if (!std::isfinite (v))
      throw IOError (source, "non-finite value (number " + std::to_string (token) + ")");
    values.push_back (v);
    i = j;
    if (values.size () > 64)
      throw IOError (source, "too many numbers");
  }
  return values;
}

std::string
fmtFloat (float v)
{
  char buf[64];
  const auto r = std::to_chars (buf, buf + sizeof (buf), v);
  return std::string (buf, r.ptr);
}

std::string
trim (const std::string& s)
{
  std::size_t b = 0, e = s.size ();
  while (b < e && std::isspace (static_cast<unsigned char> (s[b])))
    ++b;
  while (e > b && std::isspace (static_cast<unsigned char> (s[e - 1])))
    --e;
  return s.substr (b, e - b);
}

/** Regular files in \a dir with one of \a exts (lower-case, with dot), sorted by name. */
std::vector<fs::path>
filesWithExt (const fs::path& dir, const std::vector<std::string>& exts)
{
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory (dir, ec))
    return out;
  for (fs::directory_iterator it (dir, ec), end; !ec && it != end; it.increment (ec)) {
    if (!it->is_regular_file (ec))
      continue;
    const std::string name = it->path ().filename ().string ();
    if (!name.empty () && name[0] == '.')
      continue;
    const std::string ext = toLowerAscii (it->path ().extension ().string ());
    if (std::find (exts.begin (), exts.end (), ext) != exts.end ())
      out.push_back (it->path ());
  }
  std::sort (out.begin (), out.end ());
  return out;
}

double
numberAt (const json& j, const std::string& source, const std::string& what)
{
  if (!j.is_number ())
    throw IOError (source, what + " is not a number");
  const double v = j.get<double> ();
  if (!std::isfinite (v))
    throw IOError (source, what + " is not finite");
  return v;
}

} // namespace

Eigen::Matrix3f
parseSUNRGBDIntrinsics (const std::string& text, const std::string& source)
{
  const std::vector<double> v = parseNumbers (text, source);
  if (v.empty ())
    throw IOError (source, "empty intrinsics (expected 9 numbers, K row-major)");
  if (v.size () != 9)
    throw IOError (source, "expected 9 numbers (K row-major), found " + std::to_string (v.size ()));
  Eigen::Matrix3f K;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      K (r, c) = static_cast<float> (v[r * 3 + c]);
  if (!K.allFinite ())
    throw IOError (source, "value out of float range");
  if (!(K (0, 0) > 0.f) || !(K (1, 1) > 0.f))
    throw IOError (source, "focal lengths must be positive (fx = " + fmtFloat (K (0, 0))
                               + ", fy = " + fmtFloat (K (1, 1)) + ")");
  if (K (1, 0) != 0.f || K (2, 0) != 0.f || K (2, 1) != 0.f || std::abs (K (2, 2) - 1.f) > 1e-6f)
    throw IOError (source, "not an intrinsics matrix [fx 0 cx; 0 fy cy; 0 0 1]");
  if (K (0, 1) != 0.f)
    throw IOError (source,
                   "skew K(0,1) = " + fmtFloat (K (0, 1)) + " is not supported (expected [fx 0 cx; 0 fy cy; 0 0 1])");
  return K;
}

namespace {

/** What is wrong with the intrinsics of \a c for its image size (see checkIntrinsicsForImage), "" if nothing. */
std::string
intrinsicsProblem (const CameraModel& c)
{
  const double w = c.width, h = c.height, side = std::max (w, h);
  const std::string image = " for a " + std::to_string (c.width) + "x" + std::to_string (c.height) + " image";
  if (!(c.width > 0 && c.height > 0))
    return "no image size";
  if (!std::isfinite (c.fx) || !std::isfinite (c.fy) || !std::isfinite (c.cx) || !std::isfinite (c.cy))
    return "non-finite intrinsics";
  for (const float f : {c.fx, c.fy})
    if (!(f >= 0.1 * side && f <= 10.0 * side))
      return "focal length " + fmtFloat (f) + " outside [0.1, 10] x " + std::to_string (static_cast<int> (side))
             + " pixels" + image;
  if (!(c.fx <= 2.f * c.fy && c.fy <= 2.f * c.fx))
    return "fx = " + fmtFloat (c.fx) + " and fy = " + fmtFloat (c.fy) + " differ by more than a factor 2";
  // the principal point in 0-based pixels (the toolbox's 1-based cx is one more)
  const double px = c.cx - c.pixel_offset, py = c.cy - c.pixel_offset;
  if (std::abs (px + 0.5 - w / 2) > w / 4 || std::abs (py + 0.5 - h / 2) > h / 4)
    return "principal point (" + fmtFloat (c.cx) + ", " + fmtFloat (c.cy) + ") outside the central half of a "
           + std::to_string (c.width) + "x" + std::to_string (c.height) + " image (intrinsics of another image size?)";
  return "";
}

} // namespace

void
checkIntrinsicsForImage (const CameraModel& c, const std::string& source)
{
  const std::string problem = intrinsicsProblem (c);
  if (!problem.empty ())
    throw InvalidInput ("[pcl::dss::checkIntrinsicsForImage] " + source + ": " + problem);
}

void
checkColorRegistration (int cw, int ch, int dw, int dh, const std::string& color_source,
                        const std::string& depth_source)
{
  if ((cw != dw || ch != dh)
      && std::abs (static_cast<double> (cw) * dh - static_cast<double> (ch) * dw)
             > static_cast<double> (std::max (dw, dh)) * std::max (1.0, double (cw) / dw))
    throw IOError (color_source, "colour is " + std::to_string (cw) + "x" + std::to_string (ch) + " but the depth "
                                     + depth_source + " is " + std::to_string (dw) + "x" + std::to_string (dh)
                                     + " (different aspect ratio: colour and depth cannot be registered)");
}

Eigen::Matrix3f
parseSUNRGBDExtrinsics (const std::string& text, const std::string& source)
{
  const std::vector<double> v = parseNumbers (text, source);
  if (v.size () != 12 && v.size () != 9)
    throw IOError (source, "expected 12 numbers (3x4 extrinsics, row-major), found " + std::to_string (v.size ()));
  const std::size_t cols = v.size () / 3;
  Eigen::Matrix3f E;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      E (r, c) = static_cast<float> (v[r * cols + c]);
  if (!E.allFinite ())
    throw IOError (source, "value out of float range");
  const float err = (E * E.transpose () - Eigen::Matrix3f::Identity ()).cwiseAbs ().maxCoeff ();
  if (!(err <= 1e-2f) || !(E.determinant () > 0.f))
    throw IOError (source, "the 3x3 block is not a rotation (|E E^T - I| = " + fmtFloat (err) + ")");
  return E;
}

OrientedBox3D
boxFromSUNRGBDPolygon (const float X[4], const float Z[4], float ymin, float ymax)
{
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite (X[i]) || !std::isfinite (Z[i]))
      throw InvalidInput ("[pcl::dss::boxFromSUNRGBDPolygon] non-finite polygon corner");
  if (!std::isfinite (ymin) || !std::isfinite (ymax))
    throw InvalidInput ("[pcl::dss::boxFromSUNRGBDPolygon] non-finite Ymin/Ymax");
  // readframeSUNRGBD.m: x = X, y = Z; vector1 = p2 - p1, vector2 = p3 - p2 (the handedness "fix" there is a
  // no-op: vector * up(3) / up(3)); coeffs = |[|v1|, |v2|, zmax - zmin]| / 2 with zmax = -Ymax, zmin = -Ymin;
  // centroid = middle of the diagonal p1-p3, z = (zmin + zmax) / 2.
  Eigen::Vector2d v1 (double (X[1]) - X[0], double (Z[1]) - Z[0]);
  Eigen::Vector2d v2 (double (X[2]) - X[1], double (Z[2]) - Z[1]);
  const double c1 = v1.norm (), c2 = v2.norm ();
  if (!(c1 > 1e-9) || !(c2 > 1e-9))
    throw InvalidInput ("[pcl::dss::boxFromSUNRGBDPolygon] degenerate polygon (zero-length edge)");
  v1 /= c1;
  v2 /= c2;
  if (std::abs (v1.dot (v2)) > 1e-3) { // not a rectangle: keep the first edge, make the second perpendicular
    v2 -= v1.dot (v2) * v1;
    const double n2 = v2.norm ();
    if (!(n2 > 1e-6))
      throw InvalidInput ("[pcl::dss::boxFromSUNRGBDPolygon] degenerate polygon (collinear edges)");
    v2 /= n2;
  }
  const double zmax = -double (ymax), zmin = -double (ymin);
  OrientedBox3D b;
  b.basis << float (v1.x ()), float (v1.y ()), 0.f, float (v2.x ()), float (v2.y ()), 0.f, 0.f, 0.f, 1.f;
  b.half_size = Eigen::Vector3f (float (c1 / 2), float (c2 / 2), float (std::abs (zmax - zmin) / 2));
  b.centroid = Eigen::Vector3f (float (0.5 * (double (X[0]) + X[2])), float (0.5 * (double (Z[0]) + Z[2])),
                                float (0.5 * (zmin + zmax)));
  return b;
}

void
sunrgbdPolygonFromBox (const OrientedBox3D& box, double X[4], double Z[4], double& ymin, double& ymax)
{
  const Eigen::Vector3d c = box.centroid.cast<double> ();
  const Eigen::Vector3d a = box.basis.row (0).transpose ().cast<double> () * double (box.half_size.x ());
  const Eigen::Vector3d b = box.basis.row (1).transpose ().cast<double> () * double (box.half_size.y ());
  const Eigen::Vector3d p[4] = {c - a - b, c + a - b, c + a + b, c - a + b};
  for (int i = 0; i < 4; ++i) {
    X[i] = p[i].x ();
    Z[i] = p[i].y ();
  }
  // upright z = -Y: z range [c.z - h, c.z + h] -> Y range [-(c.z + h), -(c.z - h)]
  ymin = -(c.z () + double (box.half_size.z ()));
  ymax = -(c.z () - double (box.half_size.z ()));
}

OrientedBox3DVector
parseSUNRGBDAnnotation (const std::string& text, const std::string& source)
{
  if (trim (text).empty ())
    throw IOError (source, "empty annotation file");
  json doc;
  try {
    doc = json::parse (text);
  } catch (const json::exception& e) {
    throw IOError (source, "malformed JSON: " + detail::oneLine (e.what ()));
  }
  if (!doc.is_object ())
    throw IOError (source, "annotation is not a JSON object");
  const auto it = doc.find ("objects");
  if (it == doc.end () || !it->is_array ())
    throw IOError (source, "no \"objects\" array");
  if (it->size () > detail::kMaxAnnotationObjects)
    throw IOError (source, std::to_string (it->size ()) + " objects: more than the limit of "
                               + std::to_string (detail::kMaxAnnotationObjects) + " in one frame");
  OrientedBox3DVector boxes;
  std::size_t idx = 0;
  for (const json& obj : *it) {
    const std::string where = "object " + std::to_string (idx++);
    if (obj.is_null ())
      continue;
    if (!obj.is_object ())
      throw IOError (source, where + " is not an object or null");
    const auto pit = obj.find ("polygon");
    if (pit == obj.end () || pit->is_null () || (pit->is_array () && pit->empty ()))
      continue; // the toolbox skips objects without a polygon
    if (!pit->is_array () || !(*pit)[0].is_object ())
      throw IOError (source, where + ": \"polygon\" is not an array of objects");
    std::string name;
    const auto nit = obj.find ("name");
    if (nit != obj.end () && !nit->is_null ()) {
      if (!nit->is_string ())
        throw IOError (source, where + ": \"name\" is not a string");
      name = nit->get<std::string> ();
    }
    // "class:detail" -> class (trailing '_' or ' ' before the colon dropped), as the toolbox
    const std::size_t colon = name.find (':');
    if (colon != std::string::npos) {
      std::size_t end = colon;
      if (end > 0 && (name[end - 1] == '_' || name[end - 1] == ' '))
        --end;
      name = name.substr (0, end);
    }
    const std::string lname = toLowerAscii (trim (name));
    if (lname == "wall" || lname == "floor" || lname == "ceiling")
      continue;
    const json& poly = (*pit)[0];
    const auto xit = poly.find ("X"), zit = poly.find ("Z"), y0 = poly.find ("Ymin"), y1 = poly.find ("Ymax");
    if (xit == poly.end () || zit == poly.end () || !xit->is_array () || !zit->is_array ())
      throw IOError (source, where + " (" + name + "): polygon needs arrays \"X\" and \"Z\"");
    if (xit->size () < 4 || zit->size () < 4 || xit->size () != zit->size ())
      throw IOError (source, where + " (" + name + "): polygon needs 4 corners in \"X\" and \"Z\" (found "
                                 + std::to_string (xit->size ()) + " and " + std::to_string (zit->size ()) + ")");
    if (y0 == poly.end () || y1 == poly.end ())
      throw IOError (source, where + " (" + name + "): polygon needs \"Ymin\" and \"Ymax\"");
    float X[4], Z[4];
    for (int i = 0; i < 4; ++i) {
      X[i] = static_cast<float> (numberAt ((*xit)[i], source, where + " X[" + std::to_string (i) + "]"));
      Z[i] = static_cast<float> (numberAt ((*zit)[i], source, where + " Z[" + std::to_string (i) + "]"));
    }
    const float ymin = static_cast<float> (numberAt (*y0, source, where + " Ymin"));
    const float ymax = static_cast<float> (numberAt (*y1, source, where + " Ymax"));
    OrientedBox3D box;
    try {
      box = boxFromSUNRGBDPolygon (X, Z, ymin, ymax);
    } catch (const InvalidInput& e) {
      throw IOError (source, where + " (" + name + "): " + e.what ());
    }
    if (!box.isValid ())
      throw IOError (source, where + " (" + name + "): values out of range");
    box.name = name;
    box.label = classLabel (name);
    boxes.push_back (box);
  }
  return boxes;
}

std::string
formatSUNRGBDAnnotation (const OrientedBox3DVector& boxes, const std::string& frame_name)
{
  json objects = json::array ();
  for (const OrientedBox3D& b : boxes) {
    if (!b.isValid ())
      throw InvalidInput ("[pcl::dss::formatSUNRGBDAnnotation] frame " + frame_name
                          + ": invalid box (non-finite values, negative size or non-orthonormal basis)");
    double X[4], Z[4], ymin, ymax;
    sunrgbdPolygonFromBox (b, X, Z, ymin, ymax);
    std::string name = b.name;
    if (b.label > 0 && classLabel (name) != b.label)
      name = className (b.label);
    if (name.empty ())
      name = "object";
    json poly = {{"X", {X[0], X[1], X[2], X[3]}},
                 {"Z", {Z[0], Z[1], Z[2], Z[3]}},
                 {"Ymin", ymin},
                 {"Ymax", ymax},
                 {"rectangle", true}};
    objects.push_back ({{"name", name}, {"polygon", json::array ({poly})}});
  }
  json doc = {{"name", frame_name},
              {"frames", json::array ({json::object ()})},
              {"objects", objects},
              {"extrinsics", "00000000000000.txt"},
              {"generator", "pcl_dss"}};
  return doc.dump (1) + "\n";
}

RGBDFrame
loadSUNRGBDFrame (const std::string& folder_in, const SUNRGBDReadOptions& options)
{
  fs::path folder (folder_in);
  if (!folder.has_filename ())
    folder = folder.parent_path ();
  std::error_code ec;
  if (!fs::exists (folder, ec))
    throw IOError (folder.string (), "frame folder not found");
  if (!fs::is_directory (folder, ec))
    throw IOError (folder.string (), "not a folder");

  RGBDFrame frame;
  frame.name = folder.filename ().string ();

  // depth
  const std::vector<fs::path> depths = filesWithExt (folder / "depth", {".png"});
  if (depths.empty ())
    throw IOError ((folder / "depth").string (), "no depth PNG (missing depth/*.png)");
  const float read_max = options.clamp_far_depth ? std::numeric_limits<float>::infinity () : options.max_depth;
  DepthImage depth = loadSUNRGBDDepthPNG (depths.front ().string (), read_max);
  if (options.clamp_far_depth)
    for (float& d : depth.data)
      d = std::min (d, options.max_depth);

  // intrinsics
  const fs::path kpath = folder / "intrinsics.txt";
  const Eigen::Matrix3f K
      = parseSUNRGBDIntrinsics (readFileToString (kpath.string (), detail::kMaxSmallTextBytes), kpath.string ());
  frame.camera = CameraModel::fromK (K, depth.width, depth.height, 1.f);
  const std::string k_problem = intrinsicsProblem (frame.camera);
  if (!k_problem.empty ()) // a frame file's problem: IOError, as every other problem of the folder
    throw IOError (kpath.string (), k_problem);

  // extrinsics: the last file by name (the toolbox takes filename(end))
  const fs::path edir = folder / "extrinsics";
  if (fs::exists (edir, ec)) {
    const std::vector<fs::path> ext = filesWithExt (edir, {".txt"});
    if (ext.empty ())
      throw IOError (edir.string (), "no extrinsics file (extrinsics/*.txt)");
    const Eigen::Matrix3f E = parseSUNRGBDExtrinsics (
        readFileToString (ext.back ().string (), detail::kMaxSmallTextBytes), ext.back ().string ());
    frame.camera.Rtilt = CameraModel::rtiltFromExtrinsics (E);
  }
  frame.depth = std::move (depth.data);

  // colour (optional); another size than the depth is kept and registered later by scaling pixel coordinates
  if (options.load_color) {
    const std::vector<fs::path> imgs = filesWithExt (folder / "image", {".jpg", ".jpeg", ".png"});
    if (!imgs.empty ()) {
      ColorImage c = loadColorImage (imgs.front ().string ());
      // another resolution is registered by scaling pixel coordinates; that needs the same field of view, i.e. the
      // same aspect ratio (within a pixel of rounding)
      checkColorRegistration (c.width, c.height, frame.camera.width, frame.camera.height, imgs.front ().string (),
                              depths.front ().string ());
      frame.color_width = c.width;
      frame.color_height = c.height;
      frame.rgb = std::move (c.rgb);
    }
  }

  // scene type (optional)
  const fs::path spath = folder / "scene.txt";
  if (fs::exists (spath, ec))
    frame.scene_type = trim (readFileToString (spath.string (), detail::kMaxSmallTextBytes));

  // boxes
  const fs::path apath = folder / "annotation3Dfinal" / "index.json";
  if (options.load_boxes || options.require_boxes) {
    if (fs::exists (apath, ec))
      frame.boxes
          = parseSUNRGBDAnnotation (readFileToString (apath.string (), detail::kMaxAnnotationBytes), apath.string ());
    else if (options.require_boxes)
      throw IOError (apath.string (), "annotation file not found");
  }
  return frame;
}

void
saveSUNRGBDFrame (const RGBDFrame& frame, const std::string& folder_in, const SUNRGBDWriteOptions& options)
{
  const std::string where = "[pcl::dss::saveSUNRGBDFrame] " + folder_in + ": ";
  const CameraModel& cam = frame.camera;
  if (!cam.isValid ())
    throw InvalidInput (where + "invalid camera model (focal lengths, size or Rtilt)");
  if (frame.depth.size () != static_cast<std::size_t> (cam.width) * cam.height)
    throw InvalidInput (where + "depth has " + std::to_string (frame.depth.size ()) + " values, camera is "
                        + std::to_string (cam.width) + "x" + std::to_string (cam.height));
  if (!frame.rgb.empty ()
      && (frame.color_width <= 0 || frame.color_height <= 0
          || frame.rgb.size () != static_cast<std::size_t> (frame.color_width) * frame.color_height * 3))
    throw InvalidInput (where + "rgb has " + std::to_string (frame.rgb.size ()) + " bytes, colour size is "
                        + std::to_string (frame.color_width) + "x" + std::to_string (frame.color_height));
  const Eigen::Matrix3f& R = cam.Rtilt;
  if ((R * R.transpose () - Eigen::Matrix3f::Identity ()).cwiseAbs ().maxCoeff () > 1e-3f)
    throw InvalidInput (where + "Rtilt is not a rotation");
  fs::path target (folder_in);
  if (!target.has_filename ())
    target = target.parent_path ();
  std::string name = frame.name.empty () ? target.filename ().string () : frame.name;
  for (char& c : name) // a file name, whatever the frame is called
    if (c == '/' || c == '\\' || static_cast<unsigned char> (c) < 32)
      c = '_';
  if (name.empty () || name == "." || name == "..")
    name = "frame";
  // validate boxes before writing anything
  const std::string annotation = formatSUNRGBDAnnotation (frame.boxes, frame.name);

  atomicWriteFolder (target.string (), [&] (const std::string& tmp_s) {
    const fs::path tmp (tmp_s);
    for (const char* sub : {"depth", "image", "extrinsics", "annotation3Dfinal"})
      createFolder ((tmp / sub).string ());
    DepthImage d;
    d.width = cam.width;
    d.height = cam.height;
    d.data = frame.depth;
    saveSUNRGBDDepthPNG (d, (tmp / "depth" / (name + ".png")).string ());
    if (!frame.rgb.empty ()) {
      const cv::Mat rgb (frame.color_height, frame.color_width, CV_8UC3, const_cast<std::uint8_t*> (frame.rgb.data ()));
      cv::Mat bgr;
      cv::cvtColor (rgb, bgr, cv::COLOR_RGB2BGR);
      const fs::path ipath = tmp / "image" / (name + (options.color_png ? ".png" : ".jpg"));
      if (options.color_png)
        detail::encodeImageFile (ipath.string (), bgr);
      else {
        std::vector<uchar> buf;
        if (!cv::imencode (".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, std::clamp (options.jpeg_quality, 1, 100)}))
          throw IOError (ipath.string (), "JPEG encoding failed");
        atomicWriteString (ipath.string (), std::string (buf.begin (), buf.end ()));
      }
    }
    const Eigen::Matrix3f K = cam.K ();
    std::string ktxt;
    for (int r = 0; r < 3; ++r)
      ktxt += fmtFloat (K (r, 0)) + " " + fmtFloat (K (r, 1)) + " " + fmtFloat (K (r, 2)) + "\n";
    atomicWriteString ((tmp / "intrinsics.txt").string (), ktxt);
    const Eigen::Matrix3f E = CameraModel::extrinsicsFromRtilt (cam.Rtilt);
    std::string etxt;
    for (int r = 0; r < 3; ++r)
      etxt += fmtFloat (E (r, 0)) + " " + fmtFloat (E (r, 1)) + " " + fmtFloat (E (r, 2)) + " 0\n";
    atomicWriteString ((tmp / "extrinsics" / "00000000000000.txt").string (), etxt);
    if (!frame.scene_type.empty ())
      atomicWriteString ((tmp / "scene.txt").string (), frame.scene_type);
    atomicWriteString ((tmp / "annotation3Dfinal" / "index.json").string (), annotation);
  });
}

std::vector<std::string>
listSUNRGBDFrames (const std::string& dataset_root)
{
  std::error_code ec;
  if (!fs::is_directory (dataset_root, ec))
    throw IOError (dataset_root, "dataset root is not a folder");
  std::vector<std::string> out;
  auto isFrame = [] (const fs::path& p) {
    std::error_code e;
    return fs::is_regular_file (p / "intrinsics.txt", e) && fs::is_directory (p / "depth", e);
  };
  if (isFrame (dataset_root))
    out.push_back (fs::path (dataset_root).lexically_normal ().string ());
  fs::recursive_directory_iterator it (dataset_root, fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment (ec)) {
    if (!it->is_directory (ec))
      continue;
    const std::string fname = it->path ().filename ().string ();
    if (!fname.empty () && fname[0] == '.') { // temporary folders of atomic writers, hidden folders
      it.disable_recursion_pending ();
      continue;
    }
    if (isFrame (it->path ())) {
      out.push_back (it->path ().lexically_normal ().string ());
      it.disable_recursion_pending ();
    }
  }
  if (ec)
    throw IOError (dataset_root, "cannot list folder: " + ec.message ());
  std::sort (out.begin (), out.end ());
  return out;
}

} // namespace dss
} // namespace pcl
