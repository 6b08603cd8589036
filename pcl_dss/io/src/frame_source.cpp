/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/strings.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/image.h>
#include <pcl/dss/io/rgbd_pairs.h>
#include <pcl/dss/io/sunrgbd.h>

#include "image_codec.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace pcl {
namespace dss {

namespace {

bool
isFrameFolder (const fs::path& p)
{
  std::error_code ec;
  return fs::is_regular_file (p / "intrinsics.txt", ec) && fs::is_directory (p / "depth", ec);
}

bool
isDataset (const fs::path& p)
{
  std::error_code ec;
  return fs::is_regular_file (p / "train.txt", ec) || fs::is_regular_file (p / "test.txt", ec);
}

bool
hasExtrinsics (const fs::path& folder)
{
  std::error_code ec;
  const fs::path e = folder / "extrinsics";
  if (!fs::is_directory (e, ec))
    return false;
  for (const auto& entry : fs::directory_iterator (e, ec))
    if (entry.is_regular_file () && entry.path ().extension () == ".txt")
      return true;
  return false;
}

std::string
extensionOf (const fs::path& p)
{
  return toLowerAscii (p.extension ().string ());
}

/** Non-empty lines of an index file, trailing blanks and CR removed. */
std::vector<std::string>
indexLines (const std::string& path)
{
  std::vector<std::string> lines;
  std::istringstream in (readFileToString (path, detail::kMaxJSONBytes));
  std::string line;
  while (std::getline (in, line)) {
    while (!line.empty () && (line.back () == '\r' || line.back () == ' ' || line.back () == '\t'))
      line.pop_back ();
    if (!line.empty ())
      lines.push_back (line);
  }
  return lines;
}

} // namespace

const char*
toString (InputKind kind)
{
  switch (kind) {
  case InputKind::SUNRGBD_FRAME:
    return "SUN RGB-D frame";
  case InputKind::DEPTH_IMAGE:
    return "depth image";
  case InputKind::PCD:
    return "PCD";
  case InputKind::DATASET:
    return "dataset";
  case InputKind::FRAME_FOLDER:
    return "folder of frames";
  }
  return "unknown";
}

DepthEncoding
parseDepthEncoding (const std::string& name)
{
  if (name == "mm")
    return DepthEncoding::MILLIMETRES;
  if (name == "tum")
    return DepthEncoding::TUM;
  if (name == "sunrgbd")
    return DepthEncoding::SUNRGBD;
  throw InvalidInput ("[parseDepthEncoding] depth encoding '" + name + "': expected mm, tum or sunrgbd");
}

CameraModel
cameraFromOptions (const FrameSourceOptions& o, const std::string& source)
{
  CameraModel cam;
  const bool numbers = o.fx > 0.f || o.fy > 0.f;
  if (!o.intrinsics_file.empty ()) {
    if (numbers)
      throw InvalidInput ("[FrameSource] " + source + ": give the intrinsics as a file or as fx/fy/cx/cy, not both");
    const Eigen::Matrix3f K
        = parseSUNRGBDIntrinsics (readFileToString (o.intrinsics_file, detail::kMaxSmallTextBytes), o.intrinsics_file);
    cam.fx = K (0, 0), cam.fy = K (1, 1), cam.cx = K (0, 2), cam.cy = K (1, 2);
  } else {
    if (!(o.fx > 0.f) || !(o.fy > 0.f))
      throw InvalidInput ("[FrameSource] " + source
                          + ": a depth PNG needs intrinsics (a file, or fx and fy > 0 with cx, cy)");
    cam.fx = o.fx, cam.fy = o.fy, cam.cx = o.cx, cam.cy = o.cy;
  }
  cam.pixel_offset = o.pixel_offset;
  return cam;
}

FrameSource::FrameSource (const std::string& path, const FrameSourceOptions& options) : path_ (path), options_ (options)
{
  if (options_.split != "" && options_.split != "train" && options_.split != "test")
    throw InvalidInput ("[FrameSource] split '" + options_.split + "': expected train, test or nothing (all)");
  const fs::path p (path);
  std::error_code ec;
  if (path.empty ())
    throw IOError ("(empty path)", "no input given");
  if (!fs::exists (p, ec))
    throw IOError (path, "no such file or folder");
  if (fs::is_directory (p, ec)) {
    if (isFrameFolder (p)) {
      kind_ = InputKind::SUNRGBD_FRAME;
      items_.push_back ({path, kind_});
    } else if (isDataset (p))
      listDataset ();
    else
      listFrameFolder ();
    return;
  }
  if (!fs::is_regular_file (p, ec))
    throw IOError (path, "not a regular file or folder");
  const std::string ext = extensionOf (p);
  if (ext == ".pcd")
    kind_ = InputKind::PCD;
  else if (ext == ".png") {
    kind_ = InputKind::DEPTH_IMAGE;
    cameraFromOptions (options_, path); // intrinsics problems are reported before anything is read
  } else
    throw IOError (path, "not a SUN RGB-D frame folder, a dataset, a folder of frames, a depth .png or a .pcd");
  items_.push_back ({path, kind_});
}

void
FrameSource::listDataset ()
{
  kind_ = InputKind::DATASET;
  const fs::path root (path_);
  std::vector<std::string> splits;
  if (options_.split.empty ())
    splits = {"train", "test"};
  else
    splits = {options_.split};
  std::set<std::string> seen;
  for (const std::string& s : splits) {
    const fs::path index = root / (s + ".txt");
    std::error_code ec;
    if (!fs::exists (index, ec)) {
      if (!options_.split.empty ())
        throw IOError (index.string (), "no such file (the dataset has no " + s + " split)");
      continue;
    }
    for (const std::string& name : indexLines (index.string ())) {
      const fs::path rel (name);
      bool inside = !rel.is_absolute () && !rel.has_root_name ();
      for (const fs::path& part : rel)
        inside = inside && part != "..";
      if (!inside) // an index names frames of its own dataset only
        throw IOError (index.string (), "names '" + name.substr (0, 200) + "', which is not a folder inside " + path_);
      fs::path key = rel.lexically_normal (); // "a/", "./a" and "a" are one frame
      if (!key.has_filename ())
        key = key.parent_path ();
      const fs::path f = root / key;
      if (!isFrameFolder (f))
        throw IOError (index.string (), "names '" + name.substr (0, 200)
                                            + "', which is no frame folder (intrinsics.txt + depth/) in " + path_);
      if (seen.insert (key.string ()).second)
        items_.push_back ({f.string (), InputKind::SUNRGBD_FRAME});
    }
  }
  if (items_.empty ())
    throw IOError (path_, "the dataset's index lists no frames");
}

void
FrameSource::listFrameFolder ()
{
  kind_ = InputKind::FRAME_FOLDER;
  std::vector<std::string> pcds;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator (path_, ec))
    if (entry.is_regular_file () && extensionOf (entry.path ()) == ".pcd")
      pcds.push_back (entry.path ().string ());
  if (ec)
    throw IOError (path_, "cannot list the folder: " + ec.message ());
  std::sort (pcds.begin (), pcds.end ());
  for (const std::string& f : listSUNRGBDFrames (path_))
    items_.push_back ({f, InputKind::SUNRGBD_FRAME});
  for (const std::string& f : pcds)
    items_.push_back ({f, InputKind::PCD});
  if (items_.empty ())
    throw IOError (path_, "no frames in this folder (no SUN RGB-D frame folders below it, no .pcd files in it)");
}

