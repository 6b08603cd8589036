/*
 * pcl_dss: tests of pcl/dss/io/sunrgbd.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/classes.h>
#include <pcl/dss/io/depth_image_to_point_cloud.h>
#include <pcl/dss/io/sunrgbd.h>

#include "dss_test_utils.h"
#include "io_test_helpers.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {

fs::path
realFrame ()
{
  return test::dataDir () / "sunrgbd" / "b3do_img_0063";
}

#define SKIP_WITHOUT_REAL_FRAME()                                                                                      \
  if (!fs::exists (realFrame ()))                                                                                      \
  GTEST_SKIP () << "no test data at " << realFrame ()

/** Copy the real frame into a temporary folder (to damage it). */
fs::path
copyRealFrame (const std::string& tag)
{
  const fs::path dst = test::tempDir (tag) / "b3do_img_0063";
  fs::copy (realFrame (), dst, fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator (dst))
    fs::permissions (e.path (), fs::perms::owner_write, fs::perm_options::add);
  return dst;
}

/** A random but plausible frame: depth in whole mm up to 8 m, random K, small random tilt, random boxes. */
RGBDFrame
randomFrame (std::mt19937& rng, int w, int h)
{
  std::uniform_real_distribution<float> U (0.f, 1.f);
  RGBDFrame f;
  f.name = "synthetic_" + std::to_string (rng () % 1000);
  // intrinsics that fit the image (checkIntrinsicsForImage): focal lengths about the image width, as a Kinect's
  f.camera = CameraModel ((0.7f + 0.4f * U (rng)) * w, (0.7f + 0.4f * U (rng)) * w, w / 2.f + 0.1f * w * U (rng),
                          h / 2.f - 0.1f * h * U (rng), w, h, 1.f);
  const Eigen::Vector3f axis = Eigen::Vector3f (U (rng) - 0.5f, U (rng) - 0.5f, 0.f).normalized ();
  f.camera.Rtilt = Eigen::AngleAxisf (0.3f * U (rng), axis).toRotationMatrix ();
  f.depth.resize (static_cast<std::size_t> (w) * h);
  for (float& d : f.depth)
    d = (rng () % 5 == 0) ? 0.f : static_cast<float> (300 + rng () % 7701) / 1000.f;
  f.color_width = w;
  f.color_height = h;
  f.rgb.resize (static_cast<std::size_t> (w) * h * 3);
  for (auto& c : f.rgb)
    c = static_cast<std::uint8_t> (rng ());
  f.scene_type = "office";
  for (int i = 0; i < 6; ++i) {
    OrientedBox3D b = OrientedBox3D::fromYaw (
        Eigen::Vector3f (4.f * U (rng) - 2.f, 1.f + 4.f * U (rng), U (rng) - 1.f), 6.28f * U (rng) - 3.14f,
        Eigen::Vector3f (0.1f + U (rng), 0.1f + U (rng), 0.1f + U (rng)), 1 + static_cast<int> (rng () % 19));
    b.name = className (b.label);
    if (i == 5) { // a left-handed basis, as the toolbox produces for clockwise polygons
      b.basis.row (1) *= -1.f;
      b.label = 0;
      b.name = "projector";
    }
    f.boxes.push_back (b);
  }
  return f;
}

void
expectBoxNear (const OrientedBox3D& a, const OrientedBox3D& b, float tol)
{
  EXPECT_LE ((a.centroid - b.centroid).cwiseAbs ().maxCoeff (), tol);
  EXPECT_LE ((a.basis - b.basis).cwiseAbs ().maxCoeff (), tol);
  EXPECT_LE ((a.half_size - b.half_size).cwiseAbs ().maxCoeff (), tol);
  EXPECT_EQ (a.label, b.label);
  EXPECT_EQ (a.name, b.name);
}

} // namespace

// ------------------------------------------------------------------------------------------------------------------
// the real frame

