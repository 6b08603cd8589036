/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/synthetic/scene_generator.h>

#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>

#include "furniture.h"
#include "random.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pcl {
namespace dss {

using synth_detail::FurnitureBuilder;
using synth_detail::hash64;
using synth_detail::hashUniform;
using synth_detail::Item;
using namespace synth_detail::labels;
using synth_detail::Rng;

namespace {

constexpr float kPi = 3.14159265358979f;

/** yaw that turns an entity's local +y (its front) into the room direction \a dir */
float
yawFacing (const Eigen::Vector2f& dir)
{
  return std::atan2 (-dir.x (), dir.y ());
}

Eigen::Matrix3f
rotZ (float a)
{
  const float c = std::cos (a), s = std::sin (a);
  Eigen::Matrix3f r;
  r << c, -s, 0.f, s, c, 0.f, 0.f, 0.f, 1.f;
  return r;
}

/** Scale an unplaced item uniformly about its frame origin (the centre of its footprint on its bottom). */
void
scaleItem (Item& it, float k)
{
  for (auto& p : it.ent.primitives) {
    p.center *= k;
    p.half_size *= k;
  }
  it.lo *= k;
  it.hi *= k;
  it.sup_lo *= k;
  it.sup_hi *= k;
  it.sup_z *= k;
}

// ---------------------------------------------------------------------------------------------------------------
/** Room layout: items placed without overlap (amodal boxes, 1 cm apart) inside [0, W] x [0, D]. */
class Layout
{
public:
  Layout (const Eigen::Vector3f& room, Rng& rng) : room_ (room), rng_ (rng) {}

  std::vector<Item, Eigen::aligned_allocator<Item>> items;
  std::vector<int> item_wall;    // wall the item stands against (-1: none)
  std::vector<float> item_along; // position along that wall

  // walls: 0 (y = 0, faces +y), 1 (x = W, faces -x), 2 (y = D, faces -y), 3 (x = 0, faces +x)
  float
  wallLength (int w) const
  {
    return (w % 2 == 0) ? room_.x () : room_.y ();
  }
  Eigen::Vector2f
  wallOrigin (int w) const
  {
    switch (w) {
    case 0:
      return {0.f, 0.f};
    case 1:
      return {room_.x (), 0.f};
    case 2:
      return {room_.x (), room_.y ()};
    default:
      return {0.f, room_.y ()};
    }
  }
  Eigen::Vector2f
  wallAlong (int w) const
  {
    switch (w) {
    case 0:
      return {1.f, 0.f};
    case 1:
      return {0.f, 1.f};
    case 2:
      return {-1.f, 0.f};
    default:
      return {0.f, -1.f};
    }
  }
  Eigen::Vector2f
  wallInward (int w) const
  {
    const Eigen::Vector2f a = wallAlong (w);
    return {-a.y (), a.x ()};
  }

  // footprint of an item placed at (position, yaw): centre, axes, half extents; z range
  struct Footprint
  {
    Eigen::Vector2f c, u, v;
    float hx, hy, z0, z1;
  };
  static Footprint
  footprint (const Item& it)
  {
    Footprint f;
    const Eigen::Vector3f lc = 0.5f * (it.lo + it.hi);
    const Eigen::Vector3f rc = it.ent.toRoom (lc);
    f.c = rc.head<2> ();
    f.u = Eigen::Vector2f (std::cos (it.ent.yaw), std::sin (it.ent.yaw));
    f.v = Eigen::Vector2f (-f.u.y (), f.u.x ());
    f.hx = 0.5f * (it.hi.x () - it.lo.x ());
    f.hy = 0.5f * (it.hi.y () - it.lo.y ());
    f.z0 = it.ent.position.z () + it.lo.z ();
    f.z1 = it.ent.position.z () + it.hi.z ();
    return f;
  }
  static bool
  overlap (const Footprint& a, const Footprint& b, float margin)
  {
    if (a.z1 <= b.z0 + 1e-4f || b.z1 <= a.z0 + 1e-4f)
      return false;
    const Eigen::Vector2f d = b.c - a.c;
    for (const Eigen::Vector2f& ax : {a.u, a.v, b.u, b.v}) {
      const float ra = a.hx * std::abs (a.u.dot (ax)) + a.hy * std::abs (a.v.dot (ax));
      const float rb = b.hx * std::abs (b.u.dot (ax)) + b.hy * std::abs (b.v.dot (ax));
      if (std::abs (d.dot (ax)) >= ra + rb + margin)
        return false;
    }
    return true;
  }

  bool
  fits (const Item& it) const
  {
    const Footprint f = footprint (it);
    if (f.z1 > room_.z () - 0.02f || f.z0 < -1e-4f)
      return false;
    if (!it.in_wall) {
      for (int sx = -1; sx <= 1; sx += 2)
        for (int sy = -1; sy <= 1; sy += 2) {
          const Eigen::Vector2f p = f.c + sx * f.hx * f.u + sy * f.hy * f.v;
          if (p.x () < 0.015f || p.y () < 0.015f || p.x () > room_.x () - 0.015f || p.y () > room_.y () - 0.015f)
            return false;
        }
    }
    for (std::size_t j = 0; j < items.size (); ++j) {
      if (static_cast<int> (j) == it.parent)
        continue;
      const Item& o = items[j];
      if (o.keep_out && (it.in_wall || it.parent >= 0))
        continue;
      if (it.keep_out && o.in_wall)
        continue;
      if (overlap (f, footprint (o), (it.in_wall && o.in_wall) ? 0.f : 0.01f))
        return false;
    }
    return true;
  }

  int
  commit (Item&& it, int wall = -1, float along = 0.f)
  {
    items.push_back (std::move (it));
    item_wall.push_back (wall);
    item_along.push_back (along);
    return static_cast<int> (items.size ()) - 1;
  }

  /** Against wall \a wall at \a along (centre; < 0: random), back \a gap from the wall, bottom at \a z. */
  int
  onWall (Item it, int wall, float along, float gap, float z, float yaw_jitter = 0.f, int tries = 10)
  {
    const float L = wallLength (wall);
    const float half_w = 0.5f * (it.hi.x () - it.lo.x ());
    if (2.f * half_w + 0.04f > L)
      return -1;
    for (int t = 0; t < tries; ++t) {
      const float s = (along >= 0.f && t == 0) ? along : rng_.uniform (half_w + 0.02f, L - half_w - 0.02f);
      const float jit = yaw_jitter > 0.f && rng_.bernoulli (0.35) ? rng_.uniform (-yaw_jitter, yaw_jitter) : 0.f;
      it.ent.yaw = yawFacing (wallInward (wall)) + jit;
      const Eigen::Vector2f base = wallOrigin (wall) + s * wallAlong (wall);
      it.ent.position = Eigen::Vector3f (base.x (), base.y (), z - it.lo.z ());
      // push the piece inward until its nearest footprint corner is gap away from the wall
      const Footprint f = footprint (it);
      float nearest = std::numeric_limits<float>::infinity ();
      for (int sx = -1; sx <= 1; sx += 2)
        for (int sy = -1; sy <= 1; sy += 2) {
          const Eigen::Vector2f p = f.c + sx * f.hx * f.u + sy * f.hy * f.v;
          nearest = std::min (nearest, (p - wallOrigin (wall)).dot (wallInward (wall)));
        }
      const Eigen::Vector2f shift = (gap - nearest) * wallInward (wall);
      it.ent.position.x () += shift.x ();
      it.ent.position.y () += shift.y ();
      if (fits (it))
        return commit (std::move (it), wall, s);
      if (along >= 0.f && tries == 1)
        break;
    }
    return -1;
  }

