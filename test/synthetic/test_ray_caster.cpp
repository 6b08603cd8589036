/*
 * pcl_dss: tests of pcl/dss/synthetic/ray_caster.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/synthetic/ray_caster.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "dss_test_utils.h"

#include <cmath>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {

// ---- independent reference: point-in-solid tests and ray marching
// -------------------------------------------
bool
insidePrimitive (const Primitive& p, const Eigen::Vector3f& l, float grow = 0.f)
{
  const Eigen::Vector3f d = l - p.center;
  if (std::abs (d.z ()) > p.half_size.z () + grow)
    return false;
  if (p.type == PrimitiveType::BOX)
    return std::abs (d.x ()) <= p.half_size.x () + grow && std::abs (d.y ()) <= p.half_size.y () + grow;
  const float rx = p.half_size.x () + grow, ry = p.half_size.y () + grow;
  return (d.x () / rx) * (d.x () / rx) + (d.y () / ry) * (d.y () / ry) <= 1.f;
}

Eigen::Vector3f
toLocal (const SceneEntity& e, const Eigen::Vector3f& p)
{
  const float c = std::cos (e.yaw), s = std::sin (e.yaw);
  const Eigen::Vector3f q = p - e.position;
  return {c * q.x () + s * q.y (), -s * q.x () + c * q.y (), q.z ()};
}

bool
insideEntity (const SceneEntity& e, const Eigen::Vector3f& p, float grow = 0.f)
{
  const Eigen::Vector3f l = toLocal (e, p);
  for (const auto& pr : e.primitives)
    if (insidePrimitive (pr, l, grow))
      return true;
  return false;
}

/** first t (step dt) at which o + t d lies inside any entity; inf if none before tmax */
float
march (const RayCastScene& s, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmax, float dt, int& which)
{
  for (float t = dt; t < tmax; t += dt) {
    const Eigen::Vector3f p = o + t * d;
    for (std::size_t e = 0; e < s.entities ().size (); ++e)
      if (insideEntity (s.entities ()[e], p)) {
        which = static_cast<int> (e);
        return t;
      }
  }
  which = -1;
  return std::numeric_limits<float>::infinity ();
}

SceneEntity
randomEntity (std::mt19937& rng, int material)
{
  std::uniform_real_distribution<float> U (0.f, 1.f);
  SceneEntity e;
  const int n = 1 + static_cast<int> (U (rng) * 4);
  for (int k = 0; k < n; ++k) {
    Primitive p;
    p.type = U (rng) < 0.5f ? PrimitiveType::BOX : PrimitiveType::CYLINDER;
    p.center = Eigen::Vector3f (U (rng) - 0.5f, U (rng) - 0.5f, U (rng));
    p.half_size = Eigen::Vector3f (0.05f + 0.3f * U (rng), 0.05f + 0.3f * U (rng), 0.05f + 0.3f * U (rng));
    p.material = material;
    e.primitives.push_back (p);
  }
  e.position = Eigen::Vector3f (1.f + 3.f * U (rng), 1.f + 3.f * U (rng), 0.f);
  e.yaw = 6.2831853f * U (rng);
  return e;
}

RayCastScene
randomScene (std::mt19937& rng, int entities)
{
  RayCastScene s;
  SurfaceMaterial m;
  const int mi = s.addMaterial (m);
  s.setRoom (Eigen::Vector3f (5.f, 5.f, 2.5f), {mi, mi, mi, mi, mi, mi});
  for (int k = 0; k < entities; ++k)
    s.addEntity (randomEntity (rng, mi));
  return s;
}

Eigen::Matrix3f
lookRotation (float heading, float pitch)
{
  // camera (x right, y down, z forward) -> room; forward = (cos h cos p, sin h cos p, -sin p)
  const Eigen::Vector3f f (std::cos (heading) * std::cos (pitch), std::sin (heading) * std::cos (pitch),
                           -std::sin (pitch));
  const Eigen::Vector3f r = f.cross (Eigen::Vector3f::UnitZ ()).normalized ();
  const Eigen::Vector3f down = f.cross (r);
  Eigen::Matrix3f R;
  R.col (0) = r;
  R.col (1) = down;
  R.col (2) = f;
  return R;
}

} // namespace