TEST (SUNRGBD, RealFrameLoads)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const RGBDFrame f = loadSUNRGBDFrame (realFrame ().string ());
  EXPECT_EQ (f.name, "b3do_img_0063");
  EXPECT_EQ (f.camera.width, 561);
  EXPECT_EQ (f.camera.height, 427);
  EXPECT_FLOAT_EQ (f.camera.fx, 520.532f);
  EXPECT_FLOAT_EQ (f.camera.fy, 520.7444f);
  EXPECT_FLOAT_EQ (f.camera.cx, 277.9258f);
  EXPECT_FLOAT_EQ (f.camera.cy, 215.115f);
  EXPECT_EQ (f.camera.pixel_offset, 1.f);
  EXPECT_EQ (f.scene_type, "office");
  EXPECT_TRUE (f.colorRegistered ());
  // Rtilt = P * E * P' with E from the file (computed here by hand, in double)
  Eigen::Matrix3d E;
  E << 0.999681, 0.025146, 0.002537, -0.025146, 0.979535, 0.199699, 0.002537, -0.199699, 0.979854;
  Eigen::Matrix3d P, Q;
  P << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  Q << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_LE ((f.camera.Rtilt.cast<double> () - P * E * Q).cwiseAbs ().maxCoeff (), 1e-6);
  // about 32% missing depth, as documented
  const auto missing = std::count (f.depth.begin (), f.depth.end (), 0.f);
  EXPECT_NEAR (double (missing) / f.depth.size (), 0.32, 0.05);
  // 7 objects and 3 nulls
  ASSERT_EQ (f.boxes.size (), 7u);
  int bookshelves = 0, chairs = 0, others = 0;
  for (const auto& b : f.boxes) {
    EXPECT_TRUE (b.isValid ());
    EXPECT_TRUE (b.isGravityAligned (1e-4f));
    bookshelves += b.label == classLabel ("bookshelf");
    chairs += b.label == classLabel ("chair");
    if (b.label == 0) {
      ++others;
      EXPECT_TRUE (b.name == "projector" || b.name == "books" || b.name == "switch") << b.name;
    }
  }
  EXPECT_EQ (bookshelves, 2);
  EXPECT_EQ (chairs, 1);
  EXPECT_EQ (others, 4);
}

TEST (SUNRGBD, RealBoxesMatchTheToolboxFormula)
{
  SKIP_WITHOUT_REAL_FRAME ();
  // recompute each box from the JSON in double, independently of the library
  const std::string text = test::readBytes (realFrame () / "annotation3Dfinal" / "index.json");
  const auto doc = nlohmann::json::parse (text);
  const OrientedBox3DVector boxes = parseSUNRGBDAnnotation (text);
  std::size_t k = 0;
  for (const auto& o : doc["objects"]) {
    if (o.is_null ())
      continue;
    const auto& p = o["polygon"][0];
    const double x[3] = {p["X"][0], p["X"][1], p["X"][2]}, z[3] = {p["Z"][0], p["Z"][1], p["Z"][2]};
    const double ymin = p["Ymin"], ymax = p["Ymax"];
    ASSERT_LT (k, boxes.size ());
    const OrientedBox3D& b = boxes[k++];
    const double l1 = std::hypot (x[1] - x[0], z[1] - z[0]), l2 = std::hypot (x[2] - x[1], z[2] - z[1]);
    const Eigen::Vector2d v1 ((x[1] - x[0]) / l1, (z[1] - z[0]) / l1), v2 ((x[2] - x[1]) / l2, (z[2] - z[1]) / l2);
    // first axis exactly the toolbox's; the second is the toolbox's made perpendicular (the real annotations are
    // off a rectangle by about 1 degree; OrientedBox3D needs an orthonormal basis)
    const Eigen::Vector2d v2p = (v2 - v1.dot (v2) * v1).normalized ();
    EXPECT_NEAR (b.basis (0, 0), v1.x (), 1e-6);
    EXPECT_NEAR (b.basis (0, 1), v1.y (), 1e-6);
    EXPECT_NEAR (b.basis (1, 0), v2p.x (), 1e-6);
    EXPECT_NEAR (b.basis (1, 1), v2p.y (), 1e-6);
    EXPECT_LT (std::acos (std::min (1.0, v2p.dot (v2))) * 180.0 / M_PI, 1.5);
    EXPECT_NEAR (b.half_size.x (), l1 / 2, 1e-6);
    EXPECT_NEAR (b.half_size.y (), l2 / 2, 1e-6);
    EXPECT_NEAR (b.half_size.z (), (ymax - ymin) / 2, 1e-6);
    EXPECT_NEAR (b.centroid.x (), (x[0] + x[2]) / 2, 1e-6);
    EXPECT_NEAR (b.centroid.y (), (z[0] + z[2]) / 2, 1e-6);
    EXPECT_NEAR (b.centroid.z (), -(ymin + ymax) / 2, 1e-6);
    EXPECT_EQ (b.name, o["name"].get<std::string> ());
  }
  EXPECT_EQ (k, boxes.size ());
}

