/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/synthetic/ray_caster.h>

#include <pcl/dss/common/error.h>

#include "random.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace pcl {
namespace dss {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity ();

using synth_detail::hash64;
using synth_detail::hashUniform;

// ---- procedural noise (deterministic: integer lattice hashing)
// ------------------------------------------------
float
lattice (std::int64_t x, std::int64_t y, std::int64_t z)
{
  const std::uint64_t k = static_cast<std::uint64_t> (x) * 0x9e3779b97f4a7c15ull
                          ^ static_cast<std::uint64_t> (y) * 0xc2b2ae3d27d4eb4full
                          ^ static_cast<std::uint64_t> (z) * 0x165667b19e3779f9ull;
  return hashUniform (synth_detail::mix64 (k));
}

float
smooth (float t)
{
  return t * t * (3.f - 2.f * t);
}

/** 2D value noise in [0, 1) on the plane (x, y), layer \a z */
float
valueNoise2 (float x, float y, std::int64_t z)
{
  const float fx = std::floor (x), fy = std::floor (y);
  const auto ix = static_cast<std::int64_t> (fx), iy = static_cast<std::int64_t> (fy);
  const float tx = smooth (x - fx), ty = smooth (y - fy);
  const float c00 = lattice (ix, iy, z), c10 = lattice (ix + 1, iy, z), c01 = lattice (ix, iy + 1, z),
              c11 = lattice (ix + 1, iy + 1, z);
  const float a = c00 + (c10 - c00) * tx, b = c01 + (c11 - c01) * tx;
  return a + (b - a) * ty;
}

float
fbm2 (float x, float y, std::int64_t z)
{
  return 0.5f * valueNoise2 (x, y, z) + 0.3f * valueNoise2 (2.03f * x + 5.1f, 2.03f * y + 1.3f, z)
         + 0.2f * valueNoise2 (4.01f * x + 2.9f, 4.01f * y + 8.4f, z);
}

Eigen::Vector3f
mixColor (const Eigen::Vector3f& a, const Eigen::Vector3f& b, float t)
{
  return a + (b - a) * t;
}

// in-plane coordinates of a point on a face with normal n: (horizontal, vertical or second horizontal)
void
planeCoords (const Eigen::Vector3f& p, const Eigen::Vector3f& n, float& a, float& b, bool& horizontal_face)
{
  const Eigen::Vector3f an = n.cwiseAbs ();
  horizontal_face = an.z () >= an.x () && an.z () >= an.y ();
  if (horizontal_face) {
    a = p.x ();
    b = p.y ();
  } else if (an.x () >= an.y ()) {
    a = p.y ();
    b = p.z ();
  } else {
    a = p.x ();
    b = p.z ();
  }
}

} // namespace

// ---------------------------------------------------------------------------------------------------------------
std::pair<Eigen::Vector3f, Eigen::Vector3f>
SceneEntity::localBounds () const
{
  Eigen::Vector3f lo = Eigen::Vector3f::Constant (kInf), hi = Eigen::Vector3f::Constant (-kInf);
  for (const auto& p : primitives) {
    lo = lo.cwiseMin (p.center - p.half_size);
    hi = hi.cwiseMax (p.center + p.half_size);
  }
  return {lo, hi};
}

Eigen::Vector3f
SceneEntity::toRoom (const Eigen::Vector3f& p) const
{
  const float c = std::cos (yaw), s = std::sin (yaw);
  return position + Eigen::Vector3f (c * p.x () - s * p.y (), s * p.x () + c * p.y (), p.z ());
}