InputFrame
FrameSource::load (std::size_t i) const
{
  const Item& item = items_.at (i);
  switch (item.kind) {
  case InputKind::DEPTH_IMAGE:
    return loadDepthImage (item.path);
  case InputKind::PCD:
    return loadCloud (item.path);
  default:
    return loadFrameFolder (item.path);
  }
}

bool
FrameSource::next (InputFrame& frame)
{
  if (next_ >= items_.size ())
    return false;
  frame = load (next_++);
  return true;
}

namespace {

/** The organised cloud of \a f in \a point_frame, up to \a max_depth. */
pcl::PointCloud<pcl::PointXYZRGB>::Ptr
cloudOf (const RGBDFrame& f, PointFrame point_frame, float max_depth)
{
  DepthImageToPointCloud<pcl::PointXYZRGB> d2c;
  d2c.setInputFrame (f);
  d2c.setOutputFrame (point_frame);
  d2c.setMaxDepth (max_depth);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  d2c.compute (*cloud);
  return cloud;
}

} // namespace

InputFrame
FrameSource::loadFrameFolder (const std::string& folder) const
{
  InputFrame in;
  in.source = folder;
  SUNRGBDReadOptions ro;
  ro.max_depth = options_.max_depth;
  ro.load_color = options_.load_color;
  ro.load_boxes = options_.load_boxes;
  in.frame = loadSUNRGBDFrame (folder, ro);
  in.has_rtilt = hasExtrinsics (folder);
  std::error_code ec;
  in.has_ground_truth
      = options_.load_boxes && fs::is_regular_file (fs::path (folder) / "annotation3Dfinal" / "index.json", ec);
  if (options_.make_cloud)
    in.cloud = cloudOf (in.frame, options_.cloud_frame, options_.max_depth);
  return in;
}