TEST (SUNRGBD, RealBookshelfAndChairBoxesContainTheirPoints)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const RGBDFrame f = loadSUNRGBDFrame (realFrame ().string ());
  const auto pts = frameToPoints (f, PointFrame::UPRIGHT);
  ASSERT_GT (pts.size (), 100000u);
  int checked = 0;
  for (const auto& b : f.boxes) {
    if (b.label != classLabel ("bookshelf") && b.label != classLabel ("chair"))
      continue;
    const auto inside
        = std::count_if (pts.begin (), pts.end (), [&] (const Eigen::Vector3f& p) { return b.contains (p); });
    EXPECT_GT (inside, 1000) << b.name << " at " << b.centroid.transpose ();
    // the mirrored reading (z = +Y) would put the box elsewhere: far fewer points
    OrientedBox3D flipped = b;
    flipped.centroid.z () = -b.centroid.z ();
    const auto inside_flipped
        = std::count_if (pts.begin (), pts.end (), [&] (const Eigen::Vector3f& p) { return flipped.contains (p); });
    EXPECT_LT (inside_flipped, inside) << b.name;
    ++checked;
  }
  EXPECT_EQ (checked, 3);
}

TEST (SUNRGBD, RealFloorIsFlatInTheUprightFrame)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const RGBDFrame f = loadSUNRGBDFrame (realFrame ().string ());
  const auto cloud = frameToCloud (f, PointFrame::UPRIGHT);
  std::vector<float> zs;
  for (const auto& p : cloud->points)
    if (std::isfinite (p.z))
      zs.push_back (p.z);
  ASSERT_FALSE (zs.empty ());
  std::nth_element (zs.begin (), zs.begin () + zs.size () / 100, zs.end ());
  const float z1 = zs[zs.size () / 100]; // 1st percentile: robust floor height
  pcl::PointCloud<pcl::PointXYZ>::Ptr low (new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : cloud->points)
    if (std::isfinite (p.z) && p.z < z1 + 0.10f)
      low->push_back (pcl::PointXYZ (p.x, p.y, p.z));
  ASSERT_GT (low->size (), 2000u);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType (pcl::SACMODEL_PLANE);
  seg.setMethodType (pcl::SAC_RANSAC);
  seg.setDistanceThreshold (0.01);
  seg.setMaxIterations (500);
  seg.setInputCloud (low);
  pcl::ModelCoefficients coeff;
  pcl::PointIndices inliers;
  seg.segment (inliers, coeff);
  ASSERT_EQ (coeff.values.size (), 4u);
  EXPECT_GT (inliers.indices.size (), low->size () / 2);
  const Eigen::Vector3d n (coeff.values[0], coeff.values[1], coeff.values[2]);
  const double angle = std::acos (std::min (1.0, std::abs (n.normalized ().z ()))) * 180.0 / M_PI;
  EXPECT_LT (angle, 2.0) << "floor normal " << n.transpose ();
  // and the annotated boxes stand on it: the floor (at the objects, y ~ 1.9 m) lies near their bottoms
  const double floor_z = -(coeff.values[3] + n.y () * 1.9) / n.z ();
  for (const auto& b : f.boxes)
    if (b.label == classLabel ("bookshelf") || b.label == classLabel ("chair")) {
      EXPECT_NEAR (b.centroid.z () - b.half_size.z (), floor_z, 0.06) << b.name;
    }
}

TEST (SUNRGBD, SecondRealFrameWithoutAnnotation)
{
  const fs::path p = test::dataDir () / "sunrgbd" / "kv2_0000144";
  if (!fs::exists (p))
    GTEST_SKIP () << "no test data at " << p;
  const RGBDFrame f = loadSUNRGBDFrame (p.string ());
  EXPECT_EQ (f.camera.width, 730);
  EXPECT_EQ (f.camera.height, 530);
  EXPECT_TRUE (f.boxes.empty ());
  float lo = 1e9f, hi = 0.f;
  for (float d : f.depth)
    if (d > 0.f) {
      lo = std::min (lo, d);
      hi = std::max (hi, d);
    }
  EXPECT_NEAR (lo, 0.64f, 0.05f);
  EXPECT_NEAR (hi, 3.78f, 0.05f);
  SUNRGBDReadOptions o;
  o.require_boxes = true;
  test::expectIOError ([&] { loadSUNRGBDFrame (p.string (), o); }, "index.json", "annotation file not found");
}