  /** Free-standing at a random spot of [lo, hi] (room coordinates), yaw \a yaw (NaN: random). */
  int
  freeStanding (Item it, const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float yaw, int tries = 15)
  {
    for (int t = 0; t < tries; ++t) {
      const float x = rng_.uniform (lo.x (), hi.x ()), y = rng_.uniform (lo.y (), hi.y ());
      float a = yaw;
      if (!std::isfinite (a)) {
        if (rng_.bernoulli (0.5)) { // along the walls, a little off
          const int quarter = rng_.uniformInt (0, 3);
          a = quarter * 0.5f * kPi + rng_.uniform (-0.15f, 0.15f);
        } else
          a = rng_.uniform (-kPi, kPi);
      }
      it.ent.yaw = a;
      it.ent.position = Eigen::Vector3f (x, y, -it.lo.z ());
      if (fits (it))
        return commit (std::move (it));
    }
    return -1;
  }

  int
  freeStanding (Item it, float yaw = std::numeric_limits<float>::quiet_NaN (), int tries = 15)
  {
    return freeStanding (std::move (it), Eigen::Vector2f (0.3f, 0.3f),
                         Eigen::Vector2f (room_.x () - 0.3f, room_.y () - 0.3f), yaw, tries);
  }

  /** At an exact pose (room x, y of the footprint centre, yaw); -1 if it does not fit. */
  int
  atPose (Item it, const Eigen::Vector2f& xy, float yaw)
  {
    it.ent.yaw = yaw;
    it.ent.position = Eigen::Vector3f (xy.x (), xy.y (), -it.lo.z ());
    if (!fits (it))
      return -1;
    return commit (std::move (it));
  }

  /** On the support surface of item \a parent; \a fx, \a fy in [0, 1] place it in the free range (< 0:
   * random). */
  int
  onTop (Item it, int parent, float fx, float fy, float yaw_jitter, int tries = 8)
  {
    if (parent < 0 || !items[parent].has_support)
      return -1;
    const Item& p = items[parent];
    for (int t = 0; t < tries; ++t) {
      const float jit = rng_.uniform (-yaw_jitter, yaw_jitter);
      const float c = std::abs (std::cos (jit)), s = std::abs (std::sin (jit));
      const float hx = 0.5f * (it.hi.x () - it.lo.x ()), hy = 0.5f * (it.hi.y () - it.lo.y ());
      const float ex = c * hx + s * hy, ey = s * hx + c * hy;
      const float x0 = p.sup_lo.x () + ex, x1 = p.sup_hi.x () - ex;
      const float y0 = p.sup_lo.y () + ey, y1 = p.sup_hi.y () - ey;
      if (x0 > x1 || y0 > y1)
        return -1;
      const float ux = (fx >= 0.f && t == 0) ? fx : static_cast<float> (rng_.uniform ());
      const float uy = (fy >= 0.f && t == 0) ? fy : static_cast<float> (rng_.uniform ());
      const Eigen::Vector3f local (x0 + ux * (x1 - x0), y0 + uy * (y1 - y0), p.sup_z);
      it.ent.yaw = p.ent.yaw + jit;
      const Eigen::Vector3f rp = p.ent.toRoom (local);
      it.ent.position = Eigen::Vector3f (rp.x (), rp.y (), rp.z () - it.lo.z ());
      it.parent = parent;
      if (fits (it))
        return commit (std::move (it));
    }
    return -1;
  }

  /** Next to item \a ref on its wall, on side \a side (+1 / -1 along the wall), \a gap apart. */
  int
  beside (Item it, int ref, int side, float gap)
  {
    if (ref < 0 || item_wall[ref] < 0)
      return -1;
    const int w = item_wall[ref];
    const float ref_half = 0.5f * (items[ref].hi.x () - items[ref].lo.x ());
    const float half = 0.5f * (it.hi.x () - it.lo.x ());
    const float s = item_along[ref] + side * (ref_half + gap + half);
    if (s - half < 0.02f || s + half > wallLength (w) - 0.02f)
      return -1;
    return onWall (std::move (it), w, s, 0.02f, 0.f, 0.f, 1);
  }

  /** A chair pulled up to the front (+y) of item \a ref (desk or table side), facing it. */
  int
  chairAt (Item chair, int ref, float lateral, const Eigen::Vector2f& side_dir_local, float extent)
  {
    if (ref < 0)
      return -1;
    const Item& r = items[ref];
    const float c = std::cos (r.ent.yaw), s = std::sin (r.ent.yaw);
    const Eigen::Vector2f n (c * side_dir_local.x () - s * side_dir_local.y (),
                             s * side_dir_local.x () + c * side_dir_local.y ());
    const Eigen::Vector2f t (-n.y (), n.x ());
    const Eigen::Vector3f rc = r.ent.toRoom (0.5f * (r.lo + r.hi));
    const float chair_half_d = 0.5f * (chair.hi.y () - chair.lo.y ());
    for (int k = 0; k < 4; ++k) {
      const float pull = rng_.uniform (0.03f, 0.35f);
      const Eigen::Vector2f xy = rc.head<2> () + n * (extent + chair_half_d + pull) + t * lateral;
      const float yaw = yawFacing (-n) + (rng_.bernoulli (0.6) ? rng_.uniform (-0.45f, 0.45f) : 0.f);
      const int idx = atPose (chair, xy, yaw);
      if (idx >= 0)
        return idx;
    }
    return -1;
  }

  /** A free zone in front of a door (so nothing blocks it). */
  void
  keepOut (int wall, float along, float width, float depth)
  {
    Item k;
    k.box (0.f, 0.f, 0.f, width, depth, 2.0f, 0);
    k.keep_out = true;
    k.kind = SyntheticObjectInfo::CLUTTER;
    k.name = "keep_out";
    k.finalize ();
    k.ent.yaw = yawFacing (wallInward (wall));
    const Eigen::Vector2f p = wallOrigin (wall) + along * wallAlong (wall) + (0.5f * depth) * wallInward (wall);
    k.ent.position = Eigen::Vector3f (p.x (), p.y (), 0.f);
    commit (std::move (k), wall, along);
  }

