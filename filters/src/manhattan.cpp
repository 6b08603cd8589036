/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/filters/manhattan.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace pcl {
namespace dss {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kDeg = static_cast<float> (kPi / 180.0);

struct Support
{
  int h = 0, v = 0;
};

/** Unit normals as three coordinate arrays, so that the support counts over them vectorise. */
struct NormalArrays
{
  std::vector<float> x, y, z;

  /** Every \a stride-th normal of \a n (stride 1: all of them), \a count of them. */
  NormalArrays (const std::vector<Eigen::Vector3f>& n, std::size_t count, double stride = 1.0)
  {
    x.reserve (count);
    y.reserve (count);
    z.reserve (count);
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3f& m = n[static_cast<std::size_t> (i * stride)];
      x.push_back (m.x ());
      y.push_back (m.y ());
      z.push_back (m.z ());
    }
  }
};

Support
countSupport (const NormalArrays& n, const Eigen::Vector3f& u, float inlier_deg)
{
  const float cos_h = std::cos (inlier_deg * kDeg), sin_v = std::sin (inlier_deg * kDeg);
  const float u0 = u.x (), u1 = u.y (), u2 = u.z ();
  const float *x = n.x.data (), *y = n.y.data (), *z = n.z.data ();
  int h = 0, v = 0;
  for (std::size_t i = 0; i < n.x.size (); ++i) {
    // summed as Eigen's Vector3f::dot sums, m0 u0 + (m1 u1 + m2 u2), so the counts are those of m.dot (u)
    const float c = std::abs (x[i] * u0 + (y[i] * u1 + z[i] * u2));
    h += c > cos_h;
    v += c < sin_v;
  }
  return {h, v};
}

float
score (const NormalArrays& n, const Eigen::Vector3f& u, float inlier_deg, float wall_weight)
{
  const Support s = countSupport (n, u, inlier_deg);
  return static_cast<float> (s.h) + wall_weight * static_cast<float> (s.v);
}

} // namespace

namespace {

/** The best-scoring direction offered so far (the first of equal scores). */
struct BestDirection
{
  Eigen::Vector3f dir;
  float value;

  void
  offer (const Eigen::Vector3f& u, float s)
  {
    if (s > value) {
      value = s;
      dir = u;
    }
  }
};

/** Coarse grid over the cap of half-angle \a max_tilt (radians) around \a prior in steps of \a cstep, the prior
 * itself first (so that ties keep it): the direction of the best score. */
Eigen::Vector3f
coarseSearch (const NormalArrays& grid, const Eigen::Vector3f& prior, float max_tilt, float cstep,
              const UpEstimationParams& params)
{
  const float w = params.wall_weight;
  const Eigen::Vector3f a = prior.unitOrthogonal ();
  const Eigen::Vector3f b = prior.cross (a);
  BestDirection best{prior, score (grid, prior, params.coarse_inlier_deg, w)};
  for (float theta = cstep; theta <= max_tilt + 1e-6f; theta += cstep) {
    const int nphi = std::max (6, static_cast<int> (std::ceil (2.0 * kPi * std::sin (theta) / cstep)));
    for (int k = 0; k < nphi; ++k) {
      const float phi = static_cast<float> (2.0 * kPi * k / nphi);
      const Eigen::Vector3f u = std::cos (theta) * prior + std::sin (theta) * (std::cos (phi) * a + std::sin (phi) * b);
      best.offer (u, score (grid, u, params.coarse_inlier_deg, w));
    }
  }
  return best.dir;
}

/** Fine grid (steps of params.fine_step_deg) over +-\a cstep around \a c: the direction of the best score. */
Eigen::Vector3f
fineSearch (const NormalArrays& grid, const Eigen::Vector3f& c, float cstep, const UpEstimationParams& params)
{
  const float w = params.wall_weight;
  const float fstep = std::max (0.05f, params.fine_step_deg) * kDeg;
  const int K = static_cast<int> (std::ceil (cstep / fstep));
  const Eigen::Vector3f ca = c.unitOrthogonal ();
  const Eigen::Vector3f cb = c.cross (ca);
  BestDirection best{c, -1.f};
  for (int i = -K; i <= K; ++i)
    for (int j = -K; j <= K; ++j) {
      const Eigen::Vector3f u = (c + std::tan (i * fstep) * ca + std::tan (j * fstep) * cb).normalized ();
      best.offer (u, score (grid, u, params.fine_inlier_deg, w));
    }
  return best.dir;
}

/** Rounds of the weighted least-squares refinement on \a all normals from \a u; \a constrained is false when only
 * one direction is pinned down. */
Eigen::Vector3f
refineUp (const std::vector<Eigen::Vector3f>& all, Eigen::Vector3f u, const Eigen::Vector3f& prior,
          const UpEstimationParams& params, bool& constrained)
{
  const float w = params.wall_weight;
  constrained = true;
  const float cos_h = std::cos (params.fine_inlier_deg * kDeg), sin_v = std::sin (params.fine_inlier_deg * kDeg);
  for (int it = 0; it < std::max (1, params.refine_iterations); ++it) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero ();
    int nh = 0, nv = 0;
    for (const auto& n : all) {
      const float c = std::abs (n.dot (u));
      const Eigen::Vector3d nd = n.cast<double> ();
      if (c > cos_h) {
        M += Eigen::Matrix3d::Identity () - nd * nd.transpose ();
        ++nh;
      } else if (c < sin_v) {
        M += static_cast<double> (w) * nd * nd.transpose ();
        ++nv;
      }
    }
    if (nh + nv == 0) {
      constrained = false;
      break;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es (M);
    const Eigen::Vector3d ev = es.eigenvalues ();
    const Eigen::Matrix3d V = es.eigenvectors ();
    if (!(ev (1) > 0.0) || ev (0) / ev (1) > params.degenerate_ratio) {
      // Only one direction is pinned (the eigenvector of the largest eigenvalue, e.g. one wall's normal): take the
      // vector of the free plane closest to the prior.
      const Eigen::Vector3f e2 = V.col (2).cast<float> ();
      Eigen::Vector3f p = prior - prior.dot (e2) * e2;
      if (p.norm () < 1e-6f)
        p = u - u.dot (e2) * e2;
      if (p.norm () < 1e-6f)
        break;
      u = p.normalized ();
      constrained = false;
    } else {
      u = V.col (0).cast<float> ().normalized ();
      constrained = true;
    }
    if (u.dot (prior) < 0.f)
      u = -u;
  }
  return u;
}

} // namespace