TEST (SUNRGBD, ListFramesFindsFolders)
{
  const fs::path root = test::tempDir ("sunlist");
  std::mt19937 rng (test::testSeed ());
  for (const char* n : {"b/frame2", "a/frame1", "c/x/frame3"}) {
    RGBDFrame f = randomFrame (rng, 8, 6);
    saveSUNRGBDFrame (f, (root / n).string ());
  }
  fs::create_directories (root / "not_a_frame" / "depth");
  const auto list = listSUNRGBDFrames (root.string ());
  ASSERT_EQ (list.size (), 3u);
  EXPECT_EQ (fs::path (list[0]).filename (), "frame1");
  EXPECT_EQ (fs::path (list[1]).filename (), "frame2");
  EXPECT_EQ (fs::path (list[2]).filename (), "frame3");
  EXPECT_TRUE (std::is_sorted (list.begin (), list.end ()));
  test::expectIOError ([&] { listSUNRGBDFrames ((root / "nope").string ()); }, "nope", "not a folder");
  fs::remove_all (root);
}

// ------------------------------------------------------------------------------------------------------------------
// round trip

TEST (SUNRGBD, RoundTripIsExact)
{
  std::mt19937 rng (test::testSeed ());
  const fs::path dir = test::tempDir ("sunrt");
  for (int rep = 0; rep < 3; ++rep) {
    const RGBDFrame f = randomFrame (rng, 64 + rep, 48);
    const fs::path folder = dir / f.name;
    saveSUNRGBDFrame (f, folder.string ());
    const RGBDFrame r = loadSUNRGBDFrame (folder.string ());
    EXPECT_EQ (r.name, f.name);
    ASSERT_EQ (r.depth.size (), f.depth.size ());
    for (std::size_t i = 0; i < f.depth.size (); ++i) // whole millimetres: the same float bit for bit
      ASSERT_EQ (r.depth[i], f.depth[i]) << "pixel " << i;
    EXPECT_EQ (r.camera.width, f.camera.width);
    EXPECT_EQ (r.camera.height, f.camera.height);
    EXPECT_LE ((r.camera.K () - f.camera.K ()).cwiseAbs ().maxCoeff (), 1e-6f);
    EXPECT_LE ((r.camera.Rtilt - f.camera.Rtilt).cwiseAbs ().maxCoeff (), 1e-6f);
    EXPECT_EQ (r.camera.pixel_offset, 1.f);
    EXPECT_EQ (r.rgb, f.rgb); // PNG by default: lossless
    EXPECT_EQ (r.scene_type, "office");
    ASSERT_EQ (r.boxes.size (), f.boxes.size ());
    for (std::size_t i = 0; i < f.boxes.size (); ++i)
      expectBoxNear (r.boxes[i], f.boxes[i], 1e-6f);
    EXPECT_EQ (test::countTemporaries (dir), 0);
  }
  fs::remove_all (dir);
}