  const Eigen::Vector3f&
  room () const
  {
    return room_;
  }

private:
  Eigen::Vector3f room_;
  Rng& rng_;
};

// ---------------------------------------------------------------------------------------------------------------
struct SceneType
{
  const char* name;
  float weight;
  float min_side, max_side;
};

const std::array<SceneType, 8>&
sceneTypes ()
{
  static const std::array<SceneType, 8> t = {{{"bedroom", 0.2f, 3.0f, 5.5f},
                                              {"office", 0.18f, 3.0f, 7.0f},
                                              {"living_room", 0.14f, 3.8f, 8.0f},
                                              {"kitchen", 0.1f, 3.0f, 6.0f},
                                              {"bathroom", 0.1f, 3.0f, 4.0f},
                                              {"dining_room", 0.1f, 3.5f, 6.5f},
                                              {"conference_room", 0.08f, 5.0f, 8.0f},
                                              {"classroom", 0.1f, 6.0f, 8.0f}}};
  return t;
}

/** Furnish the room after its type. */
void
furnish (const std::string& type, Layout& L, FurnitureBuilder& fb, Rng& rng)
{
  const Eigen::Vector3f& R = L.room ();
  auto p = [&] (double prob) { return rng.bernoulli (prob); };
  auto randWall = [&] () { return rng.uniformInt (0, 3); };
  auto nan = std::numeric_limits<float>::quiet_NaN ();
  // As in generate(): at most one random draw among a call's arguments (make() draws too), the others drawn first
  // into locals, last argument first, the order GCC evaluated them in.
  auto anyWall = [&] (int label, float hint = 0.f, float jitter = 0.06f) {
    const int wall = randWall ();
    return L.onWall (fb.make (label, hint), wall, -1.f, 0.02f, 0.f, jitter);
  };
  auto tvOnAnyWall = [&] (float z_lo, float z_hi) {
    const float z = rng.uniform (z_lo, z_hi);
    const int wall = randWall ();
    L.onWall (fb.make (TV, 1.f), wall, -1.f, 0.02f, z);
  };
  auto free = [&] (int label, float hint = 0.f) { return L.freeStanding (fb.make (label, hint), nan); };
  auto deskWithChair = [&] (int desk, bool monitors) {
    if (desk < 0)
      return;
    const float dw = L.items[desk].hi.x () - L.items[desk].lo.x ();
    const float dd = 0.5f * (L.items[desk].hi.y () - L.items[desk].lo.y ());
    const float lateral = rng.uniform (-0.2f, 0.2f) * dw;
    L.chairAt (fb.make (CHAIR), desk, lateral, Eigen::Vector2f (0.f, 1.f), dd);
    if (monitors && p (0.8)) {
      const int n = p (0.25) ? 2 : 1;
      for (int k = 0; k < n; ++k) {
        const float fx = n == 1 ? rng.uniform (0.3f, 0.7f) : (k == 0 ? 0.2f : 0.8f);
        L.onTop (fb.make (MONITOR), desk, fx, 0.05f, 0.25f);
      }
    }
    if (p (0.2)) {
      const float fx = p (0.5) ? 0.f : 1.f;
      L.onTop (fb.make (LAMP), desk, fx, 0.1f, 0.3f);
    }
    if (p (0.2))
      L.onTop (fb.make (BOX), desk, -1.f, -1.f, 0.5f);
  };
  auto tableWithChairs = [&] (int table, int chairs) {
    if (table < 0)
      return;
    const Item& t = L.items[table];
    const float hx = 0.5f * (t.hi.x () - t.lo.x ()), hy = 0.5f * (t.hi.y () - t.lo.y ());
    for (int c = 0; c < chairs; ++c) {
      const int side = c % 4; // +y, -y, +x, -x
      const bool long_side = side < 2;
      const float span = long_side ? hx : hy;
      const int per_side = std::max (1, static_cast<int> (2.f * span / 0.65f));
      const int slot = (c / 4) % per_side;
      const float lat = per_side == 1 ? 0.f : -span + (slot + 0.5f) * (2.f * span / per_side);
      const Eigen::Vector2f dir = side == 0   ? Eigen::Vector2f (0.f, 1.f)
                                  : side == 1 ? Eigen::Vector2f (0.f, -1.f)
                                  : side == 2 ? Eigen::Vector2f (1.f, 0.f)
                                              : Eigen::Vector2f (-1.f, 0.f);
      L.chairAt (fb.make (CHAIR), table, lat, dir, long_side ? hy : hx);
    }
  };
  auto tvOn = [&] (int stand, float fy, float jitter) { // a TV on a stand, shrunk to the stand's width if need be
    if (stand < 0 || !L.items[stand].has_support)
      return -1;
    Item tv = fb.make (TV);
    const float room_w = L.items[stand].sup_hi.x () - L.items[stand].sup_lo.x () - 0.04f;
    const float w = tv.hi.x () - tv.lo.x ();
    if (w > room_w) {
      if (room_w < 0.6f * w)
        return -1;
      scaleItem (tv, room_w / w);
    }
    return L.onTop (tv, stand, 0.5f, fy, jitter);
  };
  const Eigen::Vector2f mid_lo (0.25f * R.x (), 0.25f * R.y ()), mid_hi (0.75f * R.x (), 0.75f * R.y ());

  if (type == "bedroom") {
    const int bw = randWall ();
    const float bed_along = L.wallLength (bw) * rng.uniform (0.35f, 0.65f);
    const int bed = L.onWall (fb.make (BED), bw, bed_along, 0.02f, 0.f, 0.f, 8);
    if (bed >= 0) {
      for (int side = -1; side <= 1; side += 2)
        if (p (side < 0 ? 0.8 : 0.5)) {
          const float gap = rng.uniform (0.02f, 0.12f);
          const int ns = L.beside (fb.make (NIGHT_STAND), bed, side, gap);
          if (ns >= 0 && p (0.65))
            L.onTop (fb.make (LAMP), ns, -1.f, 0.2f, 0.3f);
          if (ns >= 0 && p (0.15))
            L.onTop (fb.make (BOX), ns, -1.f, -1.f, 0.4f);
        }
      const float bwid = L.items[bed].hi.x () - L.items[bed].lo.x ();
      const int np = (bwid > 1.3f ? 2 : 1) + (p (0.3) ? 1 : 0) - (p (0.15) ? 1 : 0);
      for (int k = 0; k < np; ++k)
        L.onTop (fb.make (PILLOW), bed, np == 1 ? 0.5f : static_cast<float> (k) / (np - 1), 0.1f, 0.15f);
    }
    if (p (0.65)) {
      const int dr = anyWall (DRESSER);
      if (dr >= 0) {
        const double r = rng.uniform ();
        if (r < 0.3)
          tvOn (dr, 0.3f, 0.1f);
        else if (r < 0.6)
          L.onTop (fb.make (LAMP), dr, -1.f, 0.2f, 0.3f);
        else if (r < 0.85)
          L.onTop (fb.make (BOX), dr, -1.f, -1.f, 0.4f);
      }
    }
    if (p (0.35))
      deskWithChair (anyWall (DESK), true);
    if (p (0.35))
      free (CHAIR);
    if (p (0.25))
      anyWall (BOOKSHELF);
    if (p (0.35))
      free (GARBAGE_BIN);
    for (int k = 0, n = rng.uniformInt (0, 2); k < n; ++k)
      free (BOX);
    if (p (0.12))
      anyWall (SOFA);
    if (p (0.1))
      tvOnAnyWall (1.0f, 1.4f);
    if (p (0.15))
      free (LAMP, 1.f);
  } else if (type == "living_room") {
    const int sw = randWall ();
    const float sofa_along = L.wallLength (sw) * rng.uniform (0.3f, 0.7f);
    const int sofa = L.onWall (fb.make (SOFA), sw, sofa_along, 0.03f, 0.f, 0.04f);
    if (sofa >= 0) {
      const int np = rng.uniformInt (0, 3);
      for (int k = 0; k < np; ++k) {
        const float fx = np == 1 ? rng.uniform (0.f, 1.f) : static_cast<float> (k) / (np - 1);
        L.onTop (fb.make (PILLOW, 1.f), sofa, fx, 0.1f, 0.2f);
      }
      // coffee table in front of the sofa
      const Item& s = L.items[sofa];
      const Eigen::Vector2f front (-std::sin (s.ent.yaw), std::cos (s.ent.yaw));
      Item ct = fb.make (TABLE, 1.f);
      const Eigen::Vector3f sc = s.ent.toRoom (0.5f * (s.lo + s.hi));
      const float dist = 0.5f * (s.hi.y () - s.lo.y ()) + 0.5f * (ct.hi.y () - ct.lo.y ()) + rng.uniform (0.3f, 0.55f);
      const int table = L.atPose (ct, sc.head<2> () + dist * front, s.ent.yaw + rng.uniform (-0.1f, 0.1f));
      if (table >= 0) {
        if (p (0.3))
          L.onTop (fb.make (BOX), table, -1.f, -1.f, 0.6f);
        // arm chairs at the table's ends
        for (int side = -1; side <= 1; side += 2)
          if (p (0.35)) {
            const float hx = 0.5f * (L.items[table].hi.x () - L.items[table].lo.x ());
            L.chairAt (fb.make (CHAIR), table, 0.f, Eigen::Vector2f (static_cast<float> (side), 0.f), hx + 0.25f);
          }
      }
      if (p (0.5)) {
        const float gap = rng.uniform (0.05f, 0.3f);
        const int side = p (0.5) ? 1 : -1;
        L.beside (fb.make (LAMP, 1.f), sofa, side, gap);
      }
      // tv on the opposite wall
      const int ow = (sw + 2) % 4;
      if (p (0.45)) {
        const int stand = L.onWall (fb.make (DRESSER), ow, -1.f, 0.02f, 0.f);
        if (stand >= 0)
          tvOn (stand, 0.3f, 0.05f);
      } else if (p (0.5)) {
        const float z = rng.uniform (0.9f, 1.3f);
        L.onWall (fb.make (TV, 1.f), ow, -1.f, 0.02f, z);
      }
    } else
      free (SOFA);
    if (p (0.4))
      anyWall (BOOKSHELF);
    if (p (0.35))
      free (CHAIR);
    if (p (0.2)) {
      const int st = anyWall (NIGHT_STAND); // side table
      if (st >= 0 && p (0.6))
        L.onTop (fb.make (LAMP), st, -1.f, -1.f, 0.3f);
    }
    if (p (0.3))
      free (BOX);
    if (p (0.15))
      free (GARBAGE_BIN);
  } else if (type == "office") {
    const int desks = rng.uniformInt (1, 4);
    for (int k = 0; k < desks; ++k)
      deskWithChair (anyWall (DESK, 0.f, 0.05f), true);
    for (int k = 0, n = rng.uniformInt (0, 2); k < n; ++k)
      anyWall (BOOKSHELF);
    if (p (0.7))
      free (GARBAGE_BIN);
    if (p (0.25))
      anyWall (DRESSER);
    if (p (0.25)) {
      const int t = L.freeStanding (fb.make (TABLE), mid_lo, mid_hi, nan);
      tableWithChairs (t, rng.uniformInt (1, 4));
    }
    for (int k = 0, n = rng.uniformInt (0, 2); k < n; ++k)
      free (BOX);
    if (p (0.2))
      free (CHAIR);
    if (p (0.1))
      free (LAMP, 1.f);
  } else if (type == "bathroom") {
    const int tw = randWall ();
    if (p (0.6)) // bathtub in a corner of one wall
    {
      Item tub = fb.make (BATHTUB);
      const float half = 0.5f * (tub.hi.x () - tub.lo.x ());
      L.onWall (tub, tw, p (0.5) ? half + 0.02f : L.wallLength (tw) - half - 0.02f, 0.02f, 0.f, 0.f, 1);
    }
    anyWall (TOILET, 0.f, 0.f);
    if (p (0.6)) {
      const float cw = rng.uniform (0.8f, 1.6f);
      const int vanity = anyWall (COUNTER, cw, 0.f);
      if (vanity >= 0) {
        const int ns = cw > 1.3f && p (0.5) ? 2 : 1;
        for (int k = 0; k < ns; ++k)
          L.onTop (fb.make (SINK), vanity, ns == 1 ? 0.5f : (k == 0 ? 0.1f : 0.9f), 0.2f, 0.f);
        if (p (0.2))
          L.onTop (fb.make (BOX), vanity, -1.f, -1.f, 0.4f);
      }
    } else
      anyWall (SINK, 1.f, 0.f);
    if (p (0.6))
      free (GARBAGE_BIN);
    if (p (0.15))
      free (BOX);
    if (p (0.1))
      anyWall (DRESSER);
  } else if (type == "kitchen") {
    const int cw = randWall ();
    const float len = std::min (L.wallLength (cw) - 0.1f, rng.uniform (1.6f, 3.2f));
    const int counter = L.onWall (fb.make (COUNTER, len), cw, -1.f, 0.02f, 0.f, 0.f, 6);
    if (counter >= 0 && p (0.85)) {
      const float fx = rng.uniform (0.2f, 0.8f);
      L.onTop (fb.make (SINK), counter, fx, 0.2f, 0.f);
    }
    if (counter >= 0 && p (0.35))
      L.onTop (fb.make (BOX), counter, -1.f, -1.f, 0.5f);
    if (p (0.6)) {
      const int w2 = (cw + (p (0.5) ? 1 : 3)) % 4;
      const float l2 = std::min (L.wallLength (w2) - 0.8f, rng.uniform (1.5f, 2.5f));
      if (l2 > 1.f)
        L.onWall (fb.make (COUNTER, l2), w2, -1.f, 0.02f, 0.f);
    }
    if (p (0.6)) {
      const int t = L.freeStanding (fb.make (TABLE), mid_lo, mid_hi, nan);
      tableWithChairs (t, rng.uniformInt (1, 4));
    }
    if (p (0.7))
      free (GARBAGE_BIN);
    if (p (0.3))
      free (BOX);
    if (p (0.1))
      anyWall (DRESSER);
  } else if (type == "dining_room") {
    const float table_yaw = p (0.7) ? rng.uniformInt (0, 3) * 0.5f * kPi : nan;
    const int t = L.freeStanding (fb.make (TABLE), mid_lo, mid_hi, table_yaw);
    tableWithChairs (t, rng.uniformInt (2, 6));
    if (t >= 0 && p (0.25))
      L.onTop (fb.make (LAMP), t, -1.f, -1.f, 0.3f);
    if (p (0.6)) {
      const int dr = anyWall (DRESSER);
      if (dr >= 0 && p (0.5))
        L.onTop (fb.make (p (0.5) ? LAMP : BOX), dr, -1.f, 0.2f, 0.3f);
    }
    if (p (0.3))
      free (LAMP, 1.f);
    if (p (0.2))
      anyWall (BOOKSHELF);
    if (p (0.15))
      tvOnAnyWall (1.0f, 1.4f);
    if (p (0.3))
      free (CHAIR);
  } else if (type == "conference_room") {
    const float table_yaw = rng.uniformInt (0, 1) * 0.5f * kPi;
    const int t = L.freeStanding (fb.make (TABLE, 2.f), mid_lo, mid_hi, table_yaw, 20);
    tableWithChairs (t, rng.uniformInt (4, 10));
    if (t >= 0 && p (0.3))
      L.onTop (fb.make (MONITOR), t, -1.f, -1.f, 0.5f);
    if (p (0.5))
      tvOnAnyWall (1.0f, 1.4f);
    if (p (0.5))
      free (GARBAGE_BIN);
    if (p (0.2))
      free (BOX);
    if (p (0.3))
      anyWall (BOOKSHELF);
  } else { // classroom: rows of small desks facing the front wall, a teacher's desk
    const int front = randWall ();
    const Eigen::Vector2f face = -L.wallInward (front); // students look at the front wall
    const float yaw = yawFacing (-face);                // desk front (+y) towards the students' chairs
    const int rows = rng.uniformInt (2, 3), cols = rng.uniformInt (2, 4);
    const float Lw = L.wallLength (front), depth = (front % 2 == 0) ? R.y () : R.x ();
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const float along = (c + 0.5f) * Lw / cols + rng.uniform (-0.1f, 0.1f);
        const float in = 1.8f + r * (depth - 2.4f) / rows + rng.uniform (-0.05f, 0.05f);
        const Eigen::Vector2f xy = L.wallOrigin (front) + along * L.wallAlong (front) + in * L.wallInward (front);
        const float desk_yaw = yaw + rng.uniform (-0.05f, 0.05f);
        const int d = L.atPose (fb.make (DESK, 1.f), xy, desk_yaw);
        if (d >= 0) {
          const float dd = 0.5f * (L.items[d].hi.y () - L.items[d].lo.y ());
          L.chairAt (fb.make (CHAIR), d, 0.f, Eigen::Vector2f (0.f, 1.f), dd);
          if (p (0.15))
            L.onTop (fb.make (MONITOR), d, 0.5f, 0.1f, 0.2f);
        }
      }
    const int td = L.onWall (fb.make (DESK), (front + 1) % 4, -1.f, 0.02f, 0.f);
    deskWithChair (td, true);
    if (p (0.3))
      anyWall (BOOKSHELF);
    if (p (0.5))
      free (GARBAGE_BIN);
    if (p (0.2))
      L.onWall (fb.make (TV, 1.f), front, -1.f, 0.02f, 1.2f);
  }

