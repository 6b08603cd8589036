/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/writers.h>

#include "image_codec.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

using nlohmann::json;

namespace pcl {
namespace dss {

namespace {

/** A float as the JSON number with its shortest exact decimal form (0.3f -> 0.3, read back as the same float). */
json
jfloat (float v)
{
  char buf[64];
  const auto r = std::to_chars (buf, buf + sizeof (buf), v);
  double d = 0.0;
  std::from_chars (buf, r.ptr, d);
  return json (d);
}

float
getFloat (const json& j, const std::string& source, const std::string& what)
{
  if (!j.is_number ())
    throw IOError (source, what + " is not a number");
  const double d = j.get<double> ();
  const float f = static_cast<float> (d);
  if (!std::isfinite (f))
    throw IOError (source, what + " is not finite (or out of float range)");
  return f;
}

Eigen::Vector3f
getVec3 (const json& obj, const char* key, const std::string& source, const std::string& where, bool& present)
{
  const auto it = obj.find (key);
  present = it != obj.end ();
  if (!present)
    return Eigen::Vector3f::Zero ();
  if (!it->is_array () || it->size () != 3)
    throw IOError (source, where + ": \"" + key + "\" must be an array of 3 numbers");
  Eigen::Vector3f v;
  for (int i = 0; i < 3; ++i)
    v[i] = getFloat ((*it)[i], source, where + " " + key + "[" + std::to_string (i) + "]");
  return v;
}

cv::Scalar
bgr (int label)
{
  const auto c = classColor (label);
  return cv::Scalar (c[2], c[1], c[0]);
}

} // namespace

// ------------------------------------------------------------------------------------------------------------------
// JSON

std::string
formatDetectionsJSON (const std::string& frame_name, const OrientedBox3DVector& boxes, const std::string& kind)
{
  if (kind != "detections" && kind != "proposals" && kind != "ground_truth")
    throw InvalidInput ("[pcl::dss::formatDetectionsJSON] kind must be detections, proposals or ground_truth, not '"
                        + kind + "'");
  json arr = json::array ();
  std::size_t i = 0;
  for (const OrientedBox3D& b : boxes) {
    if (!b.isValid ())
      throw InvalidInput ("[pcl::dss::formatDetectionsJSON] frame " + frame_name + ": box " + std::to_string (i)
                          + " is invalid (non-finite value, negative size or non-orthonormal basis)");
    json basis = json::array ();
    for (int r = 0; r < 3; ++r)
      basis.push_back ({jfloat (b.basis (r, 0)), jfloat (b.basis (r, 1)), jfloat (b.basis (r, 2))});
    json jb = {{"centroid", {jfloat (b.centroid.x ()), jfloat (b.centroid.y ()), jfloat (b.centroid.z ())}},
               {"basis", basis},
               {"half_size", {jfloat (b.half_size.x ()), jfloat (b.half_size.y ()), jfloat (b.half_size.z ())}},
               {"yaw", jfloat (b.yaw ())},
               {"label", b.label},
               {"class", className (b.label)},
               {"score", jfloat (b.score)}};
    if (!b.name.empty () && b.name != className (b.label))
      jb["name"] = b.name;
    arr.push_back (std::move (jb));
    ++i;
  }
  json doc = {{"format", "pcl_dss.detections"}, {"version", 1}, {"frame", frame_name}, {"kind", kind},
              {"coordinate_frame", "upright"},  {"boxes", arr}};
  return doc.dump (1) + "\n";
}

void
writeDetectionsJSON (const std::string& path, const std::string& frame_name, const OrientedBox3DVector& boxes,
                     const std::string& kind)
{
  atomicWriteString (path, formatDetectionsJSON (frame_name, boxes, kind));
}

DetectionsFile
parseDetectionsJSON (const std::string& text, const std::string& source)
{
  if (text.find_first_not_of (" \t\r\n") == std::string::npos)
    throw IOError (source, "empty file");
  json doc;
  try {
    doc = json::parse (text);
  } catch (const json::exception& e) {
    throw IOError (source, "malformed JSON: " + detail::oneLine (e.what ()));
  }
  if (!doc.is_object ())
    throw IOError (source, "detections file is not a JSON object");
  const auto fmt = doc.find ("format");
  if (fmt != doc.end () && (!fmt->is_string () || fmt->get<std::string> () != "pcl_dss.detections"))
    throw IOError (source, "\"format\" is not \"pcl_dss.detections\"");
  const auto ver = doc.find ("version");
  if (ver != doc.end () && (!ver->is_number_integer () || ver->get<long long> () != 1))
    throw IOError (source, "unsupported \"version\" (this reader knows version 1)");
  const auto cf = doc.find ("coordinate_frame");
  if (cf != doc.end () && (!cf->is_string () || cf->get<std::string> () != "upright"))
    throw IOError (source, "\"coordinate_frame\" must be \"upright\"");
  DetectionsFile out;
  const auto fr = doc.find ("frame");
  if (fr != doc.end ()) {
    if (!fr->is_string ())
      throw IOError (source, "\"frame\" is not a string");
    out.frame = fr->get<std::string> ();
  }
  const auto kd = doc.find ("kind");
  if (kd != doc.end ()) {
    if (!kd->is_string ())
      throw IOError (source, "\"kind\" is not a string");
    out.kind = kd->get<std::string> ();
    if (out.kind != "detections" && out.kind != "proposals" && out.kind != "ground_truth")
      throw IOError (source, "\"kind\" must be detections, proposals or ground_truth");
  }
  const auto bx = doc.find ("boxes");
  if (bx == doc.end () || !bx->is_array ())
    throw IOError (source, "no \"boxes\" array");
  std::size_t idx = 0;
  for (const json& jb : *bx) {
    const std::string where = "box " + std::to_string (idx++);
    if (!jb.is_object ())
      throw IOError (source, where + " is not an object");
    OrientedBox3D b;
    bool has_c = false, has_h = false;
    b.centroid = getVec3 (jb, "centroid", source, where, has_c);
    b.half_size = getVec3 (jb, "half_size", source, where, has_h);
    if (!has_c || !has_h)
      throw IOError (source, where + ": needs \"centroid\" and \"half_size\"");
    if ((b.half_size.array () < 0.f).any ())
      throw IOError (source, where + ": negative half_size");
    const auto bs = jb.find ("basis");
    const auto yw = jb.find ("yaw");
    if (bs != jb.end ()) {
      if (!bs->is_array () || bs->size () != 3)
        throw IOError (source, where + ": \"basis\" must be 3 rows of 3 numbers");
      for (int r = 0; r < 3; ++r) {
        const json& row = (*bs)[r];
        if (!row.is_array () || row.size () != 3)
          throw IOError (source, where + ": \"basis\" must be 3 rows of 3 numbers");
        for (int c = 0; c < 3; ++c)
          b.basis (r, c)
              = getFloat (row[c], source, where + " basis[" + std::to_string (r) + "][" + std::to_string (c) + "]");
      }
      if ((b.basis * b.basis.transpose () - Eigen::Matrix3f::Identity ()).cwiseAbs ().maxCoeff () > 1e-3f)
        throw IOError (source, where + ": \"basis\" is not orthonormal");
    } else if (yw != jb.end ()) {
      const float yaw = getFloat (*yw, source, where + " yaw");
      b = OrientedBox3D::fromYaw (b.centroid, yaw, b.half_size);
    } else
      throw IOError (source, where + ": needs \"basis\" or \"yaw\"");
    const auto lb = jb.find ("label");
    const auto cl = jb.find ("class");
    std::string cname;
    if (cl != jb.end ()) {
      if (!cl->is_string ())
        throw IOError (source, where + ": \"class\" is not a string");
      cname = cl->get<std::string> ();
    }
    if (lb != jb.end ()) {
      if (!lb->is_number_integer ())
        throw IOError (source, where + ": \"label\" is not an integer");
      const long long l = lb->get<long long> ();
      if (l < 0 || l > kNumClasses)
        throw IOError (source,
                       where + ": \"label\" " + std::to_string (l) + " outside 0.." + std::to_string (kNumClasses));
      b.label = static_cast<int> (l);
    } else
      b.label = classLabel (cname);
    const auto nm = jb.find ("name");
    if (nm != jb.end ()) {
      if (!nm->is_string ())
        throw IOError (source, where + ": \"name\" is not a string");
      b.name = nm->get<std::string> ();
    } else
      b.name = b.label > 0 ? className (b.label) : cname;
    const auto sc = jb.find ("score");
    if (sc != jb.end ())
      b.score = getFloat (*sc, source, where + " score");
    out.boxes.push_back (b);
  }
  return out;
}

DetectionsFile
readDetectionsJSON (const std::string& path)
{
  return parseDetectionsJSON (readFileToString (path, detail::kMaxJSONBytes), path);
}

// ------------------------------------------------------------------------------------------------------------------
// Clouds

namespace {
/** Run PCL's writer \a write (returns PCL's status) for \a path; a failure is an IOError with the system's reason
 * where one is known (errno of the failed call, what the folder shows), else PCL's own text or code. */
void
writeWithPCL (const std::string& path, const char* kind, const std::function<int ()>& write)
{
  int res = -1;
  try {
    errno = 0;
    res = write ();
  } catch (const std::exception& e) {
    const std::string why = writeProblem (path); // PCL's own text often names another errno
    std::string what = detail::oneLine (e.what ());
    what.erase (0, what.find_first_not_of (": ")); // PCL's text starts with ": "
    throw IOError (path, std::string ("cannot write ") + kind + ": " + (why.empty () ? what : why));
  }
  if (res < 0) {
    const std::string why = errno != 0 ? std::strerror (errno) : writeProblem (path);
    throw IOError (path, std::string ("cannot write ") + kind
                             + (why.empty () ? " (PCL error " + std::to_string (res) + ")" : ": " + why));
  }
}

template <typename PointT>
void
writePCDImpl (const std::string& path, const pcl::PointCloud<PointT>& cloud)
{
  if (cloud.empty ())
    throw InvalidInput ("[pcl::dss::writeCloudPCD] " + path + ": empty cloud (PCL writes no empty PCD)");
  atomicWrite (path, [&] (const std::string& tmp) {
    writeWithPCL (path, "PCD", [&] { return pcl::io::savePCDFileBinary (tmp, cloud); });
  });
}

template <typename PointT>
void
writePLYImpl (const std::string& path, const pcl::PointCloud<PointT>& cloud)
{
  pcl::PointCloud<PointT> finite;
  finite.reserve (cloud.size ());
  for (const auto& p : cloud.points)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      finite.push_back (p);
  if (finite.empty ())
    throw InvalidInput ("[pcl::dss::writeCloudPLY] " + path + ": no finite point to write");
  finite.width = static_cast<std::uint32_t> (finite.size ());
  finite.height = 1;
  finite.is_dense = true;
  atomicWrite (path, [&] (const std::string& tmp) {
    pcl::PLYWriter w;
    writeWithPCL (path, "PLY", [&] { return w.write (tmp, finite, true /*binary*/, false /*no camera element*/); });
  });
}
} // namespace

void
writeCloudPCD (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  writePCDImpl (path, cloud);
}
void
writeCloudPCD (const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud)
{
  writePCDImpl (path, cloud);
}
void
writeCloudPCD (const std::string& path, const pcl::PointCloud<pcl::PointXYZRGBA>& cloud)
{
  writePCDImpl (path, cloud);
}
void
writeCloudPLY (const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud)
{
  writePLYImpl (path, cloud);
}
void
writeCloudPLY (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  writePLYImpl (path, cloud);
}

// ------------------------------------------------------------------------------------------------------------------
// Pictures

std::array<std::uint8_t, 3>
classColor (int label)
{
  static const std::uint8_t table[kNumClasses + 1][3]
      = {{160, 160, 160}, {31, 119, 180},  {255, 127, 14},  {44, 160, 44},   {214, 39, 40},
         {148, 103, 189}, {140, 86, 75},   {227, 119, 194}, {188, 189, 34},  {23, 190, 207},
         {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {255, 152, 150}, {197, 176, 213},
         {196, 156, 148}, {247, 182, 210}, {219, 219, 141}, {158, 218, 229}, {57, 59, 121}};
  const int l = (label >= 0 && label <= kNumClasses) ? label : 0;
  return {table[l][0], table[l][1], table[l][2]};
}

namespace {
const int kBoxEdges[12][2]
    = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
}

void
writeBoxesPLY (const std::string& path, const OrientedBox3DVector& boxes)
{
  std::ostringstream s;
  s.imbue (std::locale::classic ());
  s << "ply\nformat ascii 1.0\ncomment pcl_dss boxes: 8 vertices + 12 edges per box, coloured by class\n"
    << "element vertex " << 8 * boxes.size () << "\nproperty float x\nproperty float y\nproperty float z\n"
    << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    << "element edge " << 12 * boxes.size () << "\nproperty int vertex1\nproperty int vertex2\n"
    << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  s.precision (9);
  for (std::size_t i = 0; i < boxes.size (); ++i) {
    if (!boxes[i].isValid ())
      throw InvalidInput ("[pcl::dss::writeBoxesPLY] " + path + ": box " + std::to_string (i) + " is invalid");
    const auto c = classColor (boxes[i].label);
    for (const Eigen::Vector3f& p : boxes[i].corners ())
      s << p.x () << ' ' << p.y () << ' ' << p.z () << ' ' << int (c[0]) << ' ' << int (c[1]) << ' ' << int (c[2])
        << '\n';
  }
  for (std::size_t i = 0; i < boxes.size (); ++i) {
    const auto c = classColor (boxes[i].label);
    for (const auto& e : kBoxEdges)
      s << 8 * i + e[0] << ' ' << 8 * i + e[1] << ' ' << int (c[0]) << ' ' << int (c[1]) << ' ' << int (c[2]) << '\n';
  }
  atomicWriteString (path, s.str ());
}

namespace {

void
drawBoxProjected (cv::Mat& img, const CameraModel& cam, const OrientedBox3D& box, const cv::Scalar& color,
                  int thickness, const std::string& text)
{
  const double sx = double (img.cols) / cam.width, sy = double (img.rows) / cam.height;
  const auto corners = box.corners ();
  Eigen::Vector3f pc[8];
  for (int i = 0; i < 8; ++i)
    pc[i] = cam.toCamera (corners[i]);
  const float near_z = 0.05f;
  auto toPixel = [&] (const Eigen::Vector3f& p) {
    const Eigen::Vector2f uv = cam.project (p);
    // depth-image pixel -> colour-image pixel (pixel centres scaled)
    return cv::Point2d ((uv.x () + 0.5) * sx - 0.5, (uv.y () + 0.5) * sy - 0.5);
  };
  const int shift = 4; // sub-pixel precision for cv::line
  auto fixed = [&] (const cv::Point2d& p) {
    const double lim = 1e6;
    return cv::Point (static_cast<int> (std::lround (std::clamp (p.x, -lim, lim) * (1 << shift))),
                      static_cast<int> (std::lround (std::clamp (p.y, -lim, lim) * (1 << shift))));
  };
  cv::Point2d top (1e9, 1e9);
  bool any = false;
  for (const auto& e : kBoxEdges) {
    Eigen::Vector3f a = pc[e[0]], b = pc[e[1]];
    if (a.z () < near_z && b.z () < near_z)
      continue;
    if (a.z () < near_z)
      a = a + (b - a) * ((near_z - a.z ()) / (b.z () - a.z ()));
    else if (b.z () < near_z)
      b = b + (a - b) * ((near_z - b.z ()) / (a.z () - b.z ()));
    const cv::Point2d pa = toPixel (a), pb = toPixel (b);
    cv::line (img, fixed (pa), fixed (pb), color, thickness, cv::LINE_AA, shift);
    for (const cv::Point2d& p : {pa, pb})
      if (p.y < top.y && p.x > -1e5 && p.x < 1e5) {
        top = p;
        any = true;
      }
  }
  if (any && !text.empty ()) {
    const cv::Point org (std::clamp (static_cast<int> (top.x), 0, std::max (0, img.cols - 60)),
                         std::clamp (static_cast<int> (top.y) - 4, 12, std::max (12, img.rows - 2)));
    cv::putText (img, text, org, cv::FONT_HERSHEY_SIMPLEX, 0.45, color, 1, cv::LINE_AA);
  }
}

std::string
boxText (const OrientedBox3D& b, bool with_score)
{
  std::string t = b.label > 0 ? className (b.label) : (b.name.empty () ? "object" : b.name);
  if (with_score) {
    char buf[32];
    std::snprintf (buf, sizeof (buf), " %.2f", double (b.score));
    t += buf;
  }
  return t;
}

} // namespace

cv::Mat
renderOverlay (const RGBDFrame& frame, const OrientedBox3DVector& boxes, const OrientedBox3DVector* ground_truth,
               const RenderOptions& options)
{
  const CameraModel& cam = frame.camera;
  if (!cam.isValid ())
    throw InvalidInput ("[pcl::dss::renderOverlay] frame " + frame.name + ": invalid camera model");
  cv::Mat img;
  if (!frame.rgb.empty ()) {
    if (frame.rgb.size () != static_cast<std::size_t> (frame.color_width) * frame.color_height * 3
        || frame.color_width <= 0 || frame.color_height <= 0)
      throw InvalidInput ("[pcl::dss::renderOverlay] frame " + frame.name + ": rgb size disagrees with colour size");
    const cv::Mat rgb (frame.color_height, frame.color_width, CV_8UC3, const_cast<std::uint8_t*> (frame.rgb.data ()));
    cv::cvtColor (rgb, img, cv::COLOR_RGB2BGR);
  } else {
    if (frame.depth.size () != static_cast<std::size_t> (cam.width) * cam.height)
      throw InvalidInput ("[pcl::dss::renderOverlay] frame " + frame.name + ": no colour and no depth image");
    cv::Mat grey (cam.height, cam.width, CV_8UC1);
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u) {
        const float d = frame.depth[static_cast<std::size_t> (v) * cam.width + u];
        grey.at<std::uint8_t> (v, u)
            = d > 0.f ? static_cast<std::uint8_t> (std::clamp (255.f - d * 30.f, 30.f, 255.f)) : 0;
      }
    cv::cvtColor (grey, img, cv::COLOR_GRAY2BGR);
  }
  if (ground_truth)
    for (const OrientedBox3D& b : *ground_truth)
      if (b.isValid ())
        drawBoxProjected (img, cam, b, cv::Scalar (255, 255, 255), 1, "");
  for (const OrientedBox3D& b : boxes)
    if (b.isValid () && b.score >= options.min_score)
      drawBoxProjected (img, cam, b, bgr (b.label), options.thickness,
                        options.draw_labels ? boxText (b, ground_truth != &boxes) : "");
  return img;
}

void
writeOverlayPNG (const std::string& path, const RGBDFrame& frame, const OrientedBox3DVector& boxes,
                 const OrientedBox3DVector* ground_truth, const RenderOptions& options)
{
  writePNG (path, renderOverlay (frame, boxes, ground_truth, options));
}

cv::Mat
renderBirdsEye (const pcl::PointCloud<pcl::PointXYZRGB>& points, const OrientedBox3DVector& boxes,
                const OrientedBox3DVector* ground_truth, const RenderOptions& o)
{
  const Eigen::Vector2f ext = o.xy_max - o.xy_min;
  if (!(o.pixels_per_metre > 0.f) || !(ext.x () > 0.f) || !(ext.y () > 0.f) || !ext.allFinite ())
    throw InvalidInput ("[pcl::dss::renderBirdsEye] empty window or non-positive scale");
  const double wpx = double (ext.x ()) * o.pixels_per_metre, hpx = double (ext.y ()) * o.pixels_per_metre;
  if (wpx > 16384 || hpx > 16384)
    throw InvalidInput ("[pcl::dss::renderBirdsEye] picture would be larger than 16384 pixels a side");
  const int W = std::max (1, static_cast<int> (std::lround (wpx)));
  const int H = std::max (1, static_cast<int> (std::lround (hpx)));
  cv::Mat img (H, W, CV_8UC3, cv::Scalar (0, 0, 0));
  const float ppm = o.pixels_per_metre;
  auto px = [&] (float x, float y) { return cv::Point2d ((x - o.xy_min.x ()) * ppm, (o.xy_max.y () - y) * ppm); };
  // points: grey, brighter = higher (z in [-1.5, 1.0] as the scene volume)
  for (const auto& p : points.points) {
    if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
      continue;
    const cv::Point2d q = px (p.x, p.y);
    const int u = static_cast<int> (q.x), v = static_cast<int> (q.y);
    if (q.x < 0 || q.y < 0 || u >= W || v >= H)
      continue;
    const auto g = static_cast<std::uint8_t> (std::clamp (60.f + (p.z + 1.5f) / 2.5f * 195.f, 60.f, 255.f));
    cv::Vec3b& c = img.at<cv::Vec3b> (v, u);
    c = cv::Vec3b (std::max (c[0], g), std::max (c[1], g), std::max (c[2], g));
  }
  const int shift = 4;
  auto fixed = [&] (const cv::Point2d& p) {
    const double lim = 1e6;
    return cv::Point (static_cast<int> (std::lround (std::clamp (p.x, -lim, lim) * (1 << shift))),
                      static_cast<int> (std::lround (std::clamp (p.y, -lim, lim) * (1 << shift))));
  };
  auto drawBox = [&] (const OrientedBox3D& b, const cv::Scalar& color, int thickness, const std::string& text) {
    const auto f = b.footprint ();
    for (int i = 0; i < 4; ++i)
      cv::line (img, fixed (px (f[i].x (), f[i].y ())), fixed (px (f[(i + 1) % 4].x (), f[(i + 1) % 4].y ())), color,
                thickness, cv::LINE_AA, shift);
    // heading: from the centre to the middle of the face along the first axis
    const Eigen::Vector2f c = b.centroid.head<2> ();
    const Eigen::Vector2f h = c + b.basis.row (0).head<2> ().transpose () * b.half_size.x ();
    cv::line (img, fixed (px (c.x (), c.y ())), fixed (px (h.x (), h.y ())), color, 1, cv::LINE_AA, shift);
    if (!text.empty ()) {
      const cv::Point2d t = px (c.x (), c.y ());
      if (t.x > -1e5 && t.x < 1e5 && t.y > -1e5 && t.y < 1e5)
        cv::putText (img, text, cv::Point (static_cast<int> (t.x) + 3, static_cast<int> (t.y) - 3),
                     cv::FONT_HERSHEY_SIMPLEX, 0.4, color, 1, cv::LINE_AA);
    }
  };
  if (ground_truth)
    for (const OrientedBox3D& b : *ground_truth)
      if (b.isValid ())
        drawBox (b, cv::Scalar (255, 255, 255), 1, "");
  for (const OrientedBox3D& b : boxes)
    if (b.isValid () && b.score >= o.min_score)
      drawBox (b, bgr (b.label), o.thickness, o.draw_labels ? boxText (b, true) : "");
  // the camera at the origin, looking along +y
  const cv::Point2d cam = px (0.f, 0.f);
  if (cam.x >= 0 && cam.x < W && cam.y >= 0 && cam.y < H) {
    const std::vector<cv::Point> tri = {fixed (cam), fixed (px (-0.15f, 0.25f)), fixed (px (0.15f, 0.25f))};
    cv::polylines (img, tri, true, cv::Scalar (0, 200, 255), 1, cv::LINE_AA, shift);
  }
  return img;
}

void
writeBirdsEyePNG (const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& points,
                  const OrientedBox3DVector& boxes, const OrientedBox3DVector* ground_truth,
                  const RenderOptions& options)
{
  writePNG (path, renderBirdsEye (points, boxes, ground_truth, options));
}

void
writePNG (const std::string& path, const cv::Mat& image)
{
  detail::encodeImageFile (path, image);
}

} // namespace dss
} // namespace pcl