bool
rayBoxInterval (const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& lo,
                const Eigen::Vector3f& hi, float& t0, float& t1)
{
  t0 = -kInf;
  t1 = kInf;
  for (int i = 0; i < 3; ++i) {
    if (std::abs (d[i]) < 1e-12f) {
      if (o[i] < lo[i] || o[i] > hi[i])
        return false;
      continue;
    }
    const float inv = 1.f / d[i];
    float a = (lo[i] - o[i]) * inv, b = (hi[i] - o[i]) * inv;
    if (a > b)
      std::swap (a, b);
    t0 = std::max (t0, a);
    t1 = std::min (t1, b);
    if (t0 > t1)
      return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------------------------
void
RayCastScene::setRoom (const Eigen::Vector3f& size, const std::array<int, 6>& face_materials)
{
  if (!size.allFinite () || (size.array () <= 0.f).any ())
    DSS_THROW (InvalidInput, "pcl::dss::RayCastScene::setRoom", "room size must be positive and finite");
  for (int m : face_materials)
    if (m < 0 || m >= static_cast<int> (materials_.size ()))
      DSS_THROW (InvalidInput, "pcl::dss::RayCastScene::setRoom", "unknown material " + std::to_string (m));
  room_size_ = size;
  face_materials_ = face_materials;
  has_room_ = true;
}

int
RayCastScene::addMaterial (const SurfaceMaterial& m)
{
  materials_.push_back (m);
  return static_cast<int> (materials_.size ()) - 1;
}

int
RayCastScene::addEntity (const SceneEntity& e)
{
  if (e.primitives.empty ())
    DSS_THROW (InvalidInput, "pcl::dss::RayCastScene::addEntity", "entity has no primitives");
  if (!e.position.allFinite () || !std::isfinite (e.yaw))
    DSS_THROW (InvalidInput, "pcl::dss::RayCastScene::addEntity", "non-finite pose");
  for (const auto& p : e.primitives) {
    if (!p.center.allFinite () || !p.half_size.allFinite () || (p.half_size.array () <= 0.f).any ())
      DSS_THROW (InvalidInput, "pcl::dss::RayCastScene::addEntity", "primitive with a non-positive size");
    if (p.material < 0 || p.material >= static_cast<int> (materials_.size ()))
      DSS_THROW (InvalidInput, "pcl::dss::RayCastScene::addEntity", "unknown material " + std::to_string (p.material));
  }
  EntityCache c;
  const auto b = e.localBounds ();
  c.lo = b.first;
  c.hi = b.second;
  c.c = std::cos (e.yaw);
  c.s = std::sin (e.yaw);
  c.room_lo = Eigen::Vector3f::Constant (kInf);
  c.room_hi = Eigen::Vector3f::Constant (-kInf);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3f l ((k & 1) ? c.hi.x () : c.lo.x (), (k & 2) ? c.hi.y () : c.lo.y (),
                             (k & 4) ? c.hi.z () : c.lo.z ());
    const Eigen::Vector3f r = e.toRoom (l);
    c.room_lo = c.room_lo.cwiseMin (r);
    c.room_hi = c.room_hi.cwiseMax (r);
  }
  c.room_lo.array () -= 1e-4f;
  c.room_hi.array () += 1e-4f;
  entities_.push_back (e);
  cache_.push_back (c);
  return static_cast<int> (entities_.size ()) - 1;
}

bool
RayCastScene::intersectEntity (int e, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax,
                               RayHit* hit) const
{
  const EntityCache& c = cache_[e];
  const SceneEntity& ent = entities_[e];
  const Eigen::Vector3f p = o - ent.position;
  const Eigen::Vector3f ol (c.c * p.x () + c.s * p.y (), -c.s * p.x () + c.c * p.y (), p.z ());
  const Eigen::Vector3f dl (c.c * d.x () + c.s * d.y (), -c.s * d.x () + c.c * d.y (), d.z ());
  float t0, t1;
  if (!rayBoxInterval (ol, dl, c.lo, c.hi, t0, t1) || t1 <= tmin || t0 >= tmax)
    return false;

  float best = tmax;
  int best_prim = -1;
  Eigen::Vector3f best_n = Eigen::Vector3f::Zero ();
  for (std::size_t k = 0; k < ent.primitives.size (); ++k) {
    const Primitive& pr = ent.primitives[k];
    if (pr.type == PrimitiveType::BOX) {
      // slab test, remembering the entry axis
      float a0 = -kInf, a1 = kInf;
      int axis = -1;
      bool miss = false;
      for (int i = 0; i < 3; ++i) {
        const float lo = pr.center[i] - pr.half_size[i], hi = pr.center[i] + pr.half_size[i];
        if (std::abs (dl[i]) < 1e-12f) {
          if (ol[i] < lo || ol[i] > hi) {
            miss = true;
            break;
          }
          continue;
        }
        const float inv = 1.f / dl[i];
        float a = (lo - ol[i]) * inv, b = (hi - ol[i]) * inv;
        if (a > b)
          std::swap (a, b);
        if (a > a0) {
          a0 = a;
          axis = i;
        }
        a1 = std::min (a1, b);
        if (a0 > a1) {
          miss = true;
          break;
        }
      }
      if (miss || axis < 0 || !(a0 > tmin) || !(a0 < best))
        continue;
      best = a0;
      best_prim = static_cast<int> (k);
      best_n = Eigen::Vector3f::Zero ();
      best_n[axis] = dl[axis] > 0.f ? -1.f : 1.f;
    } else {
      const float rx = pr.half_size.x (), ry = pr.half_size.y ();
      const float ox = (ol.x () - pr.center.x ()) / rx, oy = (ol.y () - pr.center.y ()) / ry;
      const float dx = dl.x () / rx, dy = dl.y () / ry;
      const float A = dx * dx + dy * dy, B = 2.f * (ox * dx + oy * dy), C = ox * ox + oy * oy - 1.f;
      float s0, s1;
      if (A < 1e-12f) {
        if (C > 0.f)
          continue;
        s0 = -kInf;
        s1 = kInf;
      } else {
        const float disc = B * B - 4.f * A * C;
        if (disc < 0.f)
          continue;
        const float sq = std::sqrt (disc);
        s0 = (-B - sq) / (2.f * A);
        s1 = (-B + sq) / (2.f * A);
      }
      float z0, z1;
      const float zlo = pr.center.z () - pr.half_size.z (), zhi = pr.center.z () + pr.half_size.z ();
      if (std::abs (dl.z ()) < 1e-12f) {
        if (ol.z () < zlo || ol.z () > zhi)
          continue;
        z0 = -kInf;
        z1 = kInf;
      } else {
        z0 = (zlo - ol.z ()) / dl.z ();
        z1 = (zhi - ol.z ()) / dl.z ();
        if (z0 > z1)
          std::swap (z0, z1);
      }
      const float enter = std::max (s0, z0), leave = std::min (s1, z1);
      if (enter > leave || !(enter > tmin) || !(enter < best))
        continue;
      best = enter;
      best_prim = static_cast<int> (k);
      if (s0 >= z0) {
        const float hx = ox + enter * dx, hy = oy + enter * dy;
        best_n = Eigen::Vector3f (hx / rx, hy / ry, 0.f).normalized ();
      } else
        best_n = Eigen::Vector3f (0.f, 0.f, dl.z () > 0.f ? -1.f : 1.f);
    }
  }
  if (best_prim < 0)
    return false;
  if (hit) {
    hit->t = best;
    hit->entity = e;
    hit->material = ent.primitives[best_prim].material;
    hit->local_point = ol + best * dl;
    // local -> room: rotate by +yaw
    hit->normal
        = Eigen::Vector3f (c.c * best_n.x () - c.s * best_n.y (), c.s * best_n.x () + c.c * best_n.y (), best_n.z ());
  }
  return true;
}

bool
RayCastScene::intersectShell (const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax,
                              RayHit& hit) const
{
  float best = kInf;
  int face = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs (d[i]) < 1e-12f)
      continue;
    const float plane = d[i] > 0.f ? room_size_[i] : 0.f;
    const float t = (plane - o[i]) / d[i];
    if (t > tmin && t < best) {
      best = t;
      // faces: 0 floor, 1 ceiling, 2 x=0, 3 x=max, 4 y=0, 5 y=max
      face = i == 2 ? (d[i] > 0.f ? 1 : 0) : (i == 0 ? (d[i] > 0.f ? 3 : 2) : (d[i] > 0.f ? 5 : 4));
    }
  }
  if (face < 0 || !(best < tmax))
    return false;
  const int axis = face < 2 ? 2 : (face < 4 ? 0 : 1);
  hit.t = best;
  hit.entity = -1 - face;
  hit.material = face_materials_[face];
  hit.local_point = o + best * d;
  hit.normal = Eigen::Vector3f::Zero ();
  hit.normal[axis] = d[axis] > 0.f ? -1.f : 1.f;
  return true;
}

