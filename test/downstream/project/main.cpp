// A downstream program: links pcl_dss::common (and pcl_dss::io and pcl_dss::filters when built) from an installed
// pcl_dss.
#include <pcl/dss/common/box.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/iou.h>
#ifdef WITH_FILTERS
#include <pcl/dss/filters/gravity_alignment.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#endif

#include <cmath>
#include <cstdio>

int
main ()
{
  const auto a = pcl::dss::OrientedBox3D::fromYaw ({0.f, 2.f, 0.f}, 0.f, {0.5f, 0.5f, 0.5f}, 5);
  auto b = a;
  b.centroid.x () += 0.5f; // half overlap along x: IoU = 0.5 / 1.5
  const float iou = pcl::dss::iou3d (a, b);
  std::printf ("downstream: %s IoU %.4f\n", pcl::dss::className (a.label).c_str (), iou);
  if (std::abs (iou - 1.f / 3.f) >= 1e-4f)
    return 1;
#ifdef WITH_FILTERS
  // with a given Rtilt of identity the filter only maps camera (x, y, z) to upright (x, z, -y)
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  cloud->push_back (pcl::PointXYZ (1.f, 2.f, 3.f));
  pcl::dss::GravityAlignment<pcl::PointXYZ> gravity;
  gravity.setInputCloud (cloud);
  gravity.setRtilt (Eigen::Matrix3f::Identity ());
  pcl::PointCloud<pcl::PointXYZ> upright;
  gravity.filter (upright);
  std::printf ("downstream: GravityAlignment (1, 2, 3) -> (%g, %g, %g)\n", upright[0].x, upright[0].y, upright[0].z);
  if (upright.size () != 1 || upright[0].x != 1.f || upright[0].y != 3.f || upright[0].z != -2.f)
    return 1;
#endif
  return 0;
}