InputFrame
FrameSource::loadDepthImage (const std::string& path) const
{
  InputFrame in;
  in.source = path;
  CameraModel cam = cameraFromOptions (options_, path);
  DepthImage depth;
  switch (options_.depth_encoding) {
  case DepthEncoding::SUNRGBD:
    depth = loadSUNRGBDDepthPNG (path, options_.max_depth);
    break;
  case DepthEncoding::TUM:
    depth = loadDepthPNG (path, 5000.f, options_.max_depth);
    break;
  case DepthEncoding::MILLIMETRES:
    depth = loadDepthPNG (path, 1000.f, options_.max_depth);
    break;
  }
  cam.width = depth.width;
  cam.height = depth.height;
  checkIntrinsicsForImage (cam, path
                                    + (options_.intrinsics_file.empty ()
                                           ? std::string (" (--fx/--fy/--cx/--cy)")
                                           : " (intrinsics " + options_.intrinsics_file + ")"));
  RGBDFrame& f = in.frame;
  f.name = fs::path (path).stem ().string ();
  f.camera = cam;
  f.depth = std::move (depth.data);
  if (!options_.color_file.empty () && options_.load_color) {
    ColorImage c = loadColorImage (options_.color_file);
    checkColorRegistration (c.width, c.height, cam.width, cam.height, options_.color_file, path);
    f.color_width = c.width;
    f.color_height = c.height;
    f.rgb = std::move (c.rgb);
  }
  if (options_.make_cloud)
    in.cloud = cloudOf (f, options_.cloud_frame, options_.max_depth);
  return in;
}

InputFrame
FrameSource::loadCloud (const std::string& path) const
{
  InputFrame in;
  in.source = path;
  in.frame.name = fs::path (path).stem ().string ();
  in.cloud = loadPCD (path);
  in.frame.camera.width = static_cast<int> (in.cloud->width);
  in.frame.camera.height = static_cast<int> (in.cloud->height);
  return in;
}

InputFrame
loadInputFrame (const std::string& path, const FrameSourceOptions& options)
{
  const FrameSource src (path, options);
  if (src.size () != 1)
    throw IOError (path, std::string ("holds ") + std::to_string (src.size ()) + " frames (a "
                             + toString (src.getKind ()) + "); give one frame");
  return src.load (0);
}

} // namespace dss
} // namespace pcl
