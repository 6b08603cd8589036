/*
 * pcl_dss: tests of <pcl/dss/io/frame_source.h>, the tools' input loader: every input kind (frames built here
 * with the project's own writers, and the real frames of ../shared/data) and bad inputs.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "../dss_test_utils.h"
#include "io_test_helpers.h"

#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/io/image.h>
#include <pcl/dss/io/rgbd_pairs.h>
#include <pcl/dss/io/sunrgbd.h>
#include <pcl/dss/io/writers.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {

/** A small frame with depth 1 + 0.01 * (u + w v) m, a colour ramp and one box. */
RGBDFrame
smallFrame (const std::string& name, int w = 8, int h = 6)
{
  RGBDFrame f;
  f.name = name;
  f.camera = CameraModel (10.f, 12.f, 4.f, 3.f, w, h, 1.f);
  f.depth.resize (static_cast<std::size_t> (w) * h);
  for (int i = 0; i < w * h; ++i)
    f.depth[i] = 1.f + 0.01f * static_cast<float> (i);
  f.depth[5] = 0.f; // one missing pixel
  f.color_width = w, f.color_height = h;
  f.rgb.resize (3 * f.depth.size ());
  for (std::size_t i = 0; i < f.rgb.size (); ++i)
    f.rgb[i] = static_cast<std::uint8_t> (i % 251);
  OrientedBox3D b;
  b.centroid = Eigen::Vector3f (0.f, 2.f, -0.5f);
  b.half_size = Eigen::Vector3f (0.3f, 0.4f, 0.5f);
  b.label = 5;
  f.boxes.push_back (b);
  return f;
}

/** Expect \a cloud to be the organised camera-frame back-projection of \a f (computed here by hand). */
void
expectBackProjection (const pcl::PointCloud<pcl::PointXYZRGB>& cloud, const RGBDFrame& f)
{
  ASSERT_EQ (static_cast<int> (cloud.width), f.camera.width);
  ASSERT_EQ (static_cast<int> (cloud.height), f.camera.height);
  const CameraModel& c = f.camera;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const float z = f.depthAt (u, v);
      const auto& p = cloud.at (u, v);
      if (!(z > 0.f)) {
        EXPECT_FALSE (std::isfinite (p.z)) << u << "," << v;
        continue;
      }
      EXPECT_NEAR (p.x, (u + c.pixel_offset - c.cx) * z / c.fx, 1e-5f) << u << "," << v;
      EXPECT_NEAR (p.y, (v + c.pixel_offset - c.cy) * z / c.fy, 1e-5f) << u << "," << v;
      EXPECT_NEAR (p.z, z, 1e-6f);
      if (f.colorRegistered ()) {
        const std::size_t i = 3 * (static_cast<std::size_t> (v) * c.width + u);
        EXPECT_EQ (p.r, f.rgb[i]);
        EXPECT_EQ (p.g, f.rgb[i + 1]);
        EXPECT_EQ (p.b, f.rgb[i + 2]);
      }
    }
}

/** A 16-bit PNG of \a f's depth in millimetres. */
void
writeMillimetrePNG (const RGBDFrame& f, const fs::path& p)
{
  cv::Mat m (f.camera.height, f.camera.width, CV_16UC1);
  for (int v = 0; v < f.camera.height; ++v)
    for (int u = 0; u < f.camera.width; ++u)
      m.at<std::uint16_t> (v, u) = static_cast<std::uint16_t> (std::lround (1000.f * f.depthAt (u, v)));
  ASSERT_TRUE (cv::imwrite (p.string (), m));
}

} // namespace