UpEstimate
estimateUpDirection (const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3f& prior_in,
                     const UpEstimationParams& params)
{
  UpEstimate out;
  Eigen::Vector3f prior = prior_in;
  if (!prior.allFinite () || prior.norm () < 1e-12f)
    prior = Eigen::Vector3f::UnitZ ();
  prior.normalize ();
  out.up = prior;

  std::vector<Eigen::Vector3f> all;
  all.reserve (normals.size ());
  for (const auto& n : normals) {
    if (!n.allFinite ())
      continue;
    const float len = n.norm ();
    if (!(len > 1e-6f))
      continue;
    all.push_back (n / len);
  }
  out.num_normals = static_cast<int> (all.size ());
  if (all.empty ())
    return out;

  // Evenly strided subset for the grid searches.
  const std::size_t cap = static_cast<std::size_t> (std::max (1, params.max_normals));
  const NormalArrays grid = all.size () > cap
                                ? NormalArrays (all, cap, static_cast<double> (all.size ()) / static_cast<double> (cap))
                                : NormalArrays (all, all.size ());

  const float max_tilt = std::clamp (params.max_tilt_deg, 0.f, 90.f) * kDeg;
  const float cstep = std::max (0.1f, params.coarse_step_deg) * kDeg;

  const Eigen::Vector3f coarse = coarseSearch (grid, prior, max_tilt, cstep, params);
  const Eigen::Vector3f best = fineSearch (grid, coarse, cstep, params);
  bool constrained = true;
  Eigen::Vector3f u = refineUp (all, best, prior, params, constrained);
  if (u.dot (prior) < 0.f)
    u = -u;
  out.up = u;
  out.constrained = constrained;
  const Support s = countSupport (NormalArrays (all, all.size ()), u, params.fine_inlier_deg);
  out.horizontal_support = s.h;
  out.vertical_support = s.v;
  return out;
}

Eigen::Vector3f
refineUpFromPlanes (const std::vector<Eigen::Vector3f>& plane_normals, const std::vector<float>& weights,
                    const Eigen::Vector3f& up_in, float inlier_deg, bool* constrained)
{
  if (constrained)
    *constrained = false;
  if (!up_in.allFinite () || up_in.norm () < 1e-12f)
    return up_in;
  const Eigen::Vector3f up = up_in.normalized ();
  const float cos_h = std::cos (inlier_deg * kDeg), sin_v = std::sin (inlier_deg * kDeg);
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero ();
  double total = 0.0;
  for (std::size_t i = 0; i < plane_normals.size (); ++i) {
    const double w = i < weights.size () ? static_cast<double> (weights[i]) : 1.0;
    const Eigen::Vector3f& n0 = plane_normals[i];
    if (!n0.allFinite () || n0.norm () < 1e-6f || !(w > 0.0) || !std::isfinite (w))
      continue;
    const Eigen::Vector3f n = n0.normalized ();
    const float c = std::abs (n.dot (up));
    const Eigen::Vector3d nd = n.cast<double> ();
    if (c > cos_h)
      M += w * (Eigen::Matrix3d::Identity () - nd * nd.transpose ());
    else if (c < sin_v)
      M += w * nd * nd.transpose ();
    else
      continue;
    total += w;
  }
  if (!(total > 0.0))
    return up;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es (M);
  const Eigen::Vector3d ev = es.eigenvalues ();
  // a direction is free when the second smallest eigenvalue is tiny against the total weight
  if (!(ev (1) > 1e-3 * total))
    return up;
  Eigen::Vector3f u = es.eigenvectors ().col (0).cast<float> ().normalized ();
  if (u.dot (up) < 0.f)
    u = -u;
  if (constrained)
    *constrained = true;
  return u;
}