bool
RayCastScene::intersect (const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax, RayHit& hit) const
{
  bool found = false;
  float best = tmax;
  for (int e = 0; e < static_cast<int> (entities_.size ()); ++e)
    if (intersectEntity (e, o, d, tmin, best, &hit)) {
      best = hit.t;
      found = true;
    }
  if (has_room_) {
    RayHit h;
    if (intersectShell (o, d, tmin, best, h)) {
      hit = h;
      found = true;
    }
  }
  return found;
}

bool
RayCastScene::occluded (const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax,
                        bool with_shell) const
{
  // the segment's bounds reject most entities before any transform
  const Eigen::Vector3f a = o + tmin * d, b = o + (std::isfinite (tmax) ? tmax : 1e4f) * d;
  const Eigen::Vector3f slo = a.cwiseMin (b), shi = a.cwiseMax (b);
  for (int e = 0; e < static_cast<int> (entities_.size ()); ++e) {
    const EntityCache& c = cache_[e];
    if ((c.room_lo.array () > shi.array ()).any () || (c.room_hi.array () < slo.array ()).any ())
      continue;
    if (intersectEntity (e, o, d, tmin, tmax, nullptr))
      return true;
  }
  if (with_shell && has_room_) {
    RayHit h;
    return intersectShell (o, d, tmin, tmax, h);
  }
  return false;
}