TEST (FrameSource, RealSUNRGBDFrameFolder)
{
  const fs::path p = test::dataDir () / "sunrgbd" / "b3do_img_0063";
  DSS_SKIP_WITHOUT_DATA (p);
  FrameSource src (p.string ());
  EXPECT_EQ (src.getKind (), InputKind::SUNRGBD_FRAME);
  ASSERT_EQ (src.size (), 1u);
  const InputFrame in = src.load (0);
  const RGBDFrame ref = loadSUNRGBDFrame (p.string ());
  EXPECT_EQ (in.frame.name, "b3do_img_0063");
  EXPECT_TRUE (in.has_rtilt);
  EXPECT_TRUE (in.has_ground_truth);
  EXPECT_EQ (in.frame.boxes.size (), ref.boxes.size ());
  EXPECT_TRUE (in.frame.camera.Rtilt.isApprox (ref.camera.Rtilt));
  EXPECT_EQ (in.frame.depth, ref.depth);
  ASSERT_TRUE (in.cloud);
  // the one depth-to-cloud rule: the same points as frameToCloud in the camera frame
  const auto expect = frameToCloud (ref, PointFrame::CAMERA);
  ASSERT_EQ (in.cloud->size (), expect->size ());
  std::size_t finite = 0;
  for (std::size_t i = 0; i < expect->size (); ++i) {
    const auto &a = (*in.cloud)[i], &b = (*expect)[i];
    if (!std::isfinite (b.z)) {
      EXPECT_FALSE (std::isfinite (a.z));
      continue;
    }
    ++finite;
    ASSERT_EQ (a.x, b.x);
    ASSERT_EQ (a.y, b.y);
    ASSERT_EQ (a.z, b.z);
    ASSERT_EQ (a.rgba, b.rgba);
  }
  EXPECT_GT (finite, expect->size () / 2);
}

TEST (FrameSource, WrittenFrameFolderBackProjectsAndUprightOption)
{
  const fs::path dir = test::tempDir ("fs_frame");
  const RGBDFrame f = smallFrame ("frame_a");
  saveSUNRGBDFrame (f, (dir / "frame_a").string ());
  const InputFrame in = loadInputFrame ((dir / "frame_a").string ());
  EXPECT_TRUE (in.has_rtilt); // saveSUNRGBDFrame writes extrinsics/
  EXPECT_TRUE (in.has_ground_truth);
  ASSERT_EQ (in.frame.boxes.size (), 1u);
  EXPECT_EQ (in.frame.boxes[0].label, 5);
  expectBackProjection (*in.cloud, in.frame);

  FrameSourceOptions o;
  o.cloud_frame = PointFrame::UPRIGHT;
  o.load_color = false;
  const InputFrame up = loadInputFrame ((dir / "frame_a").string (), o);
  EXPECT_TRUE (up.frame.rgb.empty ());
  // upright: (x, z, -y) of the camera point (Rtilt identity)
  const auto& pc = in.cloud->at (2, 3);
  const auto& pu = up.cloud->at (2, 3);
  EXPECT_NEAR (pu.x, pc.x, 1e-6f);
  EXPECT_NEAR (pu.y, pc.z, 1e-6f);
  EXPECT_NEAR (pu.z, -pc.y, 1e-6f);
  EXPECT_EQ (pu.r, 255); // no colour read: DepthImageToPointCloud's default white
  fs::remove_all (dir);
}

TEST (FrameSource, DepthPNGWithIntrinsicsNumbersAndColour)
{
  const fs::path dir = test::tempDir ("fs_png");
  const RGBDFrame f = smallFrame ("d");
  writeMillimetrePNG (f, dir / "d.png");
  ColorImage c;
  c.width = f.color_width, c.height = f.color_height, c.rgb = f.rgb;
  saveColorImage (c, (dir / "c.png").string ());
  FrameSourceOptions o;
  o.fx = 10.f, o.fy = 12.f, o.cx = 4.f, o.cy = 3.f;
  o.pixel_offset = 0.5f;
  o.color_file = (dir / "c.png").string ();
  FrameSource src ((dir / "d.png").string (), o);
  EXPECT_EQ (src.getKind (), InputKind::DEPTH_IMAGE);
  ASSERT_EQ (src.size (), 1u);
  const InputFrame in = src.load (0);
  EXPECT_EQ (in.frame.name, "d");
  EXPECT_FALSE (in.has_rtilt);
  EXPECT_FALSE (in.has_ground_truth);
  EXPECT_EQ (in.frame.camera.width, 8);
  EXPECT_EQ (in.frame.camera.height, 6);
  EXPECT_EQ (in.frame.camera.pixel_offset, 0.5f);
  for (std::size_t i = 0; i < f.depth.size (); ++i)
    EXPECT_NEAR (in.frame.depth[i], f.depth[i], 5e-4f) << i;
  EXPECT_EQ (in.frame.rgb, f.rgb);
  expectBackProjection (*in.cloud, in.frame);
  fs::remove_all (dir);
}