TEST (RayCaster, RayBoxIntervalMatchesMarching)
{
  std::mt19937 rng (pcl::dss::test::testSeed ());
  std::uniform_real_distribution<float> U (-1.f, 1.f);
  int hits = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3f lo (U (rng) - 0.5f, U (rng) - 0.5f, U (rng) - 0.5f);
    const Eigen::Vector3f hi
        = lo + Eigen::Vector3f (0.1f + std::abs (U (rng)), 0.1f + std::abs (U (rng)), 0.1f + std::abs (U (rng)));
    const Eigen::Vector3f o (3.f * U (rng), 3.f * U (rng), 3.f * U (rng));
    Eigen::Vector3f d = (0.5f * (lo + hi) + 0.8f * Eigen::Vector3f (U (rng), U (rng), U (rng)) - o).normalized ();
    if (k % 10 == 0)
      d = Eigen::Vector3f (0.f, 0.f, 1.f); // axis-parallel rays
    float t0, t1;
    const bool hit = rayBoxInterval (o, d, lo, hi, t0, t1);
    // reference: sample the line densely
    float first = std::numeric_limits<float>::infinity (), last = -first;
    for (float t = -8.f; t <= 8.f; t += 5e-4f) {
      const Eigen::Vector3f p = o + t * d;
      if ((p.array () >= lo.array ()).all () && (p.array () <= hi.array ()).all ()) {
        first = std::min (first, t);
        last = std::max (last, t);
      }
    }
    if (std::isfinite (first)) {
      ASSERT_TRUE (hit) << k;
      EXPECT_NEAR (t0, first, 1e-3f) << k;
      EXPECT_NEAR (t1, last, 1e-3f) << k;
      ++hits;
    } else if (hit) {
      EXPECT_LT (t1 - t0, 1e-3f) << k; // a grazing touch the sampling may miss
    }
  }
  EXPECT_GT (hits, 50);
}

TEST (RayCaster, ClosestHitMatchesRayMarching)
{
  std::mt19937 rng (pcl::dss::test::testSeed (7));
  std::uniform_real_distribution<float> U (0.f, 1.f);
  const RayCastScene s = randomScene (rng, 6);
  int entity_hits = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3f o (0.2f + 4.6f * U (rng), 0.2f + 4.6f * U (rng), 0.2f + 2.f * U (rng));
    if (insideEntity (s.entities ()[0], o) || [&] {
          for (const auto& e : s.entities ())
            if (insideEntity (e, o, 0.01f))
              return true;
          return false;
        }())
      continue;
    const Eigen::Vector3f d = Eigen::Vector3f (U (rng) - 0.5f, U (rng) - 0.5f, U (rng) - 0.7f).normalized ();
    RayHit hit;
    ASSERT_TRUE (s.intersect (o, d, 0.f, std::numeric_limits<float>::infinity (), hit));
    int which;
    const float ref = march (s, o, d, hit.t + 0.01f, 1e-3f, which);
    if (hit.entity >= 0) {
      ++entity_hits;
      EXPECT_EQ (which, hit.entity) << k;
      EXPECT_NEAR (ref, hit.t, 2.5e-3f) << k;
      // the normal points back to the ray's side: just outside along it is free, just inside is solid
      const Eigen::Vector3f p = o + hit.t * d;
      EXPECT_NEAR (hit.normal.norm (), 1.f, 1e-4f);
      EXPECT_LT (hit.normal.dot (d), 0.f);
      EXPECT_TRUE (insideEntity (s.entities ()[hit.entity], p - 2e-3f * hit.normal)) << k;
      EXPECT_FALSE (insideEntity (s.entities ()[hit.entity], p + 2e-3f * hit.normal)) << k;
    } else {
      EXPECT_EQ (which, -1) << k; // nothing solid before the wall
      const Eigen::Vector3f p = o + hit.t * d;
      const float dist_to_shell = std::min ({p.x (), p.y (), p.z (), 5.f - p.x (), 5.f - p.y (), 2.5f - p.z ()});
      EXPECT_NEAR (dist_to_shell, 0.f, 1e-4f);
    }
    // occluded() agrees with the closest hit
    EXPECT_EQ (s.occluded (o, d, 0.f, hit.t * 0.999f), false) << k;
    if (hit.entity >= 0) {
      EXPECT_TRUE (s.occluded (o, d, 0.f, hit.t + 0.01f)) << k;
    }
  }
  EXPECT_GT (entity_hits, 20);
}

