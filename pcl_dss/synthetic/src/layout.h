/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_synthetic: the room layout the generator places items in (no overlap, against walls, on top
// of each other) and the furnishing of a room after its type.

#include "furniture.h"
#include "random.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace synth_detail {

constexpr float kPi = 3.14159265358979f;

/** yaw that turns an entity's local +y (its front) into the room direction \a dir */
inline float
yawFacing (const Eigen::Vector2f& dir)
{
  return std::atan2 (-dir.x (), dir.y ());
}

inline Eigen::Matrix3f
rotZ (float a)
{
  const float c = std::cos (a), s = std::sin (a);
  Eigen::Matrix3f r;
  r << c, -s, 0.f, s, c, 0.f, 0.f, 0.f, 1.f;
  return r;
}

/** Scale an unplaced item uniformly about its frame origin (the centre of its footprint on its bottom). */
inline void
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

/** The furnishing rules' probabilities and counts that differ between the class mixes. NATURAL holds the rules'
 * original values; BALANCED gives the rare classes (bathtub, toilet, sink, counter, sofa, tv, bed, night stand) more
 * room and chairs and boxes less. A rule draws the same random numbers under both (a probability or a range
 * changes, never whether a draw happens); steps only BALANCED takes are gated by \a balanced, never by a draw, so
 * NATURAL scenes stay bit for bit what they were. */
struct FurnishRules
{
  bool balanced;
  // bedroom
  double night_stand_left, night_stand_right, bedroom_desk, bedroom_chair, bedroom_sofa, bedroom_tv;
  // living room
  int sofa_pillows_min;
  double arm_chair, tv_on_stand, tv_on_wall, living_chair;
  // bathroom
  double bathtub, vanity, double_sink, bathroom_bin;
  // kitchen
  double kitchen_sink, second_counter, kitchen_table;
  // dining and conference rooms: chairs around the table, a TV on a wall
  int dining_chairs_max, conference_chairs_max;
  double dining_tv, conference_tv;
  // boxes on tables, desks, dressers, counters / on boxes
  double box_on_furniture, box_on_box;
};

/** The rules of \a mix. */
const FurnishRules&
furnishRules (SyntheticSceneGenerator::ClassMix mix);

/** Furnish the room \a L after its type \a type (a name of the generator's scene types) by \a rules: furniture of
 * the type, extra pieces by the room's area, boxes on surfaces. Draws from \a rng in a fixed order. */
void
furnish (const std::string& type, const FurnishRules& rules, Layout& L, FurnitureBuilder& fb, Rng& rng);

/** Materials of walls (one may get an accent colour), floor (wood, tiles or carpet) and ceiling; the room shell
 * of size \a room into \a scene. */
void
paintShell (const Eigen::Vector3f& room, RayCastScene& scene, Rng& rng);

/** Doors (in walls, with a free zone in front, and a frame) and windows. */
void
addDoorsAndWindows (const Eigen::Vector3f& room, Layout& layout, FurnitureBuilder& fb, Rng& rng);

/** Baseboards along the walls, broken at doors, in material \a base_m. */
void
addBaseboards (Layout& layout, FurnitureBuilder& fb, int base_m);

/** Pictures / whiteboards (in rooms of type office, classroom, conference_room) on walls, where free. */
void
addPictures (const std::string& type, const Eigen::Vector3f& room, Layout& layout, FurnitureBuilder& fb, Rng& rng);

/** Ceiling lights (one, two in rooms over 18 m^2); returns the lights' positions (m, room frame). */
std::vector<Eigen::Vector3f, Eigen::aligned_allocator<Eigen::Vector3f>>
addCeilingLights (const Eigen::Vector3f& room, Layout& layout, FurnitureBuilder& fb, Rng& rng);

} // namespace synth_detail
} // namespace dss
} // namespace pcl