TEST (FrameSource, DepthPNGWithIntrinsicsFileAndRealTUMPair)
{
  DSS_SKIP_WITHOUT_DATA (test::dataDir () / "rgbd_pairs" / "TUM_depth.png");
  const fs::path dir = test::tempDir ("fs_tum");
  atomicWriteString ((dir / "K.txt").string (), "525 0 319.5\n0 525 239.5\n0 0 1\n");
  FrameSourceOptions o;
  o.intrinsics_file = (dir / "K.txt").string ();
  o.depth_encoding = parseDepthEncoding ("tum");
  o.color_file = (test::dataDir () / "rgbd_pairs" / "TUM_color.png").string ();
  const InputFrame in = loadInputFrame ((test::dataDir () / "rgbd_pairs" / "TUM_depth.png").string (), o);
  const RGBDFrame ref = loadTUMFrame ((test::dataDir () / "rgbd_pairs" / "TUM_depth.png").string (), o.color_file);
  EXPECT_EQ (in.frame.camera.fx, 525.f);
  EXPECT_EQ (in.frame.camera.cy, 239.5f);
  ASSERT_EQ (in.frame.depth.size (), ref.depth.size ());
  std::size_t far = 0;
  for (std::size_t i = 0; i < ref.depth.size (); ++i) {
    far += ref.depth[i] > o.max_depth;
    ASSERT_FLOAT_EQ (in.frame.depth[i], ref.depth[i] > o.max_depth ? 0.f : ref.depth[i]) << i; // beyond 8 m: missing
  }
  EXPECT_GT (far, 0u); // the pair has far pixels, so the maximum depth is exercised
  EXPECT_EQ (in.frame.rgb, ref.rgb);
  expectBackProjection (*in.cloud, in.frame);
  fs::remove_all (dir);
}

TEST (FrameSource, OrganisedAndUnorganisedPCD)
{
  const fs::path dir = test::tempDir ("fs_pcd");
  const RGBDFrame f = smallFrame ("p");
  const auto organised = frameToCloud (f, PointFrame::CAMERA);
  writeCloudPCD ((dir / "organised.pcd").string (), *organised);
  pcl::PointCloud<pcl::PointXYZRGB> flat;
  for (const auto& p : *organised)
    if (std::isfinite (p.z))
      flat.push_back (p);
  writeCloudPCD ((dir / "flat.pcd").string (), flat);

  const InputFrame a = loadInputFrame ((dir / "organised.pcd").string ());
  EXPECT_EQ (a.frame.name, "organised");
  ASSERT_TRUE (a.cloud);
  EXPECT_TRUE (a.cloud->isOrganized ());
  EXPECT_EQ (a.cloud->width, 8u);
  EXPECT_EQ (a.cloud->height, 6u);
  EXPECT_EQ (a.frame.camera.width, 8);
  EXPECT_TRUE (a.frame.depth.empty ());
  EXPECT_FLOAT_EQ (a.cloud->at (3, 2).x, organised->at (3, 2).x);
  EXPECT_EQ (a.cloud->at (3, 2).rgba, organised->at (3, 2).rgba);

  FrameSource src ((dir / "flat.pcd").string ());
  EXPECT_EQ (src.getKind (), InputKind::PCD);
  const InputFrame b = src.load (0);
  EXPECT_FALSE (b.cloud->isOrganized ());
  EXPECT_EQ (b.cloud->size (), flat.size ());
  EXPECT_FLOAT_EQ (b.cloud->back ().z, flat.back ().z);
  fs::remove_all (dir);
}

TEST (FrameSource, RealPCD)
{
  DSS_SKIP_WITHOUT_DATA (test::dataDir () / "pcd" / "table_scene_mug_stereo_textured.pcd");
  const InputFrame in = loadInputFrame ((test::dataDir () / "pcd" / "table_scene_mug_stereo_textured.pcd").string ());
  EXPECT_EQ (in.cloud->width, 640u);
  EXPECT_EQ (in.cloud->height, 480u);
}

