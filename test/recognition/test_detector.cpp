/*
 * pcl_dss: tests of Detector (recognition/detector.h) on the CPU: a cloud through the stage equals the stages
 * chained by hand (preprocessing's upright cloud, RegionProposalNetwork, ObjectRecognitionNetwork) on random
 * weights; the depth-only ORN for frames without colour; bad input and bad model folders.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "nets/test_orn_utils.h"

#include <pcl/dss/common/camera.h>
#include <pcl/dss/recognition/detector.h>

#include <gtest/gtest.h>

#include <filesystem>

namespace {

using namespace pcl::dss;
using pcl::dss::test::freshFolder;
using pcl::dss::test::rpnModelSpec;
using pcl::dss::test::smallScenes;

/** A model folder of random tiny nets: rpn/, orn/ (the 2D branch) and, if \a depth, orn_depth/. */
std::string
tinyModelFolder (const std::string& name, bool depth)
{
  const std::string dir = freshFolder (name);
  RPNRunOptions ro;
  ro.threads = 2;
  RegionProposalNetwork (rpnModelSpec (), pcl::dss::test::tinyRPNConfig (), ro, 3).save (dir + "/rpn");
  ORNRunOptions oo;
  oo.threads = 2;
  ObjectRecognitionNetwork (rpnModelSpec ("orn_tiny_rgbd.json"), pcl::dss::test::tinyORNConfig (true), oo, 4)
      .save (dir + "/orn");
  if (depth)
    ObjectRecognitionNetwork (rpnModelSpec ("orn_tiny.json"), pcl::dss::test::tinyORNConfig (false), oo, 5)
        .save (dir + "/orn_depth");
  return dir;
}

struct CloudFrame
{
  RGBDFrame frame;
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud;
};

/** Synthetic scene \a index as an organised camera-frame cloud coloured by its image. */
CloudFrame
cloudFrame (std::uint64_t index)
{
  SyntheticSceneGenerator gen (smallScenes ());
  CloudFrame c;
  c.frame = gen.generate (index);
  const CameraModel& cam = c.frame.camera;
  std::vector<float> xyz (3 * static_cast<std::size_t> (cam.width) * cam.height);
  depthToPoints (c.frame.depth.data (), cam, PointFrame::CAMERA, xyz.data ());
  c.cloud.reset (new pcl::PointCloud<pcl::PointXYZRGB> (cam.width, cam.height));
  for (std::size_t i = 0; i < c.cloud->size (); ++i) {
    pcl::PointXYZRGB& p = (*c.cloud)[i];
    p.x = xyz[3 * i];
    p.y = xyz[3 * i + 1];
    p.z = xyz[3 * i + 2];
    p.r = c.frame.rgb[3 * i];
    p.g = c.frame.rgb[3 * i + 1];
    p.b = c.frame.rgb[3 * i + 2];
  }
  return c;
}

/** The stages by hand on the detector's upright cloud and room yaw: RPN, then \a orn_folder's ORN. */
OrientedBox3DVector
byHand (const std::string& dir, const std::string& orn_folder, const Detector<pcl::PointXYZRGB>& det,
        const CloudFrame& c, bool colour)
{
  RPNRunOptions ro;
  ro.threads = 2;
  ORNRunOptions oo;
  oo.threads = 2;
  auto rpn = RegionProposalNetwork::load (dir + "/rpn", ro);
  auto orn = ObjectRecognitionNetwork::load (dir + "/" + orn_folder, oo);
  const auto& up = det.getUprightCloud ();
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgb;
  for (const auto& p : up) {
    xyz.insert (xyz.end (), {p.x, p.y, p.z});
    rgb.insert (rgb.end (), {p.r, p.g, p.b});
  }
  CameraModel cam = c.frame.camera;
  cam.Rtilt = det.getResult ().pre.Rtilt ();
  const float yaw = det.getResult ().pre.room_ok ? det.getResult ().pre.room.yaw : 0.f;
  const RPNResult r = rpn->compute (xyz.data (), cam, yaw);
  ORNFrame f;
  f.upright_xyz = xyz.data ();
  f.rgb = colour ? rgb.data () : nullptr;
  f.camera = cam;
  return orn->compute (f, r.boxes).detections.boxes;
}