// ---------------------------------------------------------------------------------------------------------------
Eigen::Vector3f
RayCastScene::textureColor (int m, const Eigen::Vector3f& p, const Eigen::Vector3f& n) const
{
  const SurfaceMaterial& mat = materials_[m];
  const float sc = std::max (mat.texture_scale, 1e-3f);
  float a, b;
  bool horizontal;
  planeCoords (p, n, a, b, horizontal);
  const std::int64_t layer = m;
  switch (mat.texture) {
  case TextureType::PLAIN:
    return mat.albedo * (0.95f + 0.1f * valueNoise2 (a * 6.f, b * 6.f, layer));
  case TextureType::NOISE:
    return mixColor (mat.albedo, mat.albedo2, fbm2 (a / sc, b / sc, layer));
  case TextureType::WOOD: {
    // grain runs along the first in-plane axis; rings vary across it
    const float w = b / sc + 1.5f * valueNoise2 (a * 1.3f / sc, b * 0.3f / sc, layer);
    const float ring = 0.5f + 0.5f * std::sin (6.2831853f * w);
    const float fine = valueNoise2 (a * 2.f, b * 60.f, layer);
    return mixColor (mat.albedo, mat.albedo2, 0.35f * ring * ring + 0.3f * fine);
  }
  case TextureType::PLANKS: {
    const float ub = b / sc;
    const float row = std::floor (ub);
    const auto irow = static_cast<std::int64_t> (row);
    const float len = 8.f * sc; // board length
    const float ua = a / len + lattice (irow, 3, layer);
    const float col = std::floor (ua);
    const float fb = ub - row, fa = ua - col;
    if (fb < 0.03f || fa < 0.004f)
      return mat.albedo2 * 0.6f;
    const float tone = lattice (irow, static_cast<std::int64_t> (col), layer);
    const float grain = valueNoise2 (a * 3.f, b * 90.f, layer);
    return mixColor (mat.albedo * (0.8f + 0.4f * tone), mat.albedo2, 0.45f * grain);
  }
  case TextureType::TILES: {
    const float ua = a / sc, ub = b / sc;
    const float fa = ua - std::floor (ua), fb = ub - std::floor (ub);
    const float grout = 0.035f;
    if (fa < grout || fb < grout)
      return mat.albedo2;
    const float v
        = lattice (static_cast<std::int64_t> (std::floor (ua)), static_cast<std::int64_t> (std::floor (ub)), m);
    return mat.albedo * (0.9f + 0.2f * v) * (0.96f + 0.08f * valueNoise2 (a * 9.f, b * 9.f, layer));
  }
  case TextureType::FABRIC: {
    const float weave = 0.5f + 0.25f * (std::sin (a * 900.f) + std::sin (b * 900.f));
    return mixColor (mat.albedo, mat.albedo2, 0.35f * fbm2 (a * 7.f, b * 7.f, layer) + 0.12f * weave);
  }
  case TextureType::STRIPES: {
    // book spines: bands of random width and colour along the horizontal in-plane axis
    const float u = (horizontal ? b : a) / sc;
    const auto band = static_cast<std::int64_t> (std::floor (u));
    const float r = lattice (band, 11, m), g = lattice (band, 23, m), bl = lattice (band, 37, m);
    const Eigen::Vector3f c (0.1f + 0.75f * r * r, 0.1f + 0.6f * g * g, 0.1f + 0.6f * bl * bl);
    const float frac = u - std::floor (u);
    const float edge = (frac < 0.06f || frac > 0.94f) ? 0.5f : 1.f;
    return mixColor (c, mat.albedo, 0.25f) * edge;
  }
  case TextureType::PANELS:
  case TextureType::DOORS: {
    const bool vertical_gaps = mat.texture == TextureType::DOORS;
    const float u = (horizontal || vertical_gaps ? a : b) / sc;
    const float frac = u - std::floor (u);
    if (frac < 0.025f)
      return mat.albedo2;
    return mat.albedo * (0.95f + 0.1f * valueNoise2 (a * 5.f, b * 5.f, layer));
  }
  }
  return mat.albedo;
}

