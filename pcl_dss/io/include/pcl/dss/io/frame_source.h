/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/frame.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief What kind of input a \ref FrameSource path is. */
enum class InputKind
{
  SUNRGBD_FRAME, ///< one SUN RGB-D frame folder (intrinsics.txt + depth/)
  DEPTH_IMAGE,   ///< a 16-bit depth PNG with intrinsics from options (+ an optional colour image)
  PCD,           ///< one PCD cloud (organised or not), camera frame
  DATASET,       ///< a dataset folder: train.txt / test.txt list its frame folders (dss_synth output)
  FRAME_FOLDER   ///< a folder of frames: SUN RGB-D frame folders below it (recursively) and .pcd files in it
};

/** \brief Name of \a kind ("SUN RGB-D frame", "depth image", "PCD", "dataset", "folder of frames"). */
const char*
toString (InputKind kind);

/** \brief Encoding of a depth PNG input. */
enum class DepthEncoding
{
  MILLIMETRES, ///< value / 1000
  TUM,         ///< value / 5000 (TUM RGB-D)
  SUNRGBD      ///< SUN RGB-D's 3-bit rotation, mm
};

/** \brief Parse "mm", "tum" or "sunrgbd". \throws InvalidInput naming the value. */
DepthEncoding
parseDepthEncoding (const std::string& name);

/** \brief How a \ref FrameSource reads its frames. */
struct FrameSourceOptions
{
  // depth PNG inputs: intrinsics as numbers or as a file (3x3 K row-major, SUN RGB-D's intrinsics.txt), not both
  float fx = 0.f, fy = 0.f, cx = 0.f, cy = 0.f;
  std::string intrinsics_file;
  DepthEncoding depth_encoding = DepthEncoding::MILLIMETRES;
  std::string color_file;   ///< depth PNG: its colour image (PNG/JPEG; optional)
  float pixel_offset = 0.f; ///< depth PNG: added to 0-based pixel indices (1 = SUN RGB-D toolbox)
  // every input
  float max_depth = 8.f;                       ///< depths beyond this (m) are missing
  bool load_color = true;                      ///< SUN RGB-D frames: read image/
  bool load_boxes = true;                      ///< SUN RGB-D frames: read annotation3Dfinal/index.json when present
  bool make_cloud = true;                      ///< fill \ref InputFrame::cloud
  PointFrame cloud_frame = PointFrame::CAMERA; ///< frame of the cloud of depth inputs (PCD clouds stay as read)
  std::string split;                           ///< DATASET: "" = every frame (train then test), "train" or "test"
};

/** \brief One frame as a tool reads it. */
struct InputFrame
{
  std::string source;     ///< the file or folder it came from
  RGBDFrame frame;        ///< depth, colour, camera, boxes; PCD: name only (depth empty, camera without intrinsics)
  bool has_rtilt = false; ///< frame.camera.Rtilt is the dataset's own (SUN RGB-D extrinsics), not identity by default
  bool has_ground_truth = false;                ///< an annotation was read (frame.boxes may still be empty)
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud; ///< organised cloud (DepthImageToPointCloud; PCD: as read)

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief The tools' input loader: recognises what a path holds and reads its frames.
 *
 * A path is a SUN RGB-D frame folder, a depth PNG (with intrinsics in the options), a PCD, a dataset folder
 * (train.txt / test.txt naming frame folders inside it) or a folder of frames (SUN RGB-D frame folders below it,
 * .pcd files in it), iterated as a stream. The constructor checks the path and lists the frames; \ref load reads
 * one (const, so several threads may load different frames at once). Depth inputs become clouds through
 * DepthImageToPointCloud, the one depth-to-cloud rule of the project.
 *
 * \code
 * pcl::dss::FrameSource src (path, options);
 * for (std::size_t i = 0; i < src.size (); ++i) {
 *   const pcl::dss::InputFrame f = src.load (i);
 *   ...
 * }
 * \endcode
 */
class FrameSource
{
public:
  /** \brief Recognise \a path and list its frames.
   * \throws IOError naming the path and the problem (missing, not a frame, an empty folder, an index naming a
   * missing frame, an unknown file type); InvalidInput for contradicting options (intrinsics given twice, none
   * for a depth PNG, an unknown split). */
  explicit FrameSource (const std::string& path, const FrameSourceOptions& options = FrameSourceOptions ());

  /** \brief The path given. */
  const std::string&
  getPath () const
  {
    return path_;
  }

  /** \brief What the path is. */
  InputKind
  getKind () const
  {
    return kind_;
  }

  /** \brief Number of frames (1 for a single frame). */
  std::size_t
  size () const
  {
    return items_.size ();
  }

  /** \brief The file or folder of frame \a i. */
  const std::string&
  getItemPath (std::size_t i) const
  {
    return items_.at (i).path;
  }

  /** \brief Read frame \a i. \throws IOError naming the file and the problem; std::out_of_range for a bad \a i. */
  InputFrame
  load (std::size_t i) const;

  /** \brief Stream: the next frame in order; false after the last. */
  bool
  next (InputFrame& frame);

  /** \brief Start the stream again. */
  void
  rewind ()
  {
    next_ = 0;
  }

private:
  struct Item
  {
    std::string path;
    InputKind kind;
  };

  InputFrame
  loadFrameFolder (const std::string& folder) const;
  InputFrame
  loadDepthImage (const std::string& path) const;
  InputFrame
  loadCloud (const std::string& path) const;
  void
  listDataset ();
  void
  listFrameFolder ();

  std::string path_;
  FrameSourceOptions options_;
  InputKind kind_ = InputKind::SUNRGBD_FRAME;
  std::vector<Item> items_;
  std::size_t next_ = 0;
};

/** \brief Read the one frame \a path holds (a frame folder, a depth PNG or a PCD).
 * \throws IOError if the path holds several frames or none, or as \ref FrameSource. */
InputFrame
loadInputFrame (const std::string& path, const FrameSourceOptions& options = FrameSourceOptions ());

/** \brief The camera of a depth PNG input from \a options: fx/fy/cx/cy or the intrinsics file, pixel offset.
 * \a source names the depth image in messages. \throws InvalidInput (none or both given), IOError (file). */
CameraModel
cameraFromOptions (const FrameSourceOptions& options, const std::string& source);

} // namespace dss
} // namespace pcl