TEST (SUNRGBD, RealFrameRoundTripKeepsTheStoredDepthBitForBit)
{
  SKIP_WITHOUT_REAL_FRAME ();
  SUNRGBDReadOptions all;
  all.max_depth = 100.f; // keep what the toolbox would ignore (> 8 m) too, so that every stored value comes back
  const RGBDFrame f = loadSUNRGBDFrame (realFrame ().string (), all);
  const fs::path dir = test::tempDir ("sunrt_real");
  saveSUNRGBDFrame (f, (dir / f.name).string ());
  const cv::Mat a = cv::imread ((realFrame () / "depth" / "img_0063_abs.png").string (), cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread ((dir / f.name / "depth" / (f.name + ".png")).string (), cv::IMREAD_UNCHANGED);
  ASSERT_EQ (a.type (), CV_16UC1);
  ASSERT_EQ (b.type (), CV_16UC1);
  ASSERT_EQ (a.size (), b.size ());
  EXPECT_EQ (cv::countNonZero (a != b), 0) << "stored uint16 depth differs";
  const RGBDFrame r = loadSUNRGBDFrame ((dir / f.name).string (), all);
  EXPECT_EQ (r.depth, f.depth);
  EXPECT_LE ((r.camera.K () - f.camera.K ()).cwiseAbs ().maxCoeff (), 1e-6f);
  EXPECT_LE ((r.camera.Rtilt - f.camera.Rtilt).cwiseAbs ().maxCoeff (), 1e-6f);
  ASSERT_EQ (r.boxes.size (), f.boxes.size ());
  for (std::size_t i = 0; i < f.boxes.size (); ++i)
    expectBoxNear (r.boxes[i], f.boxes[i], 1e-6f);
  fs::remove_all (dir);
}

TEST (SUNRGBD, ColourOfAnotherSizeIsKeptAndJpegWorks)
{
  std::mt19937 rng (test::testSeed () + 1);
  const fs::path dir = test::tempDir ("suncol");
  RGBDFrame f = randomFrame (rng, 40, 30);
  f.color_width = 80;
  f.color_height = 60;
  f.rgb.assign (80 * 60 * 3, 0);
  for (std::size_t i = 0; i < f.rgb.size (); ++i)
    f.rgb[i] = static_cast<std::uint8_t> ((i / 3) % 200 + 20);
  SUNRGBDWriteOptions o;
  o.color_png = false;
  saveSUNRGBDFrame (f, (dir / "f").string (), o);
  EXPECT_TRUE (fs::exists (dir / "f" / "image" / (f.name + ".jpg")));
  const RGBDFrame r = loadSUNRGBDFrame ((dir / "f").string ());
  EXPECT_EQ (r.color_width, 80);
  EXPECT_EQ (r.color_height, 60);
  EXPECT_FALSE (r.colorRegistered ());
  ASSERT_EQ (r.rgb.size (), f.rgb.size ());
  double err = 0;
  for (std::size_t i = 0; i < f.rgb.size (); ++i)
    err += std::abs (int (r.rgb[i]) - int (f.rgb[i]));
  EXPECT_LT (err / f.rgb.size (), 12.0); // JPEG is lossy, but close
  // the folder is replaced atomically, the writer never leaves a half frame
  f.boxes[0].centroid.x () = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (saveSUNRGBDFrame (f, (dir / "f").string ()), InvalidInput);
  EXPECT_TRUE (fs::exists (dir / "f" / "image" / (f.name + ".jpg"))); // old frame intact
  EXPECT_THROW (saveSUNRGBDFrame (f, (dir / "g").string ()), InvalidInput);
  EXPECT_FALSE (fs::exists (dir / "g"));
  EXPECT_EQ (test::countTemporaries (dir), 0);
  RGBDFrame bad = randomFrame (rng, 10, 10);
  bad.depth.pop_back ();
  EXPECT_THROW (saveSUNRGBDFrame (bad, (dir / "h").string ()), InvalidInput);
  EXPECT_FALSE (fs::exists (dir / "h"));
  fs::remove_all (dir);
}

TEST (SUNRGBD, PolygonAndBoxAreInverse)
{
  std::mt19937 rng (test::testSeed () + 2);
  std::uniform_real_distribution<float> U (-3.f, 3.f);
  for (int i = 0; i < 1000; ++i) {
    OrientedBox3D b = OrientedBox3D::fromYaw (
        Eigen::Vector3f (U (rng), U (rng), U (rng)), U (rng),
        Eigen::Vector3f (0.05f + std::abs (U (rng)), 0.05f + std::abs (U (rng)), 0.05f + std::abs (U (rng))));
    if (i % 2)
      b.basis.row (0) *= -1.f;
    double X[4], Z[4], y0, y1;
    sunrgbdPolygonFromBox (b, X, Z, y0, y1);
    EXPECT_LT (y0, y1);
    float Xf[4], Zf[4];
    for (int k = 0; k < 4; ++k) {
      Xf[k] = static_cast<float> (X[k]);
      Zf[k] = static_cast<float> (Z[k]);
    }
    const OrientedBox3D r = boxFromSUNRGBDPolygon (Xf, Zf, static_cast<float> (y0), static_cast<float> (y1));
    ASSERT_LE ((r.centroid - b.centroid).cwiseAbs ().maxCoeff (), 1e-5f);
    ASSERT_LE ((r.basis - b.basis).cwiseAbs ().maxCoeff (), 1e-5f);
    ASSERT_LE ((r.half_size - b.half_size).cwiseAbs ().maxCoeff (), 1e-5f);
    // every corner of the box is one of the polygon's corners at Y = Ymin or Ymax (z = -Y)
    for (const auto& c : b.corners ()) {
      double best = 1e9;
      for (int k = 0; k < 4; ++k)
        for (double Y : {y0, y1})
          best = std::min (best, (Eigen::Vector3d (X[k], Z[k], -Y) - c.cast<double> ()).norm ());
      ASSERT_LT (best, 1e-5);
    }
  }
  const float X[4] = {0, 0, 1, 1}, Z[4] = {0, 0, 1, 0};
  EXPECT_THROW (boxFromSUNRGBDPolygon (X, Z, 0.f, 1.f), InvalidInput);
  // a parallelogram: second axis made perpendicular
  const float Xp[4] = {0, 2, 3, 1}, Zp[4] = {0, 0, 1, 1};
  const OrientedBox3D p = boxFromSUNRGBDPolygon (Xp, Zp, 0.f, 1.f);
  EXPECT_TRUE (p.isValid ());
  EXPECT_NEAR (p.basis.row (0).dot (p.basis.row (1)), 0.f, 1e-6f);
}

// ------------------------------------------------------------------------------------------------------------------
// bad input: every error names the file and the problem

TEST (SUNRGBDBadInput, MissingFolderAndFiles)
{
  SKIP_WITHOUT_REAL_FRAME ();
  test::expectIOError ([] { loadSUNRGBDFrame ("/nonexistent/frame"); }, "/nonexistent/frame", "not found");
  const fs::path f = copyRealFrame ("sunbad");
  fs::remove (f / "intrinsics.txt");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "intrinsics.txt", "file not found");
  fs::remove_all (f / "depth");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "depth", "no depth PNG");
  fs::remove_all (f.parent_path ());
}