void
expectSameBoxes (const OrientedBox3DVector& a, const OrientedBox3DVector& b)
{
  ASSERT_EQ (a.size (), b.size ());
  for (std::size_t i = 0; i < a.size (); ++i) {
    EXPECT_EQ (a[i].label, b[i].label) << i;
    EXPECT_NEAR (a[i].score, b[i].score, 1e-5f) << i;
    EXPECT_LT ((a[i].centroid - b[i].centroid).norm (), 1e-5f) << i;
  }
}

TEST (Detector, EqualsTheStagesChainedByHand)
{
  const std::string dir = tinyModelFolder ("det_chain", true);
  DetectorOptions o;
  o.threads = 2;
  auto det = Detector<pcl::PointXYZRGB>::load (dir, o);
  const CloudFrame c = cloudFrame (0);
  det->setCamera (c.frame.camera);
  det->setRtilt (c.frame.camera.Rtilt);
  det->setInputCloud (c.cloud);
  OrientedBox3DVector boxes;
  det->compute (boxes);
  ASSERT_FALSE (boxes.empty ());
  EXPECT_GT (det->getResult ().num_proposals, 0u);
  EXPECT_TRUE (det->getResult ().used_color);
  // the upright cloud is the camera cloud turned by the given Rtilt (DESIGN.md: p_up = Rtilt (x, z, -y))
  std::vector<float> up (3 * c.cloud->size ());
  depthToPoints (c.frame.depth.data (), c.frame.camera, PointFrame::UPRIGHT, up.data ());
  const auto& u = det->getUprightCloud ();
  ASSERT_EQ (u.size (), c.cloud->size ());
  for (std::size_t i = 0; i < u.size (); i += 97)
    if (std::isfinite (up[3 * i])) {
      EXPECT_LT ((u[i].getVector3fMap () - Eigen::Vector3f (up[3 * i], up[3 * i + 1], up[3 * i + 2])).norm (), 1e-5f);
    }
  expectSameBoxes (boxes, byHand (dir, "orn", *det, c, true));

  // without colour: the depth-only ORN
  det->setHasColor (false);
  det->compute (boxes);
  EXPECT_FALSE (det->getResult ().used_color);
  expectSameBoxes (boxes, byHand (dir, "orn_depth", *det, c, false));
}

TEST (Detector, BadInputAndModelFolders)
{
  const std::string dir = tinyModelFolder ("det_bad", false);
  DetectorOptions o;
  o.threads = 2;
  auto det = Detector<pcl::PointXYZRGB>::load (dir, o);
  const CloudFrame c = cloudFrame (1);
  OrientedBox3DVector boxes;
  EXPECT_THROW (det->compute (boxes), InvalidInput); // no input
  det->setInputCloud (c.cloud);
  EXPECT_THROW (det->compute (boxes), InvalidInput); // no camera
  det->setCamera (c.frame.camera);
  det->setHasColor (false);
  EXPECT_THROW (det->compute (boxes), InvalidInput); // no colour and no depth-only ORN
  det->setHasColor (true);
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr flat (new pcl::PointCloud<pcl::PointXYZRGB> (*c.cloud));
  flat->width = static_cast<std::uint32_t> (flat->size ());
  flat->height = 1;
  det->setInputCloud (flat);
  EXPECT_THROW (det->compute (boxes), InvalidInput); // not organised as the camera's image
  EXPECT_THROW (Detector<pcl::PointXYZRGB>::load (dir + "/none", o), IOError);
  std::filesystem::remove_all (dir + "/orn");
  try {
    Detector<pcl::PointXYZRGB>::load (dir, o);
    ADD_FAILURE () << "a folder without orn/ loaded";
  } catch (const IOError& e) {
    EXPECT_NE (std::string (e.what ()).find ("orn/"), std::string::npos) << e.what ();
  }
}

} // namespace
