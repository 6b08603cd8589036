// A downstream program: links pcl_dss::common (and pcl_dss::io when built) from an installed pcl_dss.
#include <pcl/dss/common/box.h>
#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/iou.h>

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
  return std::abs (iou - 1.f / 3.f) < 1e-4f ? 0 : 1;
}