TEST (SUNRGBDBadInput, TruncatedAndGarbageDepth)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const fs::path f = copyRealFrame ("sunbad");
  const fs::path d = f / "depth" / "img_0063_abs.png";
  const std::string png = test::readBytes (d);
  test::writeBytes (d, png.substr (0, png.size () / 3));
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "img_0063_abs.png", "truncated PNG");
  test::writeBytes (d, "this is not a PNG at all, just text\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "img_0063_abs.png", "cannot decode");
  // a colour PNG where the depth should be
  cv::imwrite (d.string (), cv::Mat (10, 10, CV_8UC3, cv::Scalar (1, 2, 3)));
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "img_0063_abs.png", "not a 16-bit");
  fs::remove_all (f.parent_path ());
}

TEST (SUNRGBDBadInput, TruncatedColour)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const fs::path f = copyRealFrame ("sunbad");
  const fs::path c = f / "image" / "img_0063.jpg";
  const std::string jpg = test::readBytes (c);
  test::writeBytes (c, jpg.substr (0, jpg.size () / 2));
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "img_0063.jpg", "truncated JPEG");
  SUNRGBDReadOptions o;
  o.load_color = false;
  EXPECT_NO_THROW (loadSUNRGBDFrame (f.string (), o));
  fs::remove_all (f.parent_path ());
}

TEST (SUNRGBDBadInput, DepthAndColourOfDifferentAspectRatios)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const fs::path f = copyRealFrame ("sunbad");
  const fs::path c = f / "image" / "img_0063.jpg";
  // 561x427 depth; a 640x480 colour cannot be registered to it by scaling
  cv::imwrite (c.string (), cv::Mat (480, 640, CV_8UC3, cv::Scalar (1, 2, 3)));
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "img_0063.jpg", "colour is 640x480 but the depth");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "img_0063_abs.png is 561x427", "different aspect");
  // twice the depth's size (within a pixel) is registered
  cv::imwrite (c.string (), cv::Mat (854, 1121, CV_8UC3, cv::Scalar (1, 2, 3)));
  const RGBDFrame r = loadSUNRGBDFrame (f.string ());
  EXPECT_EQ (r.color_width, 1121);
  EXPECT_FALSE (r.colorRegistered ());
  fs::remove_all (f.parent_path ());
}