TEST (RayCaster, RenderDepthBackProjectsOntoSurfaces)
{
  std::mt19937 rng (pcl::dss::test::testSeed (3));
  const RayCastScene s = randomScene (rng, 8);
  CameraModel cam (120.f, 120.f, 80.f, 60.f, 160, 120, 1.f);
  const Eigen::Vector3f pos (0.4f, 0.5f, 1.4f);
  const Eigen::Matrix3f R = lookRotation (0.8f, 0.35f);
  RayCastOptions opt;
  opt.shading = false;
  RenderBuffers rb;
  s.render (cam, R, pos, opt, rb);
  ASSERT_EQ (rb.depth.size (), 160u * 120u);
  int checked = 0;
  for (int v = 0; v < cam.height; v += 3)
    for (int u = 0; u < cam.width; u += 3) {
      const std::size_t i = static_cast<std::size_t> (v) * cam.width + u;
      ASSERT_GT (rb.depth[i], 0.f); // a closed room: every ray hits
      const Eigen::Vector3f p = pos + R * cam.backProject (static_cast<float> (u), static_cast<float> (v), rb.depth[i]);
      const int e = rb.entity[i];
      if (e >= 0) {
        EXPECT_TRUE (insideEntity (s.entities ()[e], p, 1e-3f)) << u << "," << v;
        EXPECT_FALSE (insideEntity (s.entities ()[e], p, -2e-3f)) << u << "," << v;
      } else {
        const int face = -1 - e;
        const float coord[6] = {p.z (), 2.5f - p.z (), p.x (), 5.f - p.x (), p.y (), 5.f - p.y ()};
        EXPECT_NEAR (coord[face], 0.f, 1e-3f) << "face " << face;
      }
      // nothing solid between the camera and the hit
      for (std::size_t k = 0; k < s.entities ().size (); ++k)
        EXPECT_FALSE (insideEntity (s.entities ()[k], pos + 0.98f * (p - pos), -1e-3f));
      ++checked;
    }
  EXPECT_GT (checked, 1000);
  // coverage counts every pixel that meets an entity, so never less than its first hits
  for (std::size_t e = 0; e < s.entities ().size (); ++e)
    EXPECT_GE (rb.coverage[e], rb.first_hits[e]);
  // without coverage counting the depth is the same
  RenderBuffers rb2;
  opt.count_coverage = false;
  s.render (cam, R, pos, opt, rb2);
  EXPECT_EQ (rb.depth, rb2.depth);
  EXPECT_EQ (rb.entity, rb2.entity);
}

TEST (RayCaster, FloorDepthMatchesPlaneIntersection)
{
  RayCastScene s;
  const int m = s.addMaterial (SurfaceMaterial ());
  s.setRoom (Eigen::Vector3f (6.f, 7.f, 2.8f), {m, m, m, m, m, m});
  const float h = 1.37f;
  const Eigen::Vector3f pos (3.f, 1.f, h);
  const Eigen::Matrix3f R = lookRotation (1.2f, 0.4f);
  CameraModel cam (200.f, 200.f, 100.f, 75.f, 200, 150, 1.f);
  RenderBuffers rb;
  RayCastOptions opt;
  opt.shading = false;
  s.render (cam, R, pos, opt, rb);
  int floor = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t i = static_cast<std::size_t> (v) * cam.width + u;
      const Eigen::Vector3f d = R * Eigen::Vector3f ((u + 1.f - cam.cx) / cam.fx, (v + 1.f - cam.cy) / cam.fy, 1.f);
      if (rb.entity[i] != -1)
        continue;
      ++floor;
      ASSERT_LT (d.z (), 0.f);
      EXPECT_NEAR (rb.depth[i], h / -d.z (), 1e-4f * rb.depth[i]);
      EXPECT_NEAR (rb.cos_incidence[i], -d.z () / d.norm (), 1e-4f);
    }
  EXPECT_GT (floor, 5000);
}

TEST (RayCaster, ProjectorShadowMatchesShadowRays)
{
  // a box in front of a wall, the projector 7.5 cm to the camera's right: the image-space shadow must agree
  // with rays cast from the projector
  RayCastScene s;
  const int m = s.addMaterial (SurfaceMaterial ());
  s.setRoom (Eigen::Vector3f (4.f, 4.f, 3.f), {m, m, m, m, m, m});
  std::mt19937 rng (pcl::dss::test::testSeed (11));
  for (int k = 0; k < 4; ++k) {
    SceneEntity e = randomEntity (rng, m);
    e.position.y () = 1.5f + k * 0.4f;
    s.addEntity (e);
  }
  CameraModel cam (150.f, 150.f, 80.f, 60.f, 160, 120, 1.f);
  const Eigen::Vector3f pos (2.f, 0.2f, 1.f);
  const Eigen::Matrix3f R = lookRotation (1.5707963f, 0.2f);
  RayCastOptions opt;
  opt.shading = false;
  opt.projector_baseline = 0.075f;
  RenderBuffers rb;
  s.render (cam, R, pos, opt, rb);
  const Eigen::Vector3f proj = pos + 0.075f * R.col (0);
  int agree = 0, total = 0, shadowed = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t i = static_cast<std::size_t> (v) * cam.width + u;
      const Eigen::Vector3f p = pos + R * cam.backProject (static_cast<float> (u), static_cast<float> (v), rb.depth[i]);
      const Eigen::Vector3f dp = p - proj;
      const bool ref = s.occluded (proj, dp, 1e-4f, 1.f - 5e-3f / dp.norm ());
      agree += (ref == (rb.projector_shadow[i] != 0));
      shadowed += ref;
      ++total;
    }
  EXPECT_GT (shadowed, 50);               // there is a shadow to find
  EXPECT_GT (agree, total - total / 100); // agreement up to pixels at the shadow's edges
}

