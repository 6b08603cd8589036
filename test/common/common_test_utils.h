/*
 * pcl_dss: helpers of test_common (random boxes, an independent area reference).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace pcl {
namespace dss {
namespace test {

/** \brief A random gravity-aligned box: centre in [-c, c]^2 x [-cz, cz], half sizes in [hmin, hmax], any yaw. */
inline OrientedBox3D
randomBox (std::mt19937& rng, float c = 2.f, float cz = 1.f, float hmin = 0.05f, float hmax = 1.f)
{
  std::uniform_real_distribution<float> uc (-c, c), uz (-cz, cz), uh (hmin, hmax), uy (-3.14159265f, 3.14159265f);
  return OrientedBox3D::fromYaw (Eigen::Vector3f (uc (rng), uc (rng), uz (rng)), uy (rng),
                                 Eigen::Vector3f (uh (rng), uh (rng), uh (rng)));
}

/** \brief A convex polygon as half-planes n . p <= d (one per edge), from counter-clockwise vertices. */
struct HalfPlanes
{
  std::vector<Eigen::Vector2d> n;
  std::vector<double> d;
};

inline HalfPlanes
halfPlanesOf (const std::vector<Eigen::Vector2d>& ccw)
{
  HalfPlanes h;
  const std::size_t k = ccw.size ();
  for (std::size_t i = 0; i < k; ++i) {
    const Eigen::Vector2d e = ccw[(i + 1) % k] - ccw[i];
    const Eigen::Vector2d out (e.y (), -e.x ()); // outward normal of a counter-clockwise polygon
    h.n.push_back (out);
    h.d.push_back (out.dot (ccw[i]));
  }
  return h;
}

/** \brief The footprint of \a b as half-planes, built from the centroid, basis and half sizes directly
 * (|u . (p - c)| <= hx, |v . (p - c)| <= hy), independent of the library's footprint code. */
inline HalfPlanes
halfPlanesOf (const OrientedBox3D& b)
{
  HalfPlanes h;
  const Eigen::Vector2d c = b.centroid.head<2> ().cast<double> ();
  for (int r = 0; r < 2; ++r) {
    Eigen::Vector2d u = b.basis.row (r).head<2> ().transpose ().cast<double> ();
    const double hs = b.half_size[r];
    h.n.push_back (u);
    h.d.push_back (u.dot (c) + hs);
    h.n.push_back (-u);
    h.d.push_back (-u.dot (c) + hs);
  }
  return h;
}

/** \brief Brute-force area of the intersection of convex regions by dense regular sampling.
 *
 * The bounding box [x0, x1] x [y0, y1] is divided into n x n cells and every cell centre is a sample (n = 1000
 * gives 1e6 samples). A sample lies inside a convex region exactly when it lies inside every half-plane, and for a
 * fixed row the samples inside form one run of consecutive columns: the run's ends are found from the half-plane
 * inequalities and the samples counted in O(1) per row, so the count equals a sample-by-sample test while costing
 * O(n) per call. Returns count * cell area.
 */
inline double
sampledIntersectionArea (const std::vector<const HalfPlanes*>& regions, double x0, double x1, double y0, double y1,
                         int n = 1000)
{
  const double hx = (x1 - x0) / n, hy = (y1 - y0) / n;
  long long count = 0;
  for (int j = 0; j < n; ++j) {
    const double y = y0 + (j + 0.5) * hy;
    double lo = -HUGE_VAL, hi = HUGE_VAL;
    for (const HalfPlanes* h : regions)
      for (std::size_t k = 0; k < h->n.size (); ++k) {
        const double a = h->n[k].x (), rhs = h->d[k] - h->n[k].y () * y; // a * x <= rhs
        if (a > 0.0)
          hi = std::min (hi, rhs / a);
        else if (a < 0.0)
          lo = std::max (lo, rhs / a);
        else if (rhs < 0.0)
          hi = -HUGE_VAL; // row entirely outside
      }
    if (!(lo <= hi))
      continue;
    // columns i with x0 + (i + 0.5) hx in [lo, hi]
    const double ilo = std::ceil ((lo - x0) / hx - 0.5), ihi = std::floor ((hi - x0) / hx - 0.5);
    const double a = std::max (0.0, ilo), b = std::min<double> (n - 1, ihi);
    if (b >= a)
      count += static_cast<long long> (b - a + 1);
  }
  return static_cast<double> (count) * hx * hy;
}

/** \brief Axis-aligned xy bounds of the corners of \a boxes. */
inline Eigen::Vector4d
xyBounds (const std::vector<OrientedBox3D>& boxes)
{
  Eigen::Vector4d r (HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL);
  for (const auto& b : boxes)
    for (const auto& c : b.corners ()) {
      r[0] = std::min<double> (r[0], c.x ());
      r[1] = std::max<double> (r[1], c.x ());
      r[2] = std::min<double> (r[2], c.y ());
      r[3] = std::max<double> (r[3], c.y ());
    }
  return r;
}

/** \brief Brute-force 3D IoU: sampled footprint intersection (1000 x 1000 columns over the pair's xy bounds) times
 * the exact z overlap of each column (the same for every column of gravity-aligned boxes), over the analytic
 * volumes. */
inline double
referenceIoU (const OrientedBox3D& a, const OrientedBox3D& b, int n = 1000)
{
  const double va = 8.0 * a.half_size.x () * a.half_size.y () * a.half_size.z ();
  const double vb = 8.0 * b.half_size.x () * b.half_size.y () * b.half_size.z ();
  const double dz = std::min<double> (a.centroid.z () + a.half_size.z (), b.centroid.z () + b.half_size.z ()) -
                    std::max<double> (a.centroid.z () - a.half_size.z (), b.centroid.z () - b.half_size.z ());
  double inter = 0.0;
  if (dz > 0.0) {
    const Eigen::Vector4d bb = xyBounds ({a, b});
    const HalfPlanes ha = halfPlanesOf (a), hb = halfPlanesOf (b);
    if (bb[1] > bb[0] && bb[3] > bb[2])
      inter = sampledIntersectionArea ({&ha, &hb}, bb[0], bb[1], bb[2], bb[3], n) * dz;
  }
  const double u = va + vb - inter;
  return u > 0.0 ? inter / u : 0.0;
}

} // namespace test
} // namespace dss
} // namespace pcl