Eigen::Vector3f
RayCastScene::shade (const RayHit& hit, const Eigen::Vector3f& P, const Eigen::Vector3f& view_dir,
                     const RayCastOptions& options) const
{
  const SurfaceMaterial& mat = materials_[hit.material];
  // the normal in the entity frame, for the texture lookup
  Eigen::Vector3f nl = hit.normal;
  if (hit.entity >= 0) {
    const EntityCache& c = cache_[hit.entity];
    nl = Eigen::Vector3f (c.c * hit.normal.x () + c.s * hit.normal.y (), -c.s * hit.normal.x () + c.c * hit.normal.y (),
                          hit.normal.z ());
  }
  const Eigen::Vector3f albedo = textureColor (hit.material, hit.local_point, nl);
  const Eigen::Vector3f& n = hit.normal;
  const Eigen::Vector3f v = -view_dir.normalized ();
  // hemispherical ambient: a little more light on faces looking up (bounce from the ceiling lights)
  Eigen::Vector3f rad = albedo * (options.ambient * (0.8f + 0.2f * n.z ()));
  for (const auto& L : options.lights) {
    Eigen::Vector3f l = L.position - P;
    const float dist2 = l.squaredNorm ();
    const float dist = std::sqrt (dist2);
    l /= dist;
    const float ndl = n.dot (l);
    if (ndl <= 0.f)
      continue;
    if (L.cast_shadows && occluded (P + 2e-3f * n, L.position - P, 1e-4f, 1.f - 1e-3f))
      continue;
    const Eigen::Vector3f irr = L.color / (1.f + dist2);
    rad += albedo.cwiseProduct (irr) * ndl;
    if (mat.specular > 0.f) {
      const Eigen::Vector3f h = (l + v).normalized ();
      const float nh = std::max (0.f, n.dot (h));
      const float n2 = nh * nh, n4 = n2 * n2, n8 = n4 * n4, n16 = n8 * n8, n32 = n16 * n16;
      rad += irr * (mat.specular * n32 * n16); // nh^48
    }
  }
  rad += albedo * mat.emission;
  return rad;
}