  // extra pieces, more in larger rooms: what accumulates in real rooms
  struct Extra
  {
    int label;
    float hint;
    bool wall;
  };
  std::vector<Extra> extras;
  if (type == "bedroom")
    extras = {{BOX, 0, false},      {CHAIR, 0, false},  {GARBAGE_BIN, 0, false}, {LAMP, 1, false},
              {BOOKSHELF, 0, true}, {DRESSER, 0, true}, {NIGHT_STAND, 0, true}};
  else if (type == "living_room")
    extras = {{CHAIR, 0, false},    {BOX, 0, false},         {LAMP, 1, false},
              {BOOKSHELF, 0, true}, {GARBAGE_BIN, 0, false}, {DRESSER, 0, true}};
  else if (type == "office")
    extras = {{BOX, 0, false}, {CHAIR, 0, false}, {GARBAGE_BIN, 0, false}, {BOOKSHELF, 0, true}, {DRESSER, 0, true}};
  else if (type == "bathroom")
    extras = {{GARBAGE_BIN, 0, false}, {BOX, 0, false}};
  else if (type == "kitchen")
    extras = {{CHAIR, 0, false}, {BOX, 0, false}, {GARBAGE_BIN, 0, false}, {DRESSER, 0, true}};
  else if (type == "dining_room")
    extras = {{CHAIR, 0, false}, {BOX, 0, false}, {LAMP, 1, false}, {DRESSER, 0, true}, {BOOKSHELF, 0, true}};
  else
    extras = {{CHAIR, 0, false}, {BOX, 0, false}, {GARBAGE_BIN, 0, false}, {BOOKSHELF, 0, true}};
  const int n_extra = rng.uniformInt (2, 3 + static_cast<int> (R.x () * R.y () / 6.f));
  for (int k = 0; k < n_extra; ++k) {
    const Extra& e = extras[rng.uniformInt (0, static_cast<int> (extras.size ()) - 1)];
    if (e.wall)
      anyWall (e.label, e.hint);
    else
      L.freeStanding (fb.make (e.label, e.hint), nan);
  }
  // things on surfaces: boxes on tables, desks, dressers and other boxes
  const std::size_t placed = L.items.size ();
  for (std::size_t i = 0; i < placed; ++i) {
    const Item& it = L.items[i];
    if (!it.has_support || it.kind != SyntheticObjectInfo::OBJECT)
      continue;
    if ((it.label == TABLE || it.label == DESK || it.label == DRESSER || it.label == COUNTER || it.label == BOX)
        && p (it.label == BOX ? 0.25 : 0.3))
      L.onTop (fb.make (BOX), static_cast<int> (i), -1.f, -1.f, 0.5f);
  }
}

// gamma 2.2 through a table (4096 steps of linear intensity)
struct GammaTable
{
  std::array<std::uint8_t, 4097> lut;
  GammaTable ()
  {
    for (int i = 0; i <= 4096; ++i)
      lut[i] = static_cast<std::uint8_t> (std::lround (255.0 * std::pow (i / 4096.0, 1.0 / 2.2)));
  }
};

inline std::uint8_t
toByte (float v)
{
  static const GammaTable table;
  v = std::max (0.f, std::min (1.f, v));
  return table.lut[static_cast<int> (v * 4096.f + 0.5f)];
}

} // namespace