TEST (SUNRGBDBadInput, ExtrinsicsFolderWithoutAFile)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const fs::path f = copyRealFrame ("sunbad");
  fs::remove (f / "extrinsics" / "20140915210114.txt");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "extrinsics", "no extrinsics file");
  fs::remove_all (f / "extrinsics"); // no folder at all: identity tilt, as documented
  EXPECT_TRUE (loadSUNRGBDFrame (f.string ()).camera.Rtilt.isIdentity ());
  fs::remove_all (f.parent_path ());
}

TEST (SUNRGBDBadInput, NonNumericIntrinsicsAndExtrinsics)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const fs::path f = copyRealFrame ("sunbad");
  test::writeBytes (f / "intrinsics.txt", "520.5 0 277.9\n0 abc 215.1\n0 0 1\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "intrinsics.txt", "non-numeric value 'abc'");
  test::writeBytes (f / "intrinsics.txt", "520.5 0 277.9\n0 520 215.1\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "intrinsics.txt", "expected 9 numbers");
  test::writeBytes (f / "intrinsics.txt", "");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "intrinsics.txt", "empty intrinsics");
  test::writeBytes (f / "intrinsics.txt", "-520.5 0 277.9\n0 520 215.1\n0 0 1\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "intrinsics.txt", "focal lengths must be positive");
  test::writeBytes (f / "intrinsics.txt", "520.5 0 277.9 0 520 215.1 0 0 1");
  EXPECT_NO_THROW (loadSUNRGBDFrame (f.string ()));
  const fs::path e = f / "extrinsics" / "20140915210114.txt";
  test::writeBytes (e, "1 0 0 0\n0 1 0 0\n0 0 nan 0\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "20140915210114.txt", "non-finite");
  test::writeBytes (e, "1 0 0 0\n0 1 0 0\n0 0 x 0\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "20140915210114.txt", "non-numeric");
  test::writeBytes (e, "2 0 0 0\n0 1 0 0\n0 0 1 0\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "20140915210114.txt", "not a rotation");
  test::writeBytes (e, "1 0 0 0\n0 1 0 0\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "20140915210114.txt", "expected 12 numbers");
  fs::remove_all (f.parent_path ());
}

TEST (SUNRGBDBadInput, MalformedAndEmptyAnnotation)
{
  SKIP_WITHOUT_REAL_FRAME ();
  const fs::path f = copyRealFrame ("sunbad");
  const fs::path a = f / "annotation3Dfinal" / "index.json";
  const std::string good = test::readBytes (a);
  test::writeBytes (a, good.substr (0, good.size () / 2));
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "malformed JSON");
  test::writeBytes (a, "");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "empty annotation");
  test::writeBytes (a, "  \n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "empty annotation");
  test::writeBytes (a, "[1, 2]");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "not a JSON object");
  test::writeBytes (a, "{\"name\": \"x\"}");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "no \"objects\" array");
  test::writeBytes (a, R"({"objects": [{"name": "chair", "polygon": [{"X": [0, 1, 1], "Z": [0, 0, 1], "Ymin": 0,
                       "Ymax": 1}]}]})");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "needs 4 corners");
  test::writeBytes (a, R"({"objects": [{"name": "chair", "polygon": [{"X": [0, 1, 1, 0], "Z": [0, 0, 1, 1],
                       "Ymin": "low", "Ymax": 1}]}]})");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "Ymin is not a number");
  test::writeBytes (a, R"({"objects": [{"name": "chair", "polygon": [{"X": [0, 0, 0, 0], "Z": [0, 0, 1, 1],
                       "Ymin": 0, "Ymax": 1}]}]})");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "degenerate polygon");
  test::writeBytes (a, R"({"objects": [{"name": 7, "polygon": [{"X": [0, 1, 1, 0], "Z": [0, 0, 1, 1],
                       "Ymin": 0, "Ymax": 1}]}]})");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "\"name\" is not a string");
  // what the toolbox skips is skipped: nulls, no polygon, walls; "class:detail" keeps the class
  test::writeBytes (a, R"({"objects": [null, {"name": "lamp"}, {"name": "wall", "polygon": [{"X": [0, 1, 1, 0],
                       "Z": [0, 0, 1, 1], "Ymin": 0, "Ymax": 1}]}, {"name": "chair:office", "polygon": [{"X":
                       [0, 1, 1, 0], "Z": [0, 0, 1, 1], "Ymin": 0, "Ymax": 1}]}]})");
  const RGBDFrame r = loadSUNRGBDFrame (f.string ());
  ASSERT_EQ (r.boxes.size (), 1u);
  EXPECT_EQ (r.boxes[0].name, "chair");
  EXPECT_EQ (r.boxes[0].label, classLabel ("chair"));
  test::writeBytes (a, R"({"objects": []})");
  EXPECT_TRUE (loadSUNRGBDFrame (f.string ()).boxes.empty ());
  fs::remove_all (f.parent_path ());
}

