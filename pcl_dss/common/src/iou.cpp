/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/iou.h>

#include "omp_threads.h"

#include "box_geometry.h"

#include <algorithm>
#include <cmath>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl {
namespace dss {

namespace {

/** A polygon in a fixed buffer: two convex quadrilaterals never need more than 64 vertices in Sutherland-Hodgman
 * clipping, even when rounding noise makes a step emit two vertices per input vertex (4 -> 8 -> 16 -> 32 -> 64). */
struct FixedPoly
{
  double x[64], y[64];
  int n = 0;
  void
  clear ()
  {
    n = 0;
  }
  void
  push (double px, double py)
  {
    x[n] = px;
    y[n] = py;
    ++n;
  }
  int
  size () const
  {
    return n;
  }
};

/** The same interface over a growing buffer, for polygons of any size. */
struct VectorPoly
{
  std::vector<double> x, y;
  void
  clear ()
  {
    x.clear ();
    y.clear ();
  }
  void
  push (double px, double py)
  {
    x.push_back (px);
    y.push_back (py);
  }
  int
  size () const
  {
    return static_cast<int> (x.size ());
  }
};

/** Signed area (shoelace) of a polygon. */
template <class Poly>
double
signedArea (const Poly& p)
{
  const int n = p.size ();
  double s = 0.0;
  for (int i = 0, j = n - 1; i < n; j = i++)
    s += p.x[j] * p.y[i] - p.x[i] * p.y[j];
  return 0.5 * s;
}

/** Sutherland-Hodgman: clips \a in by the counter-clockwise convex polygon (cx, cy, nc) and returns the area of
 * what is left. \a in and \a tmp are work buffers (\a in is overwritten). */
template <class Poly>
double
clipArea (Poly& in, Poly& tmp, const double* cx, const double* cy, int nc)
{
  Poly* src = &in;
  Poly* dst = &tmp;
  for (int e = 0; e < nc && src->size () > 0; ++e) {
    const int f = (e + 1) % nc;
    const double ex = cx[f] - cx[e], ey = cy[f] - cy[e];
    if (ex == 0.0 && ey == 0.0)
      continue; // repeated vertex: no edge
    dst->clear ();
    const int n = src->size ();
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1 == n) ? 0 : i + 1;
      const double px = src->x[i], py = src->y[i], qx = src->x[j], qy = src->y[j];
      const double sp = ex * (py - cy[e]) - ey * (px - cx[e]);
      const double sq = ex * (qy - cy[e]) - ey * (qx - cx[e]);
      const bool pin = sp >= 0.0, qin = sq >= 0.0;
      if (pin)
        dst->push (px, py);
      if (pin != qin) {
        const double t = sp / (sp - sq);
        dst->push (px + t * (qx - px), py + t * (qy - py));
      }
    }
    std::swap (src, dst);
  }
  if (src->size () < 3)
    return 0.0;
  return std::max (0.0, signedArea (*src));
}

/** Lexicographic order of footprints: makes the clipping order of a pair canonical (so IoU is symmetric exactly). */
bool
footprintLess (const detail::BoxGeometry& a, const detail::BoxGeometry& b)
{
  return std::lexicographical_compare (a.fp, a.fp + 8, b.fp, b.fp + 8);
}

/** Clips polygon \a in by the half-plane sign * coord[axis] <= h into \a out. */
template <int axis>
void
clipHalfPlane (const FixedPoly& in, FixedPoly& out, double sign, double h)
{
  out.clear ();
  const int n = in.size ();
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1 == n) ? 0 : i + 1;
    const double pc = sign * (axis == 0 ? in.x[i] : in.y[i]), qc = sign * (axis == 0 ? in.x[j] : in.y[j]);
    const bool pin = pc <= h, qin = qc <= h;
    if (pin)
      out.push (in.x[i], in.y[i]);
    if (pin != qin) {
      const double t = (h - pc) / (qc - pc);
      out.push (in.x[i] + t * (in.x[j] - in.x[i]), in.y[i] + t * (in.y[j] - in.y[i]));
    }
  }
}