TEST (RayCaster, LambertShadingAndShadows)
{
  RayCastScene s;
  SurfaceMaterial mat;
  mat.albedo = Eigen::Vector3f (0.5f, 0.5f, 0.5f);
  const int m = s.addMaterial (mat);
  s.setRoom (Eigen::Vector3f (6.f, 6.f, 3.f), {m, m, m, m, m, m});
  RayCastOptions opt;
  opt.ambient = 0.f;
  PointLight L;
  L.position = Eigen::Vector3f (3.f, 3.f, 2.5f);
  L.color = Eigen::Vector3f::Constant (10.f);
  opt.lights.push_back (L);
  std::mt19937 rng (pcl::dss::test::testSeed (5));
  std::uniform_real_distribution<float> U (0.5f, 5.5f);
  for (int k = 0; k < 20; ++k) {
    RayHit hit;
    const Eigen::Vector3f o (3.f, 3.f, 1.5f), target (U (rng), U (rng), 0.f);
    ASSERT_TRUE (s.intersect (o, target - o, 0.f, 10.f, hit));
    ASSERT_EQ (hit.entity, -1); // floor
    const Eigen::Vector3f P = o + hit.t * (target - o);
    const Eigen::Vector3f l = L.position - P;
    const float expected = 0.5f * 10.f / (1.f + l.squaredNorm ()) * (l.normalized ().z ());
    const Eigen::Vector3f c = s.shade (hit, P, target - o, opt);
    EXPECT_NEAR (c.x (), expected, 0.06f * expected) << k; // PLAIN texture: +-5% mottling
  }
  // an occluder between the light and the floor point leaves it dark
  SceneEntity blocker;
  Primitive p;
  p.center = Eigen::Vector3f (0.f, 0.f, 1.0f);
  p.half_size = Eigen::Vector3f (0.3f, 0.3f, 0.05f);
  p.material = m;
  blocker.primitives.push_back (p);
  blocker.position = Eigen::Vector3f (3.f, 3.f, 0.f);
  s.addEntity (blocker);
  RayHit hit;
  const Eigen::Vector3f o (1.f, 1.f, 1.5f), target (3.f, 3.f, 0.f);
  ASSERT_TRUE (s.intersect (o, target - o, 0.f, 10.f, hit));
  ASSERT_EQ (hit.entity, -1);
  EXPECT_LT (s.shade (hit, o + hit.t * (target - o), target - o, opt).norm (), 1e-6f);
}

TEST (RayCaster, RejectsBadInput)
{
  RayCastScene s;
  EXPECT_THROW (s.setRoom (Eigen::Vector3f (1.f, 1.f, 1.f), {0, 0, 0, 0, 0, 0}), InvalidInput); // no material
  const int m = s.addMaterial (SurfaceMaterial ());
  EXPECT_THROW (s.setRoom (Eigen::Vector3f (1.f, -1.f, 1.f), {m, m, m, m, m, m}), InvalidInput);
  SceneEntity e;
  EXPECT_THROW (s.addEntity (e), InvalidInput); // no primitives
  Primitive p;
  p.half_size = Eigen::Vector3f (0.1f, 0.1f, 0.f);
  e.primitives.push_back (p);
  EXPECT_THROW (s.addEntity (e), InvalidInput); // zero size
  e.primitives[0].half_size.z () = 0.1f;
  e.primitives[0].material = 5;
  EXPECT_THROW (s.addEntity (e), InvalidInput); // unknown material
  e.primitives[0].material = m;
  e.yaw = std::numeric_limits<float>::quiet_NaN ();
  EXPECT_THROW (s.addEntity (e), InvalidInput);
  e.yaw = 0.f;
  EXPECT_EQ (s.addEntity (e), 0);
  RenderBuffers rb;
  EXPECT_THROW (
      s.render (CameraModel (), Eigen::Matrix3f::Identity (), Eigen::Vector3f::Zero (), RayCastOptions (), rb),
      InvalidInput);
}
