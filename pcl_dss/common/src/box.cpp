/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/box.h>

#include <cmath>

namespace pcl {
namespace dss {

OrientedBox3D
OrientedBox3D::fromYaw (const Eigen::Vector3f& centroid, float yaw, const Eigen::Vector3f& half_size, int label,
                        float score)
{
  OrientedBox3D b;
  b.centroid = centroid;
  const float c = std::cos (yaw), s = std::sin (yaw);
  b.basis << c, s, 0.f, -s, c, 0.f, 0.f, 0.f, 1.f;
  b.half_size = half_size;
  b.label = label;
  b.score = score;
  return b;
}

float
OrientedBox3D::yaw () const
{
  return std::atan2 (basis (0, 1), basis (0, 0));
}

std::array<Eigen::Vector2f, 4>
OrientedBox3D::footprint () const
{
  const Eigen::Vector2f c = centroid.head<2> ();
  const Eigen::Vector2f a = basis.row (0).head<2> ().transpose () * half_size.x ();
  const Eigen::Vector2f b = basis.row (1).head<2> ().transpose () * half_size.y ();
  std::array<Eigen::Vector2f, 4> f = {c - a - b, c + a - b, c + a + b, c - a + b};
  // make the order counter-clockwise whatever the handedness of the two horizontal axes
  const float cross = a.x () * b.y () - a.y () * b.x ();
  if (cross < 0.f)
    std::swap (f[1], f[3]);
  return f;
}

std::array<Eigen::Vector3f, 8>
OrientedBox3D::corners () const
{
  const Eigen::Vector3f ax = basis.row (0).transpose () * half_size.x ();
  const Eigen::Vector3f ay = basis.row (1).transpose () * half_size.y ();
  const Eigen::Vector3f az = basis.row (2).transpose () * half_size.z ();
  float sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  if (ax.x () * ay.y () - ax.y () * ay.x () < 0.f) { // keep the bottom face counter-clockwise seen from above
    std::swap (sx[1], sx[3]);
    std::swap (sy[1], sy[3]);
  }
  std::array<Eigen::Vector3f, 8> c;
  for (int top = 0; top < 2; ++top)
    for (int i = 0; i < 4; ++i)
      c[top * 4 + i] = centroid + sx[i] * ax + sy[i] * ay + (top ? 1.f : -1.f) * az;
  return c;
}

bool
OrientedBox3D::contains (const Eigen::Vector3f& p, float margin) const
{
  const Eigen::Vector3f l = toLocal (p).cwiseAbs ();
  return l.x () <= half_size.x () + margin && l.y () <= half_size.y () + margin && l.z () <= half_size.z () + margin;
}

OrientedBox3D
OrientedBox3D::transformed (const Eigen::Affine3f& t) const
{
  OrientedBox3D b = *this;
  b.centroid = t * centroid;
  const Eigen::Matrix3f r = t.rotation ();
  b.basis = basis * r.transpose (); // each row a' = R a
  return b;
}

bool
OrientedBox3D::isGravityAligned (float tol) const
{
  if (!((basis * basis.transpose () - Eigen::Matrix3f::Identity ()).cwiseAbs ().maxCoeff () <= tol))
    return false;
  return std::abs (basis (2, 0)) <= tol && std::abs (basis (2, 1)) <= tol && std::abs (basis (2, 2) - 1.f) <= tol;
}

bool
OrientedBox3D::isValid () const
{
  if (!centroid.allFinite () || !basis.allFinite () || !half_size.allFinite () || !std::isfinite (score))
    return false;
  if ((half_size.array () < 0.f).any ())
    return false;
  return (basis * basis.transpose () - Eigen::Matrix3f::Identity ()).cwiseAbs ().maxCoeff () <= 1e-3f;
}

std::pair<Eigen::Vector3f, Eigen::Vector3f>
OrientedBox3D::aabb () const
{
  const Eigen::Vector3f ext = basis.transpose ().cwiseAbs () * half_size;
  return {centroid - ext, centroid + ext};
}

} // namespace dss
} // namespace pcl