/** Area of the footprint of \a s inside the rectangle of \a c: the corners of \a s are taken into the frame of
 * \a c, where its rectangle is [-hx, hx] x [-hy, hy], and clipped by its four sides (Sutherland-Hodgman). */
double
clipQuads (const detail::BoxGeometry& s, const detail::BoxGeometry& c)
{
  FixedPoly p, q;
  bool inside = true;
  for (int i = 0; i < 4; ++i) {
    const double dx = s.fp[2 * i] - c.cx, dy = s.fp[2 * i + 1] - c.cy;
    const double lx = c.ux * dx + c.uy * dy, ly = c.vx * dx + c.vy * dy;
    p.push (lx, ly);
    inside = inside && std::abs (lx) <= c.hx && std::abs (ly) <= c.hy;
  }
  if (inside)
    return s.area;
  clipHalfPlane<0> (p, q, 1.0, c.hx);
  clipHalfPlane<0> (q, p, -1.0, c.hx);
  clipHalfPlane<1> (p, q, 1.0, c.hy);
  clipHalfPlane<1> (q, p, -1.0, c.hy);
  if (p.size () < 3)
    return 0.0;
  return std::abs (signedArea (p)); // the frame of c may be mirrored (left-handed axes)
}

} // namespace

namespace detail {

void
checkBoxForIoU (const OrientedBox3D& b, const char* where, long index)
{
  const std::string who = index >= 0 ? "box " + std::to_string (index) : std::string ("box");
  if (!b.centroid.allFinite () || !b.half_size.allFinite () || !b.basis.allFinite ())
    DSS_THROW (InvalidInput, where, who + ": non-finite centroid, basis or half size");
  if ((b.half_size.array () < 0.f).any ())
    DSS_THROW (InvalidInput, where, who + ": negative half size");
  if (!b.isGravityAligned (1e-3f))
    DSS_THROW (InvalidInput, where, who + ": not gravity-aligned (basis must be a rotation about z, third row +z)");
}

BoxGeometry
makeGeometry (const OrientedBox3D& b)
{
  BoxGeometry g;
  g.cx = b.centroid.x ();
  g.cy = b.centroid.y ();
  const double hx = b.half_size.x (), hy = b.half_size.y (), hz = b.half_size.z ();
  g.zmin = static_cast<double> (b.centroid.z ()) - hz;
  g.zmax = static_cast<double> (b.centroid.z ()) + hz;
  const double ax = b.basis (0, 0), ay = b.basis (0, 1); // first horizontal axis
  const double bx = b.basis (1, 0), by = b.basis (1, 1); // second horizontal axis
  constexpr double kAxisTol = 1e-6;
  g.axis_aligned = std::abs (ax) <= kAxisTol || std::abs (ay) <= kAxisTol;
  if (g.axis_aligned) {
    const bool along_x = std::abs (ay) <= kAxisTol; // first axis is +-x
    const double ex = along_x ? hx : hy, ey = along_x ? hy : hx;
    g.xmin = g.cx - ex;
    g.xmax = g.cx + ex;
    g.ymin = g.cy - ey;
    g.ymax = g.cy + ey;
    const double q[8] = {g.xmin, g.ymin, g.xmax, g.ymin, g.xmax, g.ymax, g.xmin, g.ymax};
    std::copy (q, q + 8, g.fp);
    g.ux = 1.0;
    g.uy = 0.0;
    g.vx = 0.0;
    g.vy = 1.0;
    g.hx = ex;
    g.hy = ey;
  } else {
    g.ux = ax;
    g.uy = ay;
    g.vx = bx;
    g.vy = by;
    g.hx = hx;
    g.hy = hy;
    const double ux = ax * hx, uy = ay * hx, vx = bx * hy, vy = by * hy;
    double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    if (ux * vy - uy * vx < 0.0) { // counter-clockwise whatever the handedness of the two axes
      std::swap (sx[1], sx[3]);
      std::swap (sy[1], sy[3]);
    }
    g.xmin = g.ymin = HUGE_VAL;
    g.xmax = g.ymax = -HUGE_VAL;
    for (int i = 0; i < 4; ++i) {
      g.fp[2 * i] = g.cx + sx[i] * ux + sy[i] * vx;
      g.fp[2 * i + 1] = g.cy + sx[i] * uy + sy[i] * vy;
      g.xmin = std::min (g.xmin, g.fp[2 * i]);
      g.xmax = std::max (g.xmax, g.fp[2 * i]);
      g.ymin = std::min (g.ymin, g.fp[2 * i + 1]);
      g.ymax = std::max (g.ymax, g.fp[2 * i + 1]);
    }
  }
  g.radius = std::sqrt (hx * hx + hy * hy);
  double s = 0.0;
  for (int i = 0, j = 3; i < 4; j = i++)
    s += g.fp[2 * j] * g.fp[2 * i + 1] - g.fp[2 * i] * g.fp[2 * j + 1];
  g.area = std::max (0.0, 0.5 * s);
  g.volume = g.area * (g.zmax - g.zmin);
  return g;
}

double
intersectionVolume (const BoxGeometry& a, const BoxGeometry& b)
{
  const double dz = std::min (a.zmax, b.zmax) - std::max (a.zmin, b.zmin);
  if (!(dz > 0.0))
    return 0.0;
  if (a.xmin >= b.xmax || b.xmin >= a.xmax || a.ymin >= b.ymax || b.ymin >= a.ymax)
    return 0.0;
  double area;
  if (a.axis_aligned && b.axis_aligned) {
    area = (std::min (a.xmax, b.xmax) - std::max (a.xmin, b.xmin))
           * (std::min (a.ymax, b.ymax) - std::max (a.ymin, b.ymin));
  } else {
    const double dx = a.cx - b.cx, dy = a.cy - b.cy, r = a.radius + b.radius;
    if (dx * dx + dy * dy >= r * r)
      return 0.0;
    area = footprintLess (a, b) ? clipQuads (a, b) : clipQuads (b, a);
  }
  area = std::min (area, std::min (a.area, b.area));
  return area * dz;
}

double
iou (const BoxGeometry& a, const BoxGeometry& b)
{
  const double inter = intersectionVolume (a, b);
  const double uni = a.volume + b.volume - inter;
  if (!(uni > 0.0))
    return 0.0;
  return std::min (1.0, std::max (0.0, inter / uni));
}

} // namespace detail