TEST (FrameSource, DatasetFolderWithIndex)
{
  const fs::path dir = test::tempDir ("fs_dataset");
  for (const char* n : {"s_0", "s_1", "s_2"})
    saveSUNRGBDFrame (smallFrame (n), (dir / n).string ());
  atomicWriteString ((dir / "train.txt").string (), "s_2\ns_0\n");
  atomicWriteString ((dir / "test.txt").string (), "s_1\r\n\n");
  FrameSource all (dir.string ());
  EXPECT_EQ (all.getKind (), InputKind::DATASET);
  ASSERT_EQ (all.size (), 3u);
  // train then test, in index order
  EXPECT_EQ (fs::path (all.getItemPath (0)).filename (), "s_2");
  EXPECT_EQ (fs::path (all.getItemPath (1)).filename (), "s_0");
  EXPECT_EQ (fs::path (all.getItemPath (2)).filename (), "s_1");
  FrameSourceOptions o;
  o.split = "test";
  o.make_cloud = false;
  FrameSource test_split (dir.string (), o);
  ASSERT_EQ (test_split.size (), 1u);
  const InputFrame t = test_split.load (0);
  EXPECT_EQ (t.frame.name, "s_1");
  EXPECT_FALSE (t.cloud);
  EXPECT_EQ (t.frame.boxes.size (), 1u);

  // an index naming a frame that is not there
  atomicWriteString ((dir / "test.txt").string (), "s_1\ns_9\n");
  test::expectIOError ([&] { FrameSource s (dir.string ()); }, "test.txt", "'s_9', which is no frame folder");
  o.split = "validation";
  EXPECT_THROW (FrameSource (dir.string (), o), InvalidInput);
  fs::remove_all (dir / "train.txt");
  o.split = "train";
  test::expectIOError ([&] { FrameSource s (dir.string (), o); }, "train.txt", "no such file");
  atomicWriteString ((dir / "test.txt").string (), "\n");
  test::expectIOError ([&] { FrameSource s (dir.string ()); }, dir.string (), "lists no frames");
  fs::remove_all (dir);
}