TEST (SUNRGBDBadInput, IntrinsicsWithSkewOrOfAnotherImageSize)
{
  // the parser: skew is refused (the back-projection has none)
  test::expectIOError ([] { parseSUNRGBDIntrinsics ("520 4 280\n0 520 214\n0 0 1\n", "K.txt"); }, "K.txt",
                       "skew K(0,1) = 4 is not supported");
  // against the image: focal lengths, their ratio, the principal point
  const CameraModel good (520.f, 520.f, 280.f, 214.f, 561, 427, 1.f);
  checkIntrinsicsForImage (good, "good");
  struct Case
  {
    CameraModel cam;
    const char* what;
  };
  const Case cases[] = {
      {CameraModel (1e30f, 1e30f, 280.f, 214.f, 561, 427, 1.f), "focal length 1e+30 outside [0.1, 10] x 561 pixels"},
      {CameraModel (20.f, 20.f, 280.f, 214.f, 561, 427, 1.f), "focal length 20 outside"},
      {CameraModel (520.f, 200.f, 280.f, 214.f, 561, 427, 1.f), "differ by more than a factor 2"},
      // the depth downsampled to 280 x 213, K left at full size: the principal point lands at the corner
      {CameraModel (520.f, 520.f, 280.f, 214.f, 280, 213, 1.f), "principal point (280, 214) outside the central half"},
      {CameraModel (520.f, 520.f, -5.f, 214.f, 561, 427, 1.f), "principal point (-5, 214)"},
      {CameraModel (520.f, 520.f, std::nanf (""), 214.f, 561, 427, 1.f), "non-finite intrinsics"}};
  for (const Case& c : cases) {
    try {
      checkIntrinsicsForImage (c.cam, "K.txt");
      ADD_FAILURE () << "accepted: " << c.what;
    } catch (const InvalidInput& e) {
      EXPECT_NE (std::string (e.what ()).find ("K.txt: "), std::string::npos) << e.what ();
      EXPECT_NE (std::string (e.what ()).find (c.what), std::string::npos) << e.what ();
    }
  }
  // a frame folder with such intrinsics: an IOError naming intrinsics.txt
  SKIP_WITHOUT_REAL_FRAME ();
  const fs::path f = copyRealFrame ("sunK");
  test::writeBytes (f / "intrinsics.txt", "1041.064 0 555.85\n0 1041.489 430.23\n0 0 1\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "intrinsics.txt",
                       "principal point (555.85, 430.23) outside the central half of a 561x427 image");
  test::writeBytes (f / "intrinsics.txt", "520.532 3 277.9258\n0 520.7444 215.115\n0 0 1\n");
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "intrinsics.txt", "skew");
  fs::remove_all (f.parent_path ());
}

TEST (SUNRGBDBadInput, AnAnnotationOfAMillionObjectsIsRefusedQuickly)
{
  std::string many = "{\"objects\": [";
  for (int i = 0; i < 1000000; ++i)
    many += "{},";
  many += "{}]}";
  const auto t0 = std::chrono::steady_clock::now ();
  test::expectIOError ([&] { parseSUNRGBDAnnotation (many, "index.json"); }, "index.json",
                       "1000001 objects: more than the limit of 10000 in one frame");
  EXPECT_LT (std::chrono::duration<double> (std::chrono::steady_clock::now () - t0).count (), 20.0);
  // a file larger than the annotation limit is refused before it is parsed (a sparse file: nothing is written)
  SKIP_WITHOUT_REAL_FRAME ();
  const fs::path f = copyRealFrame ("sunbig");
  const fs::path a = f / "annotation3Dfinal" / "index.json";
  fs::resize_file (a, 1ull << 30);
  test::expectIOError ([&] { loadSUNRGBDFrame (f.string ()); }, "index.json", "larger than this reader's limit");
  fs::remove_all (f.parent_path ());
}