// ---------------------------------------------------------------------------------------------------------------
SyntheticSceneGenerator::SyntheticSceneGenerator (const Params& params)
{
  setParams (params);
}

void
SyntheticSceneGenerator::setParams (const Params& params)
{
  validate (params);
  params_ = params;
}

void
SyntheticSceneGenerator::validate (const Params& p)
{
  const char* where = "pcl::dss::SyntheticSceneGenerator::validate";
  if (!(p.image_scale > 0.05f && p.image_scale <= 4.f))
    DSS_THROW (InvalidInput, where, "image_scale must be in (0.05, 4]");
  if (!(p.min_room_side >= 2.f && p.min_room_side <= p.max_room_side && p.max_room_side <= 20.f))
    DSS_THROW (InvalidInput, where, "room sides need 2 <= min_room_side <= max_room_side <= 20 m");
  if (!(p.min_camera_height > 0.2f && p.min_camera_height <= p.max_camera_height && p.max_camera_height < 2.2f))
    DSS_THROW (InvalidInput, where, "camera heights need 0.2 < min <= max < 2.2 m");
  if (!(p.max_pitch_deg >= 0.f && p.max_pitch_deg <= 60.f) || !(p.max_roll_deg >= 0.f && p.max_roll_deg <= 30.f))
    DSS_THROW (InvalidInput, where, "pitch must be in [0, 60] and roll in [0, 30] degrees");
  if (p.min_visible_points < 1 || p.camera_candidates < 1 || p.camera_candidates > 100)
    DSS_THROW (InvalidInput, where, "min_visible_points >= 1 and camera_candidates in [1, 100] required");
  if (!(p.occluded_threshold >= 0.f && p.occluded_threshold <= 1.f)
      || !(p.truncated_threshold >= 0.f && p.truncated_threshold <= 1.f))
    DSS_THROW (InvalidInput, where, "occlusion / truncation thresholds must be in [0, 1]");
}

SensorType
SyntheticSceneGenerator::sensorOf (std::uint64_t index) const
{
  switch (params_.sensor) {
  case SensorMix::KINECT_V1:
    return SensorType::KINECT_V1;
  case SensorMix::KINECT_V2:
    return SensorType::KINECT_V2;
  case SensorMix::XTION:
    return SensorType::XTION;
  case SensorMix::REALSENSE:
    return SensorType::REALSENSE;
  case SensorMix::MIXED:
    break;
  }
  const float u = hashUniform (hash64 (params_.seed ^ 0x5e4503ull, index));
  if (u < 0.35f)
    return SensorType::KINECT_V2;
  if (u < 0.65f)
    return SensorType::KINECT_V1;
  if (u < 0.85f)
    return SensorType::XTION;
  return SensorType::REALSENSE;
}

std::string
SyntheticSceneGenerator::frameName (std::uint64_t index) const
{
  char buf[32];
  std::snprintf (buf, sizeof (buf), "%07llu", static_cast<unsigned long long> (index));
  return "synth_" + sensorName (sensorOf (index)) + "_" + buf;
}

bool
SyntheticSceneGenerator::isTestScene (std::uint64_t index, double test_share) const
{
  return hashUniform (hash64 (params_.seed ^ 0x7e57ull, index)) < test_share;
}

