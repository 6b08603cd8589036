/*
 * pcl_dss: tests of pcl/dss/io/writers.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/classes.h>
#include <pcl/dss/io/writers.h>

#include "dss_test_utils.h"
#include "io_test_helpers.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <random>
#include <sstream>

namespace fs = std::filesystem;
using namespace pcl::dss;

namespace {
OrientedBox3DVector
randomBoxes (std::mt19937& rng, int n)
{
  std::uniform_real_distribution<float> U (0.f, 1.f);
  OrientedBox3DVector out;
  for (int i = 0; i < n; ++i) {
    OrientedBox3D b = OrientedBox3D::fromYaw (Eigen::Vector3f (4 * U (rng) - 2, 1 + 4 * U (rng), U (rng) - 1),
                                              6.2f * U (rng) - 3.1f,
                                              Eigen::Vector3f (0.05f + U (rng), 0.05f + U (rng), 0.05f + U (rng)),
                                              static_cast<int> (rng () % 20), U (rng));
    b.name = b.label ? className (b.label) : "thing";
    out.push_back (b);
  }
  return out;
}
} // namespace

TEST (Writers, DetectionsJSONRoundTripIsExact)
{
  std::mt19937 rng (test::testSeed ());
  const fs::path dir = test::tempDir ("writers");
  const OrientedBox3DVector boxes = randomBoxes (rng, 50);
  writeDetectionsJSON ((dir / "d.json").string (), "frame_7", boxes, "proposals");
  const DetectionsFile r = readDetectionsJSON ((dir / "d.json").string ());
  EXPECT_EQ (r.frame, "frame_7");
  EXPECT_EQ (r.kind, "proposals");
  ASSERT_EQ (r.boxes.size (), boxes.size ());
  for (std::size_t i = 0; i < boxes.size (); ++i) {
    EXPECT_EQ (r.boxes[i].centroid, boxes[i].centroid);
    EXPECT_EQ (r.boxes[i].basis, boxes[i].basis);
    EXPECT_EQ (r.boxes[i].half_size, boxes[i].half_size);
    EXPECT_EQ (r.boxes[i].score, boxes[i].score);
    EXPECT_EQ (r.boxes[i].label, boxes[i].label);
    EXPECT_EQ (r.boxes[i].name, boxes[i].name);
  }
  // the schema fields are there, independently parsed
  const auto doc = nlohmann::json::parse (test::readBytes (dir / "d.json"));
  EXPECT_EQ (doc["format"], "pcl_dss.detections");
  EXPECT_EQ (doc["version"], 1);
  EXPECT_EQ (doc["coordinate_frame"], "upright");
  const auto& b0 = doc["boxes"][0];
  EXPECT_NEAR (b0["yaw"].get<double> (), boxes[0].yaw (), 1e-6);
  EXPECT_EQ (b0["class"], className (boxes[0].label));
  EXPECT_EQ (b0["basis"].size (), 3u);
  EXPECT_EQ (test::countTemporaries (dir), 0);
  // empty list is fine
  writeDetectionsJSON ((dir / "e.json").string (), "f", {});
  EXPECT_TRUE (readDetectionsJSON ((dir / "e.json").string ()).boxes.empty ());
  fs::remove_all (dir);
}

TEST (Writers, DetectionsJSONMinimalAndErrors)
{
  // yaw instead of basis, class instead of label
  const DetectionsFile m = parseDetectionsJSON (
      R"({"boxes": [{"centroid": [1, 2, 3], "half_size": [0.5, 0.25, 0.1], "yaw": 0.5, "class": "sofa"}]})");
  ASSERT_EQ (m.boxes.size (), 1u);
  EXPECT_EQ (m.boxes[0].label, classLabel ("sofa"));
  EXPECT_NEAR (m.boxes[0].yaw (), 0.5f, 1e-6f);
  EXPECT_EQ (m.kind, "detections");
  auto bad = [] (const std::string& text, const std::string& problem) {
    test::expectIOError ([&] { parseDetectionsJSON (text, "det.json"); }, "det.json", problem);
  };
  bad ("", "empty file");
  bad ("{\"boxes\": [", "malformed JSON");
  bad ("[]", "not a JSON object");
  bad ("{}", "no \"boxes\" array");
  bad (R"({"format": "other", "boxes": []})", "\"format\"");
  bad (R"({"version": 2, "boxes": []})", "unsupported \"version\"");
  bad (R"({"coordinate_frame": "camera", "boxes": []})", "\"coordinate_frame\"");
  bad (R"({"boxes": [{"centroid": [1, 2], "half_size": [1, 1, 1], "yaw": 0}]})", "array of 3 numbers");
  bad (R"({"boxes": [{"centroid": [1, 2, "x"], "half_size": [1, 1, 1], "yaw": 0}]})", "is not a number");
  bad (R"({"boxes": [{"centroid": [1, 2, 3], "half_size": [1, -1, 1], "yaw": 0}]})", "negative half_size");
  bad (R"({"boxes": [{"centroid": [1, 2, 3], "half_size": [1, 1, 1]}]})", "needs \"basis\" or \"yaw\"");
  bad (R"({"boxes": [{"centroid": [1, 2, 3], "half_size": [1, 1, 1], "basis": [[1, 0, 0], [1, 0, 0], [0, 0, 1]]}]})",
       "not orthonormal");
  bad (R"({"boxes": [{"centroid": [1, 2, 3], "half_size": [1, 1, 1], "yaw": 0, "label": 25}]})", "outside 0..19");
  bad (R"({"boxes": [{"centroid": [1, 2, 3], "half_size": [1, 1, 1], "yaw": 0, "label": 1.5}]})", "not an integer");
  bad (R"({"boxes": [{"centroid": [1e300, 2, 3], "half_size": [1, 1, 1], "yaw": 0}]})", "not finite");
  bad (R"({"boxes": [7]})", "is not an object");
  test::expectIOError ([] { readDetectionsJSON ("/nonexistent/d.json"); }, "/nonexistent/d.json", "file not found");
  OrientedBox3DVector nan_box (1);
  nan_box[0].half_size.x () = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (formatDetectionsJSON ("f", nan_box), InvalidInput);
  EXPECT_THROW (formatDetectionsJSON ("f", {}, "guesses"), InvalidInput);
}

TEST (Writers, BoxesPLYWireframe)
{
  std::mt19937 rng (test::testSeed () + 1);
  const fs::path dir = test::tempDir ("writers");
  const OrientedBox3DVector boxes = randomBoxes (rng, 5);
  writeBoxesPLY ((dir / "b.ply").string (), boxes);
  std::istringstream in (test::readBytes (dir / "b.ply"));
  std::string line;
  std::size_t nv = 0, ne = 0;
  while (std::getline (in, line) && line != "end_header") {
    std::sscanf (line.c_str (), "element vertex %zu", &nv);
    std::sscanf (line.c_str (), "element edge %zu", &ne);
  }
  ASSERT_EQ (nv, 40u);
  ASSERT_EQ (ne, 60u);
  std::vector<Eigen::Vector3f> verts (nv);
  for (std::size_t i = 0; i < nv; ++i) {
    int r, g, b;
    in >> verts[i].x () >> verts[i].y () >> verts[i].z () >> r >> g >> b;
    const auto c = classColor (boxes[i / 8].label);
    ASSERT_EQ (r, c[0]);
    ASSERT_EQ (b, c[2]);
    ASSERT_LE ((verts[i] - boxes[i / 8].corners ()[i % 8]).norm (), 1e-5f);
  }
  // every box's 12 edges: 4 of each full size, and they connect its own vertices
  for (std::size_t k = 0; k < 5; ++k) {
    int counts[3] = {0, 0, 0};
    for (int e = 0; e < 12; ++e) {
      std::size_t a, b;
      int r, g, bl;
      in >> a >> b >> r >> g >> bl;
      ASSERT_EQ (a / 8, k);
      ASSERT_EQ (b / 8, k);
      const float len = (verts[a] - verts[b]).norm ();
      for (int d = 0; d < 3; ++d)
        if (std::abs (len - 2.f * boxes[k].half_size[d]) < 1e-4f)
          ++counts[d];
    }
    EXPECT_GE (counts[0], 4);
    EXPECT_GE (counts[1], 4);
    EXPECT_GE (counts[2], 4);
  }
  EXPECT_TRUE (in.good ());
  fs::remove_all (dir);
}

TEST (Writers, CloudPLYAndPCD)
{
  std::mt19937 rng (test::testSeed () + 2);
  std::uniform_real_distribution<float> U (-3.f, 3.f);
  const fs::path dir = test::tempDir ("writers");
  pcl::PointCloud<pcl::PointXYZRGB> cloud (20, 10);
  std::size_t finite = 0;
  for (auto& p : cloud.points) {
    if (rng () % 4 == 0)
      p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN ();
    else {
      p.x = U (rng);
      p.y = U (rng);
      p.z = U (rng);
      ++finite;
    }
    p.r = static_cast<std::uint8_t> (rng ());
    p.g = static_cast<std::uint8_t> (rng ());
    p.b = static_cast<std::uint8_t> (rng ());
  }
  cloud.is_dense = false;
  writeCloudPLY ((dir / "c.ply").string (), cloud);
  pcl::PointCloud<pcl::PointXYZRGB> back;
  ASSERT_EQ (pcl::io::loadPLYFile ((dir / "c.ply").string (), back), 0);
  ASSERT_EQ (back.size (), finite);
  std::size_t k = 0;
  for (const auto& p : cloud.points)
    if (std::isfinite (p.x)) {
      ASSERT_EQ (back[k].x, p.x);
      ASSERT_EQ (back[k].z, p.z);
      ASSERT_EQ (back[k].r, p.r);
      ASSERT_EQ (back[k].b, p.b);
      ++k;
    }
  // PCD keeps the organisation and the NaNs; binary
  writeCloudPCD ((dir / "c.pcd").string (), cloud);
  EXPECT_NE (test::readBytes (dir / "c.pcd").find ("DATA binary"), std::string::npos);
  pcl::PointCloud<pcl::PointXYZRGB> pcd;
  ASSERT_EQ (pcl::io::loadPCDFile ((dir / "c.pcd").string (), pcd), 0);
  EXPECT_EQ (pcd.width, 20u);
  EXPECT_EQ (pcd.height, 10u);
  EXPECT_TRUE (std::isnan (pcd[0].x) == std::isnan (cloud[0].x));
  EXPECT_THROW (writeCloudPCD ((dir / "e.pcd").string (), pcl::PointCloud<pcl::PointXYZ> ()), InvalidInput);
  EXPECT_FALSE (fs::exists (dir / "e.pcd"));
  EXPECT_EQ (test::countTemporaries (dir), 0);
  fs::remove_all (dir);
}

TEST (Writers, OverlayDrawsProjectedBoxes)
{
  RGBDFrame f;
  f.camera = CameraModel (300.f, 300.f, 160.f, 120.f, 320, 240, 0.f);
  f.color_width = 640; // colour twice the depth size: drawing must scale
  f.color_height = 480;
  f.rgb.assign (640 * 480 * 3, 0);
  OrientedBox3D b = OrientedBox3D::fromYaw (Eigen::Vector3f (0.f, 3.f, 0.f), 0.f, Eigen::Vector3f (0.5f, 0.5f, 0.5f),
                                            classLabel ("chair"), 0.9f);
  const cv::Mat img = renderOverlay (f, {b}, nullptr);
  ASSERT_EQ (img.cols, 640);
  ASSERT_EQ (img.rows, 480);
  // each corner projects (through the camera, then x2) onto a pixel of the class colour
  const auto col = classColor (b.label);
  for (const auto& c : b.corners ()) {
    Eigen::Vector2f uv;
    float depth;
    ASSERT_TRUE (f.camera.projectUpright (c, uv, depth));
    const int u = static_cast<int> (std::lround ((uv.x () + 0.5f) * 2.f - 0.5f));
    const int v = static_cast<int> (std::lround ((uv.y () + 0.5f) * 2.f - 0.5f));
    const cv::Vec3b p = img.at<cv::Vec3b> (v, u);
    EXPECT_GT (p[2], col[0] / 2) << u << "," << v; // BGR
    EXPECT_GT (p[1] + p[0] + p[2], 100);
  }
  // centre of the image (inside the box's front face) is untouched
  EXPECT_EQ (img.at<cv::Vec3b> (240, 320), cv::Vec3b (0, 0, 0));
  // a box behind the camera draws nothing
  const OrientedBox3D behind =
      OrientedBox3D::fromYaw (Eigen::Vector3f (0.f, -3.f, 0.f), 0.f, Eigen::Vector3f (0.5f, 0.5f, 0.5f), 1);
  EXPECT_EQ (cv::countNonZero (renderOverlay (f, {behind}).reshape (1)), 0);
  const fs::path dir = test::tempDir ("writers");
  writeOverlayPNG ((dir / "o.png").string (), f, {b});
  const cv::Mat r = cv::imread ((dir / "o.png").string ());
  EXPECT_EQ (cv::norm (r, img, cv::NORM_INF), 0.0);
  fs::remove_all (dir);
}

TEST (Writers, BirdsEyeFootprints)
{
  pcl::PointCloud<pcl::PointXYZRGB> pts;
  pcl::PointXYZRGB p;
  p.x = 1.0f;
  p.y = 2.0f;
  p.z = 0.5f;
  pts.push_back (p);
  OrientedBox3D b = OrientedBox3D::fromYaw (Eigen::Vector3f (-1.f, 3.f, 0.f), 0.3f, Eigen::Vector3f (0.4f, 0.3f, 0.5f),
                                            classLabel ("table"), 1.f);
  RenderOptions o;
  o.draw_labels = false;
  const cv::Mat img = renderBirdsEye (pts, {b}, nullptr, o);
  ASSERT_EQ (img.cols, 520);
  ASSERT_EQ (img.rows, 520);
  auto pixel = [&] (float x, float y) {
    return img.at<cv::Vec3b> (static_cast<int> ((o.xy_max.y () - y) * o.pixels_per_metre),
                              static_cast<int> ((x - o.xy_min.x ()) * o.pixels_per_metre));
  };
  const cv::Vec3b pt = pixel (1.f, 2.f);
  EXPECT_GT (pt[0], 100); // the point: grey
  EXPECT_EQ (pt[0], pt[2]);
  const auto col = classColor (b.label);
  for (const auto& c : b.footprint ()) {
    const cv::Vec3b q = pixel (c.x (), c.y ());
    EXPECT_GT (int (q[0]) + q[1] + q[2], (col[0] + col[1] + col[2]) / 3) << c.transpose ();
  }
  EXPECT_EQ (pixel (2.f, 5.f), cv::Vec3b (0, 0, 0));
  o.pixels_per_metre = 1e5f;
  EXPECT_THROW (renderBirdsEye (pts, {b}, nullptr, o), InvalidInput);
  const fs::path dir = test::tempDir ("writers");
  const OrientedBox3DVector gt = {b};
  writeBirdsEyePNG ((dir / "nested" / "b.png").string (), pts, {b}, &gt);
  EXPECT_TRUE (fs::exists (dir / "nested" / "b.png"));
  test::expectIOError ([&] { writePNG ((dir / "x.unknown_ext").string (), img); }, "x.unknown_ext", "cannot");
  EXPECT_EQ (test::countTemporaries (dir), 0);
  fs::remove_all (dir);
}

TEST (Writers, ClassColoursAreDistinct)
{
  for (int a = 0; a <= kNumClasses; ++a)
    for (int b = a + 1; b <= kNumClasses; ++b)
      EXPECT_NE (classColor (a), classColor (b)) << a << " " << b;
  EXPECT_EQ (classColor (-3), classColor (0));
}