double
convexIntersectionArea (const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b)
{
  static const char* where = "pcl::dss::convexIntersectionArea";
  for (const auto* poly : {&a, &b})
    for (const auto& p : *poly)
      if (!p.allFinite ())
        DSS_THROW (InvalidInput, where, "non-finite polygon vertex");
  if (a.size () < 3 || b.size () < 3)
    return 0.0;
  // orientation and convexity of the clip polygon (the subject only needs to be convex for the result to be exact)
  auto prepare = [] (const std::vector<Eigen::Vector2d>& p, VectorPoly& out) {
    out.clear ();
    for (const auto& v : p)
      out.push (v.x (), v.y ());
    if (signedArea (out) < 0.0) { // clockwise: reverse
      std::reverse (out.x.begin (), out.x.end ());
      std::reverse (out.y.begin (), out.y.end ());
    }
  };
  VectorPoly pa, pb, tmp;
  prepare (a, pa);
  prepare (b, pb);
  for (const VectorPoly* p : {&pa, &pb}) {
    const int n = p->size ();
    double scale = 0.0;
    for (int i = 0; i < n; ++i)
      scale = std::max (scale, std::max (std::abs (p->x[i]), std::abs (p->y[i])));
    const double tol = 1e-12 * std::max (1.0, scale * scale);
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n, k = (i + 2) % n;
      const double cr = (p->x[j] - p->x[i]) * (p->y[k] - p->y[j]) - (p->y[j] - p->y[i]) * (p->x[k] - p->x[j]);
      if (cr < -tol)
        DSS_THROW (InvalidInput, where, "polygon is not convex");
    }
  }
  return clipArea (pa, tmp, pb.x.data (), pb.y.data (), pb.size ());
}