float
refineYawFromPlanes (const std::vector<Eigen::Vector3f>& plane_normals, const std::vector<float>& weights, float yaw,
                     float window_deg, int* used)
{
  const double q = kPi / 2.0;
  double C = 0.0, S = 0.0;
  int n_used = 0;
  for (std::size_t i = 0; i < plane_normals.size (); ++i) {
    const double w = i < weights.size () ? static_cast<double> (weights[i]) : 1.0;
    const Eigen::Vector3f& n = plane_normals[i];
    if (!n.allFinite () || !(w > 0.0) || !std::isfinite (w) || n.head<2> ().norm () < 1e-6f)
      continue;
    const double psi = std::atan2 (static_cast<double> (n.y ()), static_cast<double> (n.x ()));
    double d = std::fmod (psi - yaw + q / 2.0, q);
    if (d < 0.0)
      d += q;
    d -= q / 2.0;
    if (std::abs (d) > window_deg * kPi / 180.0)
      continue;
    C += w * std::cos (4.0 * d);
    S += w * std::sin (4.0 * d);
    ++n_used;
  }
  if (used)
    *used = n_used;
  if (n_used == 0)
    return wrapYawQuarter (yaw);
  return wrapYawQuarter (static_cast<float> (yaw + std::atan2 (S, C) / 4.0));
}

Eigen::Matrix3f
tiltRotationFromUp (const Eigen::Vector3f& up)
{
  if (!up.allFinite () || up.norm () < 1e-12f)
    return Eigen::Matrix3f::Identity ();
  const Eigen::Vector3d u = up.cast<double> ().normalized ();
  return Eigen::Quaterniond::FromTwoVectors (u, Eigen::Vector3d::UnitZ ()).toRotationMatrix ().cast<float> ();
}

Eigen::Vector3f
upFromRtilt (const Eigen::Matrix3f& Rtilt)
{
  return Rtilt.transpose () * Eigen::Vector3f::UnitZ ();
}

float
tiltAngleBetween (const Eigen::Matrix3f& Ra, const Eigen::Matrix3f& Rb)
{
  const Eigen::Vector3d ua = upFromRtilt (Ra).cast<double> ();
  const Eigen::Vector3d ub = upFromRtilt (Rb).cast<double> ();
  return static_cast<float> (std::atan2 (ua.cross (ub).norm (), ua.dot (ub)));
}

float
rotationAngleBetween (const Eigen::Matrix3f& Ra, const Eigen::Matrix3f& Rb)
{
  const Eigen::Matrix3d R = Ra.cast<double> () * Rb.cast<double> ().transpose ();
  // angle from the quaternion of the (nearly orthonormal) relative rotation: accurate for small angles
  const Eigen::Quaterniond q (R);
  const double s = q.vec ().norm ();
  return static_cast<float> (2.0 * std::atan2 (s, std::abs (q.w ())));
}

float
wrapYawQuarter (float yaw)
{
  if (!std::isfinite (yaw))
    return yaw;
  const double q = kPi / 2.0;
  double r = std::fmod (static_cast<double> (yaw) + q / 2.0, q);
  if (r < 0.0)
    r += q;
  r -= q / 2.0;
  float f = static_cast<float> (r);
  if (f >= static_cast<float> (q / 2.0))
    f -= static_cast<float> (q);
  if (f < static_cast<float> (-q / 2.0))
    f = static_cast<float> (-q / 2.0);
  return f;
}

float
yawDifferenceMod90 (float a, float b)
{
  return std::abs (wrapYawQuarter (a - b));
}