RGBDFrame
SyntheticSceneGenerator::generate (std::uint64_t scene_index, SyntheticSceneInfo* info_out) const
{
  const Params& P = params_;
  Rng rng (hash64 (P.seed, scene_index));
  const SensorType sensor = sensorOf (scene_index);
  DepthSensorModel model = DepthSensorModel::preset (sensor);
  if (P.image_scale != 1.f)
    model = model.scaled (P.image_scale);

  // ---- room
  const auto& types = sceneTypes ();
  std::array<float, 8> w;
  for (std::size_t k = 0; k < types.size (); ++k)
    w[k] = types[k].weight;
  const SceneType& st = types[rng.pick (w)];
  float lo = std::max (P.min_room_side, st.min_side), hi = std::min (P.max_room_side, st.max_side);
  if (lo > hi) {
    lo = P.min_room_side;
    hi = P.max_room_side;
  }
  // One random draw per statement from here on: C++ leaves the order in which a call's arguments are evaluated to the
  // compiler, so Eigen::Vector3f (rng.uniform (), rng.uniform (), ..) gave GCC and clang different rooms. The draws
  // below come in the order GCC evaluated those arguments (last first), so GCC scenes are unchanged.
  const float room_h = rng.uniform (2.4f, 3.1f);
  const float room_d = rng.uniform (lo, hi);
  const float room_w = rng.uniform (lo, hi);
  const Eigen::Vector3f room (room_w, room_d, room_h);

  RayCastScene scene;
  FurnitureBuilder fb (scene, rng);
  // shell materials
  SurfaceMaterial wall;
  const float wv = rng.uniform (0.55f, 0.85f);
  if (rng.bernoulli (0.6)) { // near-white, a little warm
    const float b = rng.uniform (0.85f, 1.f);
    const float g = rng.uniform (0.95f, 1.f);
    wall.albedo = Eigen::Vector3f (wv, wv * g, wv * b);
  } else {
    const float b = rng.uniform (0.6f, 1.f);
    const float g = rng.uniform (0.6f, 1.f);
    const float r = rng.uniform (0.6f, 1.f);
    wall.albedo = wv * Eigen::Vector3f (r, g, b);
  }
  wall.texture = TextureType::PLAIN;
  const int wall_m = scene.addMaterial (wall);
  int accent_m = wall_m;
  if (rng.bernoulli (0.2)) {
    SurfaceMaterial a = wall;
    const float b = rng.uniform (0.2f, 0.7f);
    const float g = rng.uniform (0.2f, 0.7f);
    const float r = rng.uniform (0.2f, 0.7f);
    a.albedo = Eigen::Vector3f (r, g, b);
    accent_m = scene.addMaterial (a);
  }
  SurfaceMaterial floor;
  const int ft = rng.pick (std::array<float, 3>{0.45f, 0.3f, 0.25f});
  if (ft == 0) { // wooden floor
    floor.albedo = Eigen::Vector3f (0.45f, 0.3f, 0.17f) * rng.uniform (0.6f, 1.3f);
    floor.albedo2 = floor.albedo * 0.7f;
    floor.texture = TextureType::PLANKS;
    floor.texture_scale = rng.uniform (0.1f, 0.2f);
    floor.specular = 0.15f;
  } else if (ft == 1) { // tiles
    const float g = rng.uniform (0.35f, 0.8f);
    floor.albedo = Eigen::Vector3f (g, g * 0.97f, g * 0.92f);
    floor.albedo2 = floor.albedo * 0.6f;
    floor.texture = TextureType::TILES;
    floor.texture_scale = rng.uniform (0.3f, 0.6f);
    floor.specular = 0.3f;
  } else { // carpet
    const float b = rng.uniform (0.15f, 0.45f);
    const float g = rng.uniform (0.15f, 0.45f);
    const float r = rng.uniform (0.15f, 0.5f);
    floor.albedo = Eigen::Vector3f (r, g, b);
    floor.albedo2 = floor.albedo * 0.75f;
    floor.texture = TextureType::NOISE;
    floor.texture_scale = 0.02f;
  }
  const int floor_m = scene.addMaterial (floor);
  SurfaceMaterial ceil;
  ceil.albedo = Eigen::Vector3f::Constant (rng.uniform (0.75f, 0.9f));
  if (rng.bernoulli (0.3)) {
    ceil.texture = TextureType::TILES;
    ceil.texture_scale = 0.6f;
    ceil.albedo2 = ceil.albedo * 0.75f;
  }
  const int ceil_m = scene.addMaterial (ceil);
  const int accent_wall = rng.uniformInt (0, 3);
  std::array<int, 6> faces = {floor_m, ceil_m, wall_m, wall_m, wall_m, wall_m};
  // shell face order: 0 floor, 1 ceiling, 2 x=0 (wall 3), 3 x=W (wall 1), 4 y=0 (wall 0), 5 y=D (wall 2)
  const int wall_face[4] = {4, 3, 5, 2};
  faces[wall_face[accent_wall]] = accent_m;
  scene.setRoom (room, faces);

  Layout layout (room, rng);

  // ---- doors (in walls, with a free zone in front), windows
  const int base_m = fb.paintedWood ();
  const int doors = rng.bernoulli (0.9) ? (rng.bernoulli (0.25) ? 2 : 1) : 0;
  for (int k = 0; k < doors; ++k) {
    Item d = fb.make (DOOR);
    const int wl = rng.uniformInt (0, 3);
    const float panel_front = d.ent.primitives[0].center.y () + d.ent.primitives[0].half_size.y ();
    // the panel's front face stands 2.5 cm proud of the wall; the rest of it is in the wall
    const float gap = -(panel_front - d.lo.y ()) + 0.025f;
    const int di = layout.onWall (d, wl, -1.f, gap, 0.f, 0.f, 6);
    if (di >= 0) {
      const float door_w = layout.items[di].hi.x () - layout.items[di].lo.x ();
      layout.keepOut (wl, layout.item_along[di], door_w + 0.1f, 0.9f);
      Item fr = fb.doorFrame (door_w, layout.items[di].hi.z ());
      layout.onWall (fr, wl, layout.item_along[di], -0.005f, 0.f, 0.f, 1);
    }
  }
  const int windows = rng.pick (std::array<float, 3>{0.35f, 0.45f, 0.2f});
  for (int k = 0; k < windows; ++k) {
    const float ww = rng.uniform (0.7f, 1.8f), wh = rng.uniform (0.9f, 1.5f);
    Item win = fb.window (ww, wh);
    const float z0 = rng.uniform (0.75f, std::max (0.8f, room.z () - wh - 0.25f));
    layout.onWall (win, rng.uniformInt (0, 3), -1.f, -0.08f, z0, 0.f, 6);
  }
  // baseboards along the walls, broken at doors
  for (int wl = 0; wl < 4; ++wl) {
    std::vector<std::pair<float, float>> gaps;
    for (std::size_t i = 0; i < layout.items.size (); ++i)
      if (layout.item_wall[i] == wl && layout.items[i].label == DOOR) {
        const float hw = 0.5f * (layout.items[i].hi.x () - layout.items[i].lo.x ()) + 0.08f;
        gaps.emplace_back (layout.item_along[i] - hw, layout.item_along[i] + hw);
      }
    std::sort (gaps.begin (), gaps.end ());
    float s = 0.f;
    const float Lw = layout.wallLength (wl);
    gaps.emplace_back (Lw, Lw);
    for (const auto& g : gaps) {
      const float e = std::min (g.first, Lw);
      if (e - s > 0.1f)
        layout.onWall (fb.baseboard (e - s - 0.004f, base_m), wl, 0.5f * (s + e), 0.f, 0.f, 0.f, 1);
      s = std::max (s, g.second);
    }
  }

  // ---- furniture
  furnish (st.name, layout, fb, rng);

  // ---- pictures / whiteboards on walls (above the furniture, where free)
  const int pictures = rng.uniformInt (0, 3);
  for (int k = 0; k < pictures; ++k) {
    const bool board = (std::string (st.name) == "office" || std::string (st.name) == "classroom"
                        || std::string (st.name) == "conference_room")
                       && rng.bernoulli (0.5);
    const float pw = board ? rng.uniform (1.2f, 2.4f) : rng.uniform (0.3f, 1.1f);
    const float ph = board ? rng.uniform (0.9f, 1.2f) : rng.uniform (0.3f, 0.8f);
    Item pic = board ? fb.whiteboard (pw, ph) : fb.picture (pw, ph);
    const float z0 = std::min (room.z () - ph - 0.15f, rng.uniform (1.1f, 1.6f));
    layout.onWall (pic, rng.uniformInt (0, 3), -1.f, 0.001f, z0, 0.f, 6);
  }
  // ceiling lights
  const int nlights = room.x () * room.y () > 18.f ? 2 : 1;
  std::vector<Eigen::Vector3f, Eigen::aligned_allocator<Eigen::Vector3f>> light_pos;
  for (int k = 0; k < nlights; ++k) {
    Item l = fb.ceilingLight (rng.uniform (0.15f, 0.3f));
    const bool along_x = room.x () >= room.y ();
    const float f = nlights == 1 ? 0.5f : (k == 0 ? 0.3f : 0.7f);
    const Eigen::Vector2f xy (along_x ? f * room.x () : 0.5f * room.x (), along_x ? 0.5f * room.y () : f * room.y ());
    l.ent.yaw = 0.f;
    l.ent.position = Eigen::Vector3f (xy.x (), xy.y (), room.z () - (l.hi.z () - l.lo.z ()) - 0.001f - l.lo.z ());
    light_pos.emplace_back (xy.x (), xy.y (), room.z () - 0.25f);
    layout.commit (std::move (l));
  }

  // ---- entities into the ray caster; instance ids: 1..6 shell faces, then items in order
  std::vector<int> item_entity (layout.items.size (), -1);
  std::vector<int> entity_item;
  for (std::size_t i = 0; i < layout.items.size (); ++i) {
    if (layout.items[i].keep_out)
      continue;
    item_entity[i] = scene.addEntity (layout.items[i].ent);
    entity_item.push_back (static_cast<int> (i));
  }

  // ---- camera: candidates, keep the one that sees a good number of objects
  const float max_pitch = P.max_pitch_deg * kPi / 180.f, max_roll = P.max_roll_deg * kPi / 180.f;
  struct CamPose
  {
    Eigen::Vector3f pos;
    float heading, pitch, roll;
  };
  auto rtiltOf = [] (float pitch, float roll) {
    // Rtilt = Rx(-pitch) * Ry(roll): forward (0, 1, 0) of the camera-like frame goes to (0, cos p, -sin p)
    Eigen::Matrix3f rx, ry;
    const float cp = std::cos (-pitch), sp = std::sin (-pitch), cr = std::cos (roll), sr = std::sin (roll);
    rx << 1.f, 0.f, 0.f, 0.f, cp, -sp, 0.f, sp, cp;
    ry << cr, 0.f, sr, 0.f, 1.f, 0.f, -sr, 0.f, cr;
    return Eigen::Matrix3f (rx * ry);
  };
  Eigen::Matrix3f flip;
  flip << 1.f, 0.f, 0.f, 0.f, 0.f, 1.f, 0.f, -1.f, 0.f; // camera (x, y, z) -> (x, z, -y)
  auto roomFromCamera = [&] (const CamPose& c) {
    const float phi = 0.5f * kPi - c.heading; // upright = Rz(phi) * (room - cam)
    return Eigen::Matrix3f (rotZ (-phi) * rtiltOf (c.pitch, c.roll) * flip);
  };
  std::vector<int> object_items;
  for (std::size_t i = 0; i < layout.items.size (); ++i)
    if (layout.items[i].kind == SyntheticObjectInfo::OBJECT)
      object_items.push_back (static_cast<int> (i));

  const CameraModel& K = model.intrinsics;
  CamPose best_pose{Eigen::Vector3f (0.5f * room.x (), 0.5f * room.y (), 1.3f), 0.f, 0.2f, 0.f};
  int best_score = std::numeric_limits<int>::min ();
  for (int c = 0; c < P.camera_candidates; ++c) {
    CamPose cp;
    const float h = rng.uniform (P.min_camera_height, P.max_camera_height);
    if (rng.bernoulli (0.6) || object_items.empty ()) { // near a wall, looking across the room
      const int wl = rng.uniformInt (0, 3);
      const float s = rng.uniform (0.4f, layout.wallLength (wl) - 0.4f);
      const Eigen::Vector2f xy
          = layout.wallOrigin (wl) + s * layout.wallAlong (wl) + rng.uniform (0.35f, 1.3f) * layout.wallInward (wl);
      const Eigen::Vector2f in = layout.wallInward (wl);
      cp.pos = Eigen::Vector3f (xy.x (), xy.y (), h);
      cp.heading = std::atan2 (in.y (), in.x ()) + rng.uniform (-0.8f, 0.8f);
    } else { // anywhere, looking at some object
      const float y = rng.uniform (0.4f, room.y () - 0.4f);
      const float x = rng.uniform (0.4f, room.x () - 0.4f);
      cp.pos = Eigen::Vector3f (x, y, h);
      const Item& o = layout.items[object_items[rng.uniformInt (0, static_cast<int> (object_items.size ()) - 1)]];
      const Eigen::Vector3f oc = o.ent.toRoom (0.5f * (o.lo + o.hi));
      cp.heading = std::atan2 (oc.y () - cp.pos.y (), oc.x () - cp.pos.x ()) + rng.uniform (-0.35f, 0.35f);
    }
    cp.pitch = rng.uniform (0.f, max_pitch);
    cp.roll = rng.uniform (-max_roll, max_roll);
    // the camera must stand in free space
    bool blocked = false;
    for (const Item& it : layout.items) {
      if (it.keep_out)
        continue;
      Layout::Footprint f = Layout::footprint (it);
      const Eigen::Vector2f d = cp.pos.head<2> () - f.c;
      if (std::abs (d.dot (f.u)) < f.hx + 0.3f && std::abs (d.dot (f.v)) < f.hy + 0.3f && f.z1 > 0.3f
          && f.z0 < cp.pos.z () + 0.2f) {
        blocked = true;
        break;
      }
    }
    if (blocked)
      continue;
    const Eigen::Matrix3f Rc = roomFromCamera (cp);
    // score: objects whose centre is in view and not hidden
    int seen = 0;
    float nearest = std::numeric_limits<float>::infinity ();
    for (int oi : object_items) {
      const Item& o = layout.items[oi];
      const Eigen::Vector3f oc = o.ent.toRoom (0.5f * (o.lo + o.hi));
      const Eigen::Vector3f pc = Rc.transpose () * (oc - cp.pos);
      if (pc.z () < 0.5f || pc.z () > 6.f)
        continue;
      const Eigen::Vector2f uv = K.project (pc);
      if (uv.x () < 0.f || uv.y () < 0.f || uv.x () >= K.width || uv.y () >= K.height)
        continue;
      RayHit hit;
      const Eigen::Vector3f dir = oc - cp.pos;
      if (scene.intersect (cp.pos, dir, 0.f, 1.f, hit) && hit.entity != item_entity[oi] && hit.t < 0.97f)
        continue;
      ++seen;
      nearest = std::min (nearest, pc.z ());
    }
    // also: not facing a wall at arm's length
    RayHit fwd;
    const Eigen::Vector3f axis = Rc.col (2);
    const bool close_wall = scene.intersect (cp.pos, axis, 0.f, 1.2f, fwd);
    const int score = -std::abs (seen - 10) * 10 - (close_wall ? 50 : 0) - (nearest < 0.9f ? 25 : 0);
    if (score > best_score) {
      best_score = score;
      best_pose = cp;
    }
  }

  // ---- render
  const Eigen::Matrix3f Rc = roomFromCamera (best_pose);
  RayCastOptions ro;
  ro.ambient = rng.uniform (0.18f, 0.32f);
  ro.projector_baseline = (P.sensor_effects && model.disparity_based) ? model.baseline : 0.f;
  const int tint = rng.uniformInt (0, 2);
  const Eigen::Vector3f light_color = tint == 0   ? Eigen::Vector3f (1.f, 0.9f, 0.75f)
                                      : tint == 1 ? Eigen::Vector3f (1.f, 1.f, 1.f)
                                                  : Eigen::Vector3f (0.9f, 0.95f, 1.f);
  for (const auto& lp : light_pos) {
    PointLight l;
    l.position = lp;
    l.color = light_color * (6.f + 0.8f * room.x () * room.y () / nlights) * rng.uniform (0.8f, 1.2f);
    ro.lights.push_back (l);
  }
  // scratch buffers reused by the thread (large fresh allocations cost page faults on every frame)
  thread_local RenderBuffers rb;
  thread_local std::vector<float> ir;
  scene.render (K, Rc, best_pose.pos, ro, rb);
  const int W = K.width, H = K.height;
  const std::size_t N = static_cast<std::size_t> (W) * H;

  // ---- depth sensor
  ir.assign (N, 0.f);
  for (std::size_t i = 0; i < N; ++i)
    if (rb.material[i] >= 0)
      ir[i] = scene.materials ()[rb.material[i]].ir_absorption;
  const std::uint64_t noise_seed = hash64 (rng.next (), scene_index);
  std::vector<float> depth;
  if (P.sensor_effects) {
    IdealDepthInput in;
    in.width = W;
    in.height = H;
    in.depth = rb.depth.data ();
    in.cos_incidence = rb.cos_incidence.data ();
    in.ir_absorption = ir.data ();
    in.shadow = rb.projector_shadow.data ();
    simulateDepthSensor (model, in, noise_seed, depth);
  } else {
    depth = rb.depth;
    for (float& z : depth)
      if (z > model.max_range)
        z = 0.f;
  }

  // ---- colour: auto exposure, white balance, vignetting, noise, gamma
  RGBDFrame frame;
  frame.color_width = W;
  frame.color_height = H;
  frame.rgb.assign (3 * N, 0);
  {
    std::vector<float> lum;
    lum.reserve (N / 5 + 1);
    for (std::size_t i = 0; i < N; i += 5)
      lum.push_back (0.3f * rb.color[3 * i] + 0.59f * rb.color[3 * i + 1] + 0.11f * rb.color[3 * i + 2]);
    std::nth_element (lum.begin (), lum.begin () + (lum.size () * 9) / 10, lum.end ());
    const float p90 = std::max (1e-4f, lum[(lum.size () * 9) / 10]);
    const float exposure = rng.uniform (0.6f, 0.85f) / p90;
    const float wb_b = rng.uniform (0.94f, 1.06f);
    const float wb_r = rng.uniform (0.94f, 1.06f);
    const Eigen::Vector3f wb (wb_r, 1.f, wb_b);
    const float noise = P.color_noise ? rng.uniform (0.008f, 0.025f) : 0.f;
    const float vig = P.color_noise ? rng.uniform (0.1f, 0.3f) : 0.f;
    const float cx = 0.5f * W, cy = 0.5f * H, r2max = cx * cx + cy * cy;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const std::size_t i = static_cast<std::size_t> (v) * W + u;
        const float r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2max;
        const float g = exposure * (1.f - vig * r2);
        for (int ch = 0; ch < 3; ++ch) {
          float c = rb.color[3 * i + ch] * g * wb[ch];
          c = c / (1.f + 0.25f * c); // soft shoulder
          c *= 1.25f;
          if (noise > 0.f) {
            const float n = hashUniform (hash64 (noise_seed ^ 0xc0104ull, 3 * i + ch))
                            + hashUniform (hash64 (noise_seed ^ 0xc0105ull, 3 * i + ch)) - 1.f;
            c += noise * 2.f * n * (0.4f + std::sqrt (std::max (c, 0.f)));
          }
          frame.rgb[3 * i + ch] = toByte (c);
        }
      }
  }

  // ---- ground truth and side information
  frame.name = frameName (scene_index);
  frame.scene_type = st.name;
  frame.camera = K;
  frame.camera.Rtilt = rtiltOf (best_pose.pitch, best_pose.roll);
  frame.camera.pixel_offset = 1.f;
  frame.depth = std::move (depth);

  const float phi = 0.5f * kPi - best_pose.heading;
  const Eigen::Matrix3f up_from_room = rotZ (phi);
  auto toUpright
      = [&] (const Eigen::Vector3f& p_room) { return Eigen::Vector3f (up_from_room * (p_room - best_pose.pos)); };

  SyntheticSceneInfo info;
  info.scene_index = scene_index;
  info.sensor = sensor;
  info.scene_type = st.name;
  info.room_size = room;
  info.room_yaw = std::atan2 (std::sin (phi), std::cos (phi));
  info.camera_height = best_pose.pos.z ();
  info.camera_pitch = best_pose.pitch;
  info.camera_roll = best_pose.roll;
  // shell faces
  static const char* face_names[6] = {"floor", "ceiling", "wall", "wall", "wall", "wall"};
  for (int f = 0; f < 6; ++f) {
    SyntheticObjectInfo o;
    o.instance_id = f + 1;
    o.kind = SyntheticObjectInfo::STRUCTURE;
    o.name = face_names[f];
    Eigen::Vector3f c = 0.5f * room, hs = 0.5f * room;
    const int axis = f < 2 ? 2 : (f < 4 ? 0 : 1);
    const bool at_max = (f % 2) == 1;
    c[axis] = at_max ? room[axis] + 0.005f : -0.005f;
    hs[axis] = 0.005f;
    o.box = OrientedBox3D::fromYaw (toUpright (c), phi, hs);
    o.box.name = o.name;
    info.objects.push_back (o);
  }
  std::vector<int> item_instance (layout.items.size (), 0);
  for (std::size_t i = 0; i < layout.items.size (); ++i) {
    if (layout.items[i].keep_out)
      continue;
    const Item& it = layout.items[i];
    SyntheticObjectInfo o;
    o.instance_id = static_cast<int> (info.objects.size ()) + 1;
    item_instance[i] = o.instance_id;
    o.kind = it.kind;
    o.label = it.kind == SyntheticObjectInfo::OBJECT ? it.label : 0;
    o.name = it.name;
    const Eigen::Vector3f lc = 0.5f * (it.lo + it.hi);
    o.box = OrientedBox3D::fromYaw (toUpright (it.ent.toRoom (lc)), it.ent.yaw + phi, 0.5f * (it.hi - it.lo), o.label);
    o.box.name = it.name;
    const int e = item_entity[i];
    o.visible_pixels = rb.first_hits[e];
    o.unoccluded_pixels = rb.coverage[e];
    info.objects.push_back (o);
  }
  for (std::size_t i = 0; i < layout.items.size (); ++i)
    if (item_instance[i] > 0 && layout.items[i].parent >= 0)
      info.objects[item_instance[i] - 1].parent = item_instance[layout.items[i].parent];

  info.instance_ids.assign (N, 0);
  std::size_t missing = 0;
  for (std::size_t i = 0; i < N; ++i) {
    const std::int32_t e = rb.entity[i];
    int id = 0;
    if (e == std::numeric_limits<std::int32_t>::min ())
      id = 0;
    else if (e < 0)
      id = -e; // shell face f = -1 - e -> id f + 1
    else
      id = item_instance[entity_item[e]];
    info.instance_ids[i] = static_cast<std::uint16_t> (id);
    if (id > 0 && id <= 6) // shell faces are no ray-caster entities: count their first hits here
      ++info.objects[id - 1].visible_pixels;
    if (frame.depth[i] > 0.f) {
      if (id > 0)
        ++info.objects[id - 1].visible_points;
    } else
      ++missing;
  }
  info.missing_depth = static_cast<float> (missing) / static_cast<float> (N);

  const int min_points
      = std::max (1, static_cast<int> (std::lround (P.min_visible_points * P.image_scale * P.image_scale)));
  const Eigen::Matrix3f cam_from_up = frame.camera.cameraToUpright ().transpose ();
  for (auto& o : info.objects) {
    if (o.kind == SyntheticObjectInfo::STRUCTURE)
      continue;
    o.occlusion = o.unoccluded_pixels > 0 ? 1.f - static_cast<float> (o.visible_pixels) / o.unoccluded_pixels : 0.f;
    // truncation: share of a 6^3 sample grid of the amodal box outside the image (or behind the camera)
    int outside = 0, total = 0;
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b)
        for (int c = 0; c < 6; ++c) {
          const Eigen::Vector3f l ((a + 0.5f) / 3.f - 1.f, (b + 0.5f) / 3.f - 1.f, (c + 0.5f) / 3.f - 1.f);
          const Eigen::Vector3f p_up = o.box.centroid + o.box.basis.transpose () * l.cwiseProduct (o.box.half_size);
          const Eigen::Vector3f pc = cam_from_up * p_up;
          ++total;
          if (pc.z () < 0.1f) {
            ++outside;
            continue;
          }
          const Eigen::Vector2f uv = K.project (pc);
          if (uv.x () < -0.5f || uv.y () < -0.5f || uv.x () > W - 0.5f || uv.y () > H - 0.5f)
            ++outside;
        }
    o.truncation = static_cast<float> (outside) / total;
    o.occluded = o.occlusion > P.occluded_threshold;
    o.truncated = o.truncation > P.truncated_threshold;
    if (o.kind == SyntheticObjectInfo::OBJECT && o.visible_points >= min_points) {
      o.box_index = static_cast<int> (frame.boxes.size ());
      frame.boxes.push_back (o.box);
    }
  }

  if (info_out)
    *info_out = std::move (info);
  return frame;
}

} // namespace dss
} // namespace pcl