double
intersectionVolume (const OrientedBox3D& a, const OrientedBox3D& b)
{
  detail::checkBoxForIoU (a, "pcl::dss::intersectionVolume", 0);
  detail::checkBoxForIoU (b, "pcl::dss::intersectionVolume", 1);
  return detail::intersectionVolume (detail::makeGeometry (a), detail::makeGeometry (b));
}

float
iou3d (const OrientedBox3D& a, const OrientedBox3D& b)
{
  detail::checkBoxForIoU (a, "pcl::dss::iou3d", 0);
  detail::checkBoxForIoU (b, "pcl::dss::iou3d", 1);
  return static_cast<float> (detail::iou (detail::makeGeometry (a), detail::makeGeometry (b)));
}

Eigen::MatrixXf
iou3dMatrix (const std::vector<OrientedBox3D>& a, const std::vector<OrientedBox3D>& b, int threads)
{
  const long na = static_cast<long> (a.size ()), nb = static_cast<long> (b.size ());
  std::vector<detail::BoxGeometry> ga (a.size ()), gb (b.size ());
  for (long i = 0; i < na; ++i) {
    detail::checkBoxForIoU (a[i], "pcl::dss::iou3dMatrix (first set)", i);
    ga[i] = detail::makeGeometry (a[i]);
  }
  for (long j = 0; j < nb; ++j) {
    detail::checkBoxForIoU (b[j], "pcl::dss::iou3dMatrix (second set)", j);
    gb[j] = detail::makeGeometry (b[j]);
  }
  Eigen::MatrixXf m (na, nb);
  if (na == 0 || nb == 0)
    return m;
  // bounds of the first set as arrays: the rejection test runs as a branch-free, vectorisable pass over a column
  // (the same comparisons as detail::intersectionVolume, so a rejected pair is exactly one it would give 0 for)
  std::vector<double> x0 (na), x1 (na), y0 (na), y1 (na), z0 (na), z1 (na);
  for (long i = 0; i < na; ++i) {
    x0[i] = ga[i].xmin;
    x1[i] = ga[i].xmax;
    y0[i] = ga[i].ymin;
    y1[i] = ga[i].ymax;
    z0[i] = ga[i].zmin;
    z1[i] = ga[i].zmax;
  }
  const int nt = detail::ompThreads (threads);
  (void)nt;
  // column by column (threads only where there is enough work to pay for them): Eigen's storage is column-major, so
  // each thread writes contiguous memory
#pragma omp parallel num_threads(nt) if (na * nb >= 16384)
  {
    std::vector<int> cand (na);
#pragma omp for schedule(dynamic, 16)
    for (long j = 0; j < nb; ++j) {
      const detail::BoxGeometry& bj = gb[j];
      float* col = m.data () + j * na;
      int nc = 0;
      for (long i = 0; i < na; ++i) {
        const bool overlap = (x0[i] < bj.xmax) & (bj.xmin < x1[i]) & (y0[i] < bj.ymax) & (bj.ymin < y1[i])
                             & (z0[i] < bj.zmax) & (bj.zmin < z1[i]);
        cand[nc] = static_cast<int> (i);
        nc += overlap;
        col[i] = 0.f;
      }
      for (int k = 0; k < nc; ++k)
        col[cand[k]] = static_cast<float> (detail::iou (ga[cand[k]], bj));
    }
  }
  return m;
}

} // namespace dss
} // namespace pcl