YawEstimate
estimateRoomYaw (const std::vector<Eigen::Vector3f>& normals, const YawEstimationParams& params,
                 const std::vector<float>* weights)
{
  if (weights && weights->size () != normals.size ())
    weights = nullptr;
  YawEstimate out;
  const double q = kPi / 2.0;
  const double bin = std::clamp (static_cast<double> (params.bin_deg), 0.05, 45.0) * kPi / 180.0;
  const int nb = std::max (1, static_cast<int> (std::lround (q / bin)));
  const double binw = q / nb;
  std::vector<double> angles, wts;
  angles.reserve (normals.size ());
  wts.reserve (normals.size ());
  std::vector<double> hist (static_cast<std::size_t> (nb), 0.0);
  for (std::size_t ni = 0; ni < normals.size (); ++ni) {
    const Eigen::Vector3f& n = normals[ni];
    const double w = weights ? static_cast<double> ((*weights)[ni]) : 1.0;
    if (!(w > 0.0) || !std::isfinite (w))
      continue;
    if (!n.allFinite ())
      continue;
    const float len = n.norm ();
    if (!(len > 1e-6f))
      continue;
    const Eigen::Vector3f m = n / len;
    if (!(std::abs (m.z ()) < params.max_normal_z))
      continue;
    double psi = std::fmod (std::atan2 (static_cast<double> (m.y ()), static_cast<double> (m.x ())), q);
    if (psi < 0.0)
      psi += q;
    int bi = static_cast<int> (psi / binw);
    bi = std::clamp (bi, 0, nb - 1);
    hist[static_cast<std::size_t> (bi)] += w;
    angles.push_back (psi);
    wts.push_back (w);
  }
  out.num_wall_normals = static_cast<int> (angles.size ());
  if (angles.empty ())
    return out;

  // circular triangular smoothing
  const int sw = std::max (0, params.smooth_bins);
  int peak = 0;
  double peak_val = -1.0;
  for (int i = 0; i < nb; ++i) {
    double s = 0.0;
    for (int k = -sw; k <= sw; ++k)
      s += (sw + 1 - std::abs (k)) * hist[static_cast<std::size_t> (((i + k) % nb + nb) % nb)];
    if (s > peak_val) {
      peak_val = s;
      peak = i;
    }
  }
  double psi0 = (peak + 0.5) * binw;
  const double win = std::max (0.1, static_cast<double> (params.refine_window_deg)) * kPi / 180.0;
  int support = 0;
  for (int it = 0; it < 3; ++it) {
    double C = 0.0, S = 0.0;
    support = 0;
    for (std::size_t ai = 0; ai < angles.size (); ++ai) {
      double d = std::fmod (angles[ai] - psi0 + q / 2.0, q);
      if (d < 0.0)
        d += q;
      d -= q / 2.0;
      if (std::abs (d) > win)
        continue;
      C += wts[ai] * std::cos (4.0 * d);
      S += wts[ai] * std::sin (4.0 * d);
      ++support;
    }
    if (support == 0)
      break;
    psi0 += std::atan2 (S, C) / 4.0;
  }
  out.yaw = wrapYawQuarter (static_cast<float> (psi0));
  out.support = support;
  out.confidence = static_cast<float> (support) / static_cast<float> (angles.size ());
  out.valid = support >= params.min_support;
  return out;
}

bool
findLowestLevel (const std::vector<float>& heights_in, float& level, const LevelParams& params)
{
  std::vector<float> h;
  h.reserve (heights_in.size ());
  for (const float x : heights_in)
    if (std::isfinite (x))
      h.push_back (x);
  if (h.empty ())
    return false;
  const auto mm = std::minmax_element (h.begin (), h.end ());
  const double lo = *mm.first, hi = *mm.second;
  double bin = std::max (1e-4, static_cast<double> (params.bin));
  const double max_bins = 200000.0;
  if ((hi - lo) / bin > max_bins)
    bin = (hi - lo) / max_bins;
  const int nb = static_cast<int> ((hi - lo) / bin) + 1;
  std::vector<int> hist (static_cast<std::size_t> (nb), 0);
  for (const float x : h)
    ++hist[static_cast<std::size_t> (std::clamp (static_cast<int> ((x - lo) / bin), 0, nb - 1))];
  const double thr = std::max (static_cast<double> (std::max (1, params.min_count)),
                               static_cast<double> (params.min_fraction) * static_cast<double> (h.size ()));
  auto at = [&] (int i) { return (i < 0 || i >= nb) ? 0 : hist[static_cast<std::size_t> (i)]; };
  int found = -1;
  for (int i = 0; i < nb; ++i) {
    if (at (i - 1) + at (i) + at (i + 1) >= thr) {
      found = i;
      break;
    }
  }
  if (found < 0)
    return false;
  // climb to the local peak of the level
  while (found + 1 < nb && at (found + 1) > at (found))
    ++found;
  const double centre = lo + (found + 0.5) * bin;
  std::vector<float> near;
  for (const float x : h)
    if (std::abs (x - centre) <= 1.5 * bin)
      near.push_back (x);
  if (near.empty ()) {
    level = static_cast<float> (centre);
    return true;
  }
  auto mid = near.begin () + static_cast<std::ptrdiff_t> (near.size () / 2);
  std::nth_element (near.begin (), mid, near.end ());
  level = *mid;
  return true;
}

} // namespace dss
} // namespace pcl