TEST (FrameSource, FolderOfFramesIsAStream)
{
  const fs::path dir = test::tempDir ("fs_stream");
  saveSUNRGBDFrame (smallFrame ("b"), (dir / "sub" / "b").string ());
  saveSUNRGBDFrame (smallFrame ("a"), (dir / "a").string ());
  writeCloudPCD ((dir / "c.pcd").string (), *frameToCloud (smallFrame ("c"), PointFrame::CAMERA));
  FrameSource src (dir.string ());
  EXPECT_EQ (src.getKind (), InputKind::FRAME_FOLDER);
  ASSERT_EQ (src.size (), 3u);
  std::vector<std::string> names;
  InputFrame f;
  while (src.next (f))
    names.push_back (f.frame.name);
  EXPECT_EQ (names, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_FALSE (src.next (f));
  src.rewind ();
  ASSERT_TRUE (src.next (f));
  EXPECT_EQ (f.frame.name, "a");
  test::expectIOError ([&] { loadInputFrame (dir.string ()); }, dir.string (), "holds 3 frames");
  EXPECT_THROW (src.load (3), std::out_of_range);
  fs::remove_all (dir);
}

TEST (FrameSource, BadInputsNameTheFileAndTheProblem)
{
  const fs::path dir = test::tempDir ("fs_bad");
  test::expectIOError ([&] { FrameSource s ((dir / "nothing").string ()); }, "nothing", "no such file or folder");
  test::expectIOError ([&] { FrameSource s (""); }, "(empty path)", "no input given");
  fs::create_directories (dir / "empty");
  test::expectIOError ([&] { FrameSource s ((dir / "empty").string ()); }, "empty", "no frames in this folder");
  test::writeBytes (dir / "notes.txt", "hello");
  test::expectIOError ([&] { FrameSource s ((dir / "notes.txt").string ()); }, "notes.txt", "not a SUN RGB-D frame");

  // depth PNGs: no intrinsics, both kinds of intrinsics, intrinsics of the wrong shape, an unreadable PNG
  const RGBDFrame f = smallFrame ("d");
  writeMillimetrePNG (f, dir / "d.png");
  EXPECT_THROW (FrameSource ((dir / "d.png").string ()), InvalidInput);
  FrameSourceOptions o;
  o.fx = o.fy = 10.f;
  o.intrinsics_file = (dir / "K.txt").string ();
  EXPECT_THROW (FrameSource ((dir / "d.png").string (), o), InvalidInput);
  o.fx = o.fy = 0.f;
  atomicWriteString (o.intrinsics_file, "525 0 319.5\n0 525 239.5\n0 0\n");
  test::expectIOError ([&] { FrameSource s ((dir / "d.png").string (), o); }, "K.txt", "expected 9 numbers");
  atomicWriteString (o.intrinsics_file, "525 0 319.5 0 525 239.5 0 0 1");
  test::writeBytes (dir / "broken.png", "\x89PNG\r\n\x1a\n garbage");
  FrameSource broken ((dir / "broken.png").string (), o); // recognised by its name, read on load
  test::expectIOError ([&] { broken.load (0); }, "broken.png", "");
  atomicWriteString (o.intrinsics_file, "10 0 4 0 12 3 0 0 1"); // K of the 8x6 image: the colour is next
  o.color_file = (dir / "no_colour.jpg").string ();
  test::expectIOError ([&] { loadInputFrame ((dir / "d.png").string (), o); }, "no_colour.jpg", "");
  EXPECT_THROW (parseDepthEncoding ("inches"), InvalidInput);

  // a frame folder whose depth image is damaged
  saveSUNRGBDFrame (f, (dir / "frame").string ());
  for (const auto& e : fs::directory_iterator (dir / "frame" / "depth"))
    test::writeBytes (e.path (), "not a png");
  test::expectIOError ([&] { loadInputFrame ((dir / "frame").string ()); }, "frame", "");
  fs::remove_all (dir);
}

TEST (FrameSource, IntrinsicsAndColourMustFitTheDepthImage)
{
  const fs::path dir = test::tempDir ("fs_fit");
  const RGBDFrame f = smallFrame ("d", 80, 60);
  writeMillimetrePNG (f, dir / "d.png");
  FrameSourceOptions o;
  o.fx = o.fy = 70.f;
  o.cx = 39.5f, o.cy = 29.5f;
  EXPECT_EQ (loadInputFrame ((dir / "d.png").string (), o).frame.camera.width, 80);
  auto expectRejected = [&] (const FrameSourceOptions& bad, const std::string& what) {
    try {
      loadInputFrame ((dir / "d.png").string (), bad);
      ADD_FAILURE () << "accepted: " << what;
    } catch (const InvalidInput& e) {
      EXPECT_NE (std::string (e.what ()).find ("d.png"), std::string::npos) << e.what ();
      EXPECT_NE (std::string (e.what ()).find (what), std::string::npos) << e.what ();
    }
  };
  FrameSourceOptions bad = o;
  bad.fx = bad.fy = 1e30f;
  expectRejected (bad, "focal length 1e+30 outside [0.1, 10] x 80 pixels");
  bad = o;
  bad.cx = 79.f, bad.cy = 59.f; // the K of an image twice the size: the principal point at the corner
  expectRejected (bad, "principal point (79, 59) outside the central half of a 80x60 image");
  bad = o;
  bad.fy = 20.f;
  expectRejected (bad, "differ by more than a factor 2");
  // a K file with skew is refused by the parser
  bad = FrameSourceOptions ();
  bad.intrinsics_file = (dir / "K.txt").string ();
  atomicWriteString (bad.intrinsics_file, "70 2 39.5\n0 70 29.5\n0 0 1\n");
  test::expectIOError ([&] { loadInputFrame ((dir / "d.png").string (), bad); }, "K.txt", "skew K(0,1) = 2");
  // colour: another size of the same aspect is registered, another aspect is refused
  o.color_file = (dir / "c.png").string ();
  cv::imwrite (o.color_file, cv::Mat (120, 160, CV_8UC3, cv::Scalar (1, 2, 3)));
  EXPECT_EQ (loadInputFrame ((dir / "d.png").string (), o).frame.color_width, 160);
  cv::imwrite (o.color_file, cv::Mat (60, 100, CV_8UC3, cv::Scalar (1, 2, 3)));
  test::expectIOError ([&] { loadInputFrame ((dir / "d.png").string (), o); }, "c.png",
                       "colour is 100x60 but the depth");
  fs::remove_all (dir);
}

TEST (FrameSource, ADatasetIndexNamesFramesInsideItOnlyAndEachOnce)
{
  const fs::path dir = test::tempDir ("fs_index");
  saveSUNRGBDFrame (smallFrame ("a"), (dir / "ds" / "a").string ());
  saveSUNRGBDFrame (smallFrame ("b"), (dir / "outside").string ());
  atomicWriteString ((dir / "ds" / "train.txt").string (), "a\n./a\na/\n");
  const FrameSource once ((dir / "ds").string ());
  ASSERT_EQ (once.size (), 1u); // one frame, however it is spelled
  EXPECT_EQ (fs::path (once.getItemPath (0)), dir / "ds" / "a");
  for (const std::string& name :
       {std::string ("../outside"), (dir / "outside").string (), std::string ("a/../../outside")}) {
    atomicWriteString ((dir / "ds" / "train.txt").string (), "a\n" + name + "\n");
    test::expectIOError ([&] { FrameSource s ((dir / "ds").string ()); }, "train.txt",
                         "names '" + name + "', which is not a folder inside");
  }
  fs::remove_all (dir);
}