void
RayCastScene::render (const CameraModel& camera, const Eigen::Matrix3f& R, const Eigen::Vector3f& position,
                      const RayCastOptions& options, RenderBuffers& out) const
{
  if (!camera.isValid ())
    DSS_THROW (InvalidInput, "pcl::dss::RayCastScene::render", "invalid camera");
  const int W = camera.width, H = camera.height;
  const std::size_t N = static_cast<std::size_t> (W) * H;
  out.width = W;
  out.height = H;
  out.depth.assign (N, 0.f);
  out.cos_incidence.assign (N, 0.f);
  out.entity.assign (N, std::numeric_limits<std::int32_t>::min ());
  out.material.assign (N, -1);
  out.projector_shadow.assign (N, 0);
  if (options.shading)
    out.color.assign (3 * N, 0.f);
  else
    out.color.clear ();
  const std::size_t ne = entities_.size ();
  out.coverage.assign (ne, 0);
  out.first_hits.assign (ne, 0);

  // screen rectangle of each entity (projected corners of its local bounds; whole image if a corner is
  // behind)
  const Eigen::Matrix3f Rt = R.transpose ();
  std::vector<std::array<int, 4>> rect (ne); // u0, u1, v0, v1 (inclusive)
  for (std::size_t e = 0; e < ne; ++e) {
    const EntityCache& c = cache_[e];
    float u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
    bool behind = false;
    for (int k = 0; k < 8 && !behind; ++k) {
      const Eigen::Vector3f l ((k & 1) ? c.hi.x () : c.lo.x (), (k & 2) ? c.hi.y () : c.lo.y (),
                               (k & 4) ? c.hi.z () : c.lo.z ());
      const Eigen::Vector3f pc = Rt * (entities_[e].toRoom (l) - position);
      if (pc.z () < 1e-3f) {
        behind = true;
        break;
      }
      const Eigen::Vector2f uv = camera.project (pc);
      u0 = std::min (u0, uv.x ());
      u1 = std::max (u1, uv.x ());
      v0 = std::min (v0, uv.y ());
      v1 = std::max (v1, uv.y ());
    }
    if (behind)
      rect[e] = {0, W - 1, 0, H - 1};
    else {
      auto clampi = [] (float x, int lo, int hi) {
        return static_cast<int> (std::max (static_cast<float> (lo), std::min (static_cast<float> (hi), x)));
      };
      rect[e] = {clampi (std::floor (u0) - 1.f, -1, W), clampi (std::ceil (u1) + 1.f, -1, W),
                 clampi (std::floor (v0) - 1.f, -1, H), clampi (std::ceil (v1) + 1.f, -1, H)};
    }
  }

  std::vector<int> row_active, active;
  row_active.reserve (ne);
  active.reserve (ne);
  for (int v = 0; v < H; ++v) {
    row_active.clear ();
    for (std::size_t e = 0; e < ne; ++e)
      if (rect[e][2] <= v && v <= rect[e][3] && rect[e][0] <= rect[e][1])
        row_active.push_back (static_cast<int> (e));
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t> (v) * W + u;
      const Eigen::Vector3f dc ((u + camera.pixel_offset - camera.cx) / camera.fx,
                                (v + camera.pixel_offset - camera.cy) / camera.fy, 1.f);
      const Eigen::Vector3f d = R * dc;
      RayHit hit, h;
      bool found = false;
      float best = kInf;
      for (int ei : row_active) {
        if (u < rect[ei][0] || u > rect[ei][1])
          continue;
        if (options.count_coverage) {
          if (intersectEntity (ei, position, d, 0.f, kInf, &h)) {
            ++out.coverage[ei];
            if (h.t < best) {
              best = h.t;
              hit = h;
              found = true;
            }
          }
        } else if (intersectEntity (ei, position, d, 0.f, best, &h)) {
          best = h.t;
          hit = h;
          found = true;
        }
      }
      if (has_room_ && intersectShell (position, d, 0.f, best, h)) {
        hit = h;
        found = true;
      }
      if (!found)
        continue;
      if (hit.entity >= 0)
        ++out.first_hits[hit.entity];
      out.depth[i] = hit.t; // dc.z == 1, so t is the camera z
      out.entity[i] = hit.entity;
      out.material[i] = static_cast<std::int16_t> (hit.material);
      out.cos_incidence[i] = std::abs (hit.normal.dot (d)) / d.norm ();
      if (options.shading) {
        const Eigen::Vector3f P = position + hit.t * d;
        const Eigen::Vector3f c = shade (hit, P, d, options);
        out.color[3 * i] = c.x ();
        out.color[3 * i + 1] = c.y ();
        out.color[3 * i + 2] = c.z ();
      }
    }
  }

  // projector shadow in image space: with the projector at x = b in the camera frame, a point of pixel u and
  // depth z lands on projector column u - fx b / z; it is hidden from the projector if a pixel on the
  // projector's side of it (same row: rows are epipolar lines) lands on a column at or beyond it, i.e. is
  // nearer along the same projector ray
  const float b = options.projector_baseline;
  if (b != 0.f) {
    const float fb = camera.fx * b, tol = 0.3f;
    for (int v = 0; v < H; ++v) {
      float extreme = b > 0.f ? kInf : -kInf;
      for (int k = 0; k < W; ++k) {
        const int u = b > 0.f ? W - 1 - k : k;
        const std::size_t i = static_cast<std::size_t> (v) * W + u;
        const float z = out.depth[i];
        if (!(z > 0.f))
          continue;
        const float up = static_cast<float> (u) - fb / z;
        if (b > 0.f) {
          if (up > extreme + tol)
            out.projector_shadow[i] = 1;
          extreme = std::min (extreme, up);
        } else {
          if (up < extreme - tol)
            out.projector_shadow[i] = 1;
          extreme = std::max (extreme, up);
        }
      }
    }
  }
}

} // namespace dss
} // namespace pcl
