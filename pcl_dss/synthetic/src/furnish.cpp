/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layout.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace pcl {
namespace dss {
namespace synth_detail {

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN ();

/** An extra piece: its class, the variant hint of FurnitureBuilder::make, against a wall or free-standing. */
struct Extra
{
  int label;
  float hint;
  bool wall;
};

/** The classes the extra pieces of a room of type \a type are drawn from. NATURAL: what accumulates in real rooms;
 * BALANCED: the room's rarer classes instead of chairs and boxes (still only what belongs in such a room). */
std::vector<Extra>
extraClasses (const std::string& type, bool balanced)
{
  if (balanced) {
    if (type == "bedroom")
      return {{NIGHT_STAND, 0, true}, {LAMP, 1, false}, {DRESSER, 0, true},
              {BOOKSHELF, 0, true},   {SOFA, 0, true},  {GARBAGE_BIN, 0, false}};
    if (type == "living_room")
      return {{SOFA, 0, true},    {LAMP, 1, false},     {NIGHT_STAND, 0, true},
              {DRESSER, 0, true}, {BOOKSHELF, 0, true}, {GARBAGE_BIN, 0, false}};
    if (type == "office")
      return {{BOOKSHELF, 0, true}, {DRESSER, 0, true}, {GARBAGE_BIN, 0, false}, {LAMP, 1, false}, {BOX, 0, false}};
    if (type == "bathroom") // a second toilet or a pedestal sink, as in public washrooms
      return {{TOILET, 0, true}, {SINK, 1, true}, {GARBAGE_BIN, 0, false}};
    if (type == "kitchen")
      return {{COUNTER, 0, true}, {GARBAGE_BIN, 0, false}, {DRESSER, 0, true}, {BOX, 0, false}};
    if (type == "dining_room")
      return {{DRESSER, 0, true}, {BOOKSHELF, 0, true}, {LAMP, 1, false}, {GARBAGE_BIN, 0, false}};
    return {{GARBAGE_BIN, 0, false}, {BOOKSHELF, 0, true}, {BOX, 0, false}, {DRESSER, 0, true}};
  }
  if (type == "bedroom")
    return {{BOX, 0, false},      {CHAIR, 0, false},  {GARBAGE_BIN, 0, false}, {LAMP, 1, false},
            {BOOKSHELF, 0, true}, {DRESSER, 0, true}, {NIGHT_STAND, 0, true}};
  if (type == "living_room")
    return {{CHAIR, 0, false},    {BOX, 0, false},         {LAMP, 1, false},
            {BOOKSHELF, 0, true}, {GARBAGE_BIN, 0, false}, {DRESSER, 0, true}};
  if (type == "office")
    return {{BOX, 0, false}, {CHAIR, 0, false}, {GARBAGE_BIN, 0, false}, {BOOKSHELF, 0, true}, {DRESSER, 0, true}};
  if (type == "bathroom")
    return {{GARBAGE_BIN, 0, false}, {BOX, 0, false}};
  if (type == "kitchen")
    return {{CHAIR, 0, false}, {BOX, 0, false}, {GARBAGE_BIN, 0, false}, {DRESSER, 0, true}};
  if (type == "dining_room")
    return {{CHAIR, 0, false}, {BOX, 0, false}, {LAMP, 1, false}, {DRESSER, 0, true}, {BOOKSHELF, 0, true}};
  return {{CHAIR, 0, false}, {BOX, 0, false}, {GARBAGE_BIN, 0, false}, {BOOKSHELF, 0, true}};
}

/** The furnishing of one room: one method per room type, the extras and the boxes on surfaces.
 *
 * As in generate(): at most one random draw among a call's arguments (make() draws too), the others drawn first
 * into locals, last argument first, the order GCC evaluated them in. */
class Furnisher
{
public:
  Furnisher (const FurnishRules& rules, Layout& layout, FurnitureBuilder& fb, Rng& rng)
      : R_ (rules), L_ (layout), fb_ (fb), rng_ (rng), room_ (layout.room ()),
        mid_lo_ (0.25f * room_.x (), 0.25f * room_.y ()), mid_hi_ (0.75f * room_.x (), 0.75f * room_.y ())
  {}

  void
  bedroom ();
  void
  livingRoom ();
  void
  office ();
  void
  bathroom ();
  void
  kitchen ();
  void
  diningRoom ();
  void
  conferenceRoom ();
  void
  classroom ();
  void
  extras (const std::string& type);
  void
  boxesOnSurfaces ();

private:
  bool
  chance (double prob)
  {
    return rng_.bernoulli (prob);
  }
  int
  randWall ()
  {
    return rng_.uniformInt (0, 3);
  }
  int
  anyWall (int label, float hint = 0.f, float jitter = 0.06f);
  void
  tvOnWall (int wall, float z_lo, float z_hi);
  int
  freeStanding (int label, float hint = 0.f);
  void
  deskWithChair (int desk, bool monitors);
  void
  tableWithChairs (int table, int chairs);
  int
  tvOn (int stand, float fy, float jitter);
  void
  pillowsOn (int bed);

  const FurnishRules& R_;
  Layout& L_;
  FurnitureBuilder& fb_;
  Rng& rng_;
  const Eigen::Vector3f& room_;
  const Eigen::Vector2f mid_lo_, mid_hi_; ///< the middle half of the room (tables)
};

/** Against a random wall. */
int
Furnisher::anyWall (int label, float hint, float jitter)
{
  const int wall = randWall ();
  return L_.onWall (fb_.make (label, hint), wall, -1.f, 0.02f, 0.f, jitter);
}

/** A wall-mounted TV at a height in [z_lo, z_hi] on wall \a wall (< 0: a random wall). */
void
Furnisher::tvOnWall (int wall, float z_lo, float z_hi)
{
  const float z = rng_.uniform (z_lo, z_hi);
  const int w = wall >= 0 ? wall : randWall ();
  L_.onWall (fb_.make (TV, 1.f), w, -1.f, 0.02f, z);
}

/** Free-standing anywhere, random yaw. */
int
Furnisher::freeStanding (int label, float hint)
{
  return L_.freeStanding (fb_.make (label, hint), kNaN);
}

/** A chair at desk \a desk (none: nothing), monitors, a lamp and a box on it. */
void
Furnisher::deskWithChair (int desk, bool monitors)
{
  if (desk < 0)
    return;
  const float dw = L_.items[desk].hi.x () - L_.items[desk].lo.x ();
  const float dd = 0.5f * (L_.items[desk].hi.y () - L_.items[desk].lo.y ());
  const float lateral = rng_.uniform (-0.2f, 0.2f) * dw;
  L_.chairAt (fb_.make (CHAIR), desk, lateral, Eigen::Vector2f (0.f, 1.f), dd);
  if (monitors && chance (0.8)) {
    const int n = chance (0.25) ? 2 : 1;
    for (int k = 0; k < n; ++k) {
      const float fx = n == 1 ? rng_.uniform (0.3f, 0.7f) : (k == 0 ? 0.2f : 0.8f);
      L_.onTop (fb_.make (MONITOR), desk, fx, 0.05f, 0.25f);
    }
  }
  if (chance (0.2)) {
    const float fx = chance (0.5) ? 0.f : 1.f;
    L_.onTop (fb_.make (LAMP), desk, fx, 0.1f, 0.3f);
  }
  if (chance (0.2))
    L_.onTop (fb_.make (BOX), desk, -1.f, -1.f, 0.5f);
}

/** \a chairs chairs around table \a table, sides in turn. */
void
Furnisher::tableWithChairs (int table, int chairs)
{
  if (table < 0)
    return;
  const Item& t = L_.items[table];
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
    L_.chairAt (fb_.make (CHAIR), table, lat, dir, long_side ? hy : hx);
  }
}

/** A TV on a stand, shrunk to the stand's width if need be. */
int
Furnisher::tvOn (int stand, float fy, float jitter)
{
  if (stand < 0 || !L_.items[stand].has_support)
    return -1;
  Item tv = fb_.make (TV);
  const float room_w = L_.items[stand].sup_hi.x () - L_.items[stand].sup_lo.x () - 0.04f;
  const float w = tv.hi.x () - tv.lo.x ();
  if (w > room_w) {
    if (room_w < 0.6f * w)
      return -1;
    scaleItem (tv, room_w / w);
  }
  return L_.onTop (tv, stand, 0.5f, fy, jitter);
}

/** One to three pillows at the head of bed \a bed. */
void
Furnisher::pillowsOn (int bed)
{
  const float bwid = L_.items[bed].hi.x () - L_.items[bed].lo.x ();
  const int np = (bwid > 1.3f ? 2 : 1) + (chance (0.3) ? 1 : 0) - (chance (0.15) ? 1 : 0);
  for (int k = 0; k < np; ++k)
    L_.onTop (fb_.make (PILLOW), bed, np == 1 ? 0.5f : static_cast<float> (k) / (np - 1), 0.1f, 0.15f);
}

void
Furnisher::bedroom ()
{
  const int bw = randWall ();
  const float bed_along = L_.wallLength (bw) * rng_.uniform (0.35f, 0.65f);
  const int bed = L_.onWall (fb_.make (BED), bw, bed_along, 0.02f, 0.f, 0.f, 8);
  if (bed >= 0) {
    for (int side = -1; side <= 1; side += 2)
      if (chance (side < 0 ? R_.night_stand_left : R_.night_stand_right)) {
        const float gap = rng_.uniform (0.02f, 0.12f);
        const int ns = L_.beside (fb_.make (NIGHT_STAND), bed, side, gap);
        if (ns >= 0 && chance (0.65))
          L_.onTop (fb_.make (LAMP), ns, -1.f, 0.2f, 0.3f);
        if (ns >= 0 && chance (0.15))
          L_.onTop (fb_.make (BOX), ns, -1.f, -1.f, 0.4f);
      }
    pillowsOn (bed);
    if (R_.balanced && chance (0.35)) { // twin beds (hotel and guest rooms), on the same wall
      const int twin = L_.onWall (fb_.make (BED), bw, -1.f, 0.02f, 0.f);
      if (twin >= 0)
        pillowsOn (twin);
    }
  }
  if (chance (0.65)) {
    const int dr = anyWall (DRESSER);
    if (dr >= 0) {
      const double r = rng_.uniform ();
      if (r < 0.3)
        tvOn (dr, 0.3f, 0.1f);
      else if (r < 0.6)
        L_.onTop (fb_.make (LAMP), dr, -1.f, 0.2f, 0.3f);
      else if (r < 0.85)
        L_.onTop (fb_.make (BOX), dr, -1.f, -1.f, 0.4f);
    }
  }
  if (chance (R_.bedroom_desk))
    deskWithChair (anyWall (DESK), true);
  if (chance (R_.bedroom_chair))
    freeStanding (CHAIR);
  if (chance (0.25))
    anyWall (BOOKSHELF);
  if (chance (0.35))
    freeStanding (GARBAGE_BIN);
  for (int k = 0, n = rng_.uniformInt (0, 2); k < n; ++k)
    freeStanding (BOX);
  if (chance (R_.bedroom_sofa))
    anyWall (SOFA);
  if (chance (R_.bedroom_tv)) // BALANCED: on the wall opposite the bed, facing it
    tvOnWall (R_.balanced && bed >= 0 ? (bw + 2) % 4 : -1, 1.0f, 1.4f);
  if (chance (0.15))
    freeStanding (LAMP, 1.f);
}

void
Furnisher::livingRoom ()
{
  const int sw = randWall ();
  const float sofa_along = L_.wallLength (sw) * rng_.uniform (0.3f, 0.7f);
  const int sofa = L_.onWall (fb_.make (SOFA), sw, sofa_along, 0.03f, 0.f, 0.04f);
  if (sofa >= 0) {
    const int np = rng_.uniformInt (R_.sofa_pillows_min, 3);
    for (int k = 0; k < np; ++k) {
      const float fx = np == 1 ? rng_.uniform (0.f, 1.f) : static_cast<float> (k) / (np - 1);
      L_.onTop (fb_.make (PILLOW, 1.f), sofa, fx, 0.1f, 0.2f);
    }
    // coffee table in front of the sofa
    const Item& s = L_.items[sofa];
    const Eigen::Vector2f front (-std::sin (s.ent.yaw), std::cos (s.ent.yaw));
    Item ct = fb_.make (TABLE, 1.f);
    const Eigen::Vector3f sc = s.ent.toRoom (0.5f * (s.lo + s.hi));
    const float dist = 0.5f * (s.hi.y () - s.lo.y ()) + 0.5f * (ct.hi.y () - ct.lo.y ()) + rng_.uniform (0.3f, 0.55f);
    const int table = L_.atPose (ct, sc.head<2> () + dist * front, s.ent.yaw + rng_.uniform (-0.1f, 0.1f));
    if (table >= 0) {
      if (chance (0.3))
        L_.onTop (fb_.make (BOX), table, -1.f, -1.f, 0.6f);
      // arm chairs at the table's ends
      for (int side = -1; side <= 1; side += 2)
        if (chance (R_.arm_chair)) {
          const float hx = 0.5f * (L_.items[table].hi.x () - L_.items[table].lo.x ());
          L_.chairAt (fb_.make (CHAIR), table, 0.f, Eigen::Vector2f (static_cast<float> (side), 0.f), hx + 0.25f);
        }
    }
    if (chance (0.5)) {
      const float gap = rng_.uniform (0.05f, 0.3f);
      const int side = chance (0.5) ? 1 : -1;
      L_.beside (fb_.make (LAMP, 1.f), sofa, side, gap);
    }
    // tv on the opposite wall
    const int ow = (sw + 2) % 4;
    if (chance (R_.tv_on_stand)) {
      const int stand = L_.onWall (fb_.make (DRESSER), ow, -1.f, 0.02f, 0.f);
      if (stand >= 0)
        tvOn (stand, 0.3f, 0.05f);
    } else if (chance (R_.tv_on_wall))
      tvOnWall (ow, 0.9f, 1.3f);
    if (R_.balanced && chance (0.5)) { // a second sofa against a side wall, facing across
      const int side_wall = (sw + (chance (0.5) ? 1 : 3)) % 4;
      L_.onWall (fb_.make (SOFA), side_wall, -1.f, 0.03f, 0.f, 0.04f);
    }
  } else
    freeStanding (SOFA);
  if (chance (0.4))
    anyWall (BOOKSHELF);
  if (chance (R_.living_chair))
    freeStanding (CHAIR);
  if (chance (0.2)) {
    const int st = anyWall (NIGHT_STAND); // side table
    if (st >= 0 && chance (0.6))
      L_.onTop (fb_.make (LAMP), st, -1.f, -1.f, 0.3f);
  }
  if (chance (0.3))
    freeStanding (BOX);
  if (chance (0.15))
    freeStanding (GARBAGE_BIN);
}

void
Furnisher::office ()
{
  const int desks = rng_.uniformInt (1, 4);
  for (int k = 0; k < desks; ++k)
    deskWithChair (anyWall (DESK, 0.f, 0.05f), true);
  for (int k = 0, n = rng_.uniformInt (0, 2); k < n; ++k)
    anyWall (BOOKSHELF);
  if (chance (0.7))
    freeStanding (GARBAGE_BIN);
  if (chance (0.25))
    anyWall (DRESSER);
  if (chance (0.25)) {
    const int t = L_.freeStanding (fb_.make (TABLE), mid_lo_, mid_hi_, kNaN);
    tableWithChairs (t, rng_.uniformInt (1, 4));
  }
  for (int k = 0, n = rng_.uniformInt (0, 2); k < n; ++k)
    freeStanding (BOX);
  if (chance (0.2))
    freeStanding (CHAIR);
  if (chance (0.1))
    freeStanding (LAMP, 1.f);
}

void
Furnisher::bathroom ()
{
  const int tw = randWall ();
  if (chance (R_.bathtub)) { // bathtub in a corner of wall tw (BALANCED: or of the next walls, where it fits)
    const Item tub = fb_.make (BATHTUB);
    const float half = 0.5f * (tub.hi.x () - tub.lo.x ());
    for (int k = 0, placed = -1; k < (R_.balanced ? 4 : 1) && placed < 0; ++k) {
      const int w = (tw + k) % 4;
      const float along = chance (0.5) ? half + 0.02f : L_.wallLength (w) - half - 0.02f;
      placed = L_.onWall (tub, w, along, 0.02f, 0.f, 0.f, 1);
    }
  }
  anyWall (TOILET, 0.f, 0.f);
  if (chance (R_.vanity)) {
    const float cw = rng_.uniform (0.8f, 1.6f);
    const int vanity = anyWall (COUNTER, cw, 0.f);
    if (vanity >= 0) {
      const int ns = cw > 1.3f && chance (R_.double_sink) ? 2 : 1;
      for (int k = 0; k < ns; ++k)
        L_.onTop (fb_.make (SINK), vanity, ns == 1 ? 0.5f : (k == 0 ? 0.1f : 0.9f), 0.2f, 0.f);
      if (chance (0.2))
        L_.onTop (fb_.make (BOX), vanity, -1.f, -1.f, 0.4f);
    }
  } else
    anyWall (SINK, 1.f, 0.f);
  if (chance (R_.bathroom_bin))
    freeStanding (GARBAGE_BIN);
  if (chance (0.15))
    freeStanding (BOX);
  if (chance (0.1))
    anyWall (DRESSER);
}

void
Furnisher::kitchen ()
{
  const int cw = randWall ();
  const float len = std::min (L_.wallLength (cw) - 0.1f, rng_.uniform (1.6f, 3.2f));
  const int counter = L_.onWall (fb_.make (COUNTER, len), cw, -1.f, 0.02f, 0.f, 0.f, 6);
  if (counter >= 0 && chance (R_.kitchen_sink)) {
    const float fx = rng_.uniform (0.2f, 0.8f);
    L_.onTop (fb_.make (SINK), counter, fx, 0.2f, 0.f);
  }
  if (counter >= 0 && chance (0.35))
    L_.onTop (fb_.make (BOX), counter, -1.f, -1.f, 0.5f);
  if (chance (R_.second_counter)) {
    const int w2 = (cw + (chance (0.5) ? 1 : 3)) % 4;
    const float l2 = std::min (L_.wallLength (w2) - 0.8f, rng_.uniform (1.5f, 2.5f));
    if (l2 > 1.f)
      L_.onWall (fb_.make (COUNTER, l2), w2, -1.f, 0.02f, 0.f);
  }
  if (chance (R_.kitchen_table)) {
    const int t = L_.freeStanding (fb_.make (TABLE), mid_lo_, mid_hi_, kNaN);
    tableWithChairs (t, rng_.uniformInt (1, 4));
  }
  if (chance (0.7))
    freeStanding (GARBAGE_BIN);
  if (chance (0.3))
    freeStanding (BOX);
  if (chance (0.1))
    anyWall (DRESSER);
}

void
Furnisher::diningRoom ()
{
  const float table_yaw = chance (0.7) ? rng_.uniformInt (0, 3) * 0.5f * kPi : kNaN;
  const int t = L_.freeStanding (fb_.make (TABLE), mid_lo_, mid_hi_, table_yaw);
  tableWithChairs (t, rng_.uniformInt (2, R_.dining_chairs_max));
  if (t >= 0 && chance (0.25))
    L_.onTop (fb_.make (LAMP), t, -1.f, -1.f, 0.3f);
  if (chance (0.6)) {
    const int dr = anyWall (DRESSER);
    if (dr >= 0 && chance (0.5))
      L_.onTop (fb_.make (chance (0.5) ? LAMP : BOX), dr, -1.f, 0.2f, 0.3f);
  }
  if (chance (0.3))
    freeStanding (LAMP, 1.f);
  if (chance (0.2))
    anyWall (BOOKSHELF);
  if (chance (R_.dining_tv))
    tvOnWall (-1, 1.0f, 1.4f);
  if (chance (0.3))
    freeStanding (CHAIR);
}

void
Furnisher::conferenceRoom ()
{
  const float table_yaw = rng_.uniformInt (0, 1) * 0.5f * kPi;
  const int t = L_.freeStanding (fb_.make (TABLE, 2.f), mid_lo_, mid_hi_, table_yaw, 20);
  tableWithChairs (t, rng_.uniformInt (4, R_.conference_chairs_max));
  if (t >= 0 && chance (0.3))
    L_.onTop (fb_.make (MONITOR), t, -1.f, -1.f, 0.5f);
  if (chance (R_.conference_tv))
    tvOnWall (-1, 1.0f, 1.4f);
  if (chance (0.5))
    freeStanding (GARBAGE_BIN);
  if (chance (0.2))
    freeStanding (BOX);
  if (chance (0.3))
    anyWall (BOOKSHELF);
}

/** Rows of small desks facing the front wall, a teacher's desk. */
void
Furnisher::classroom ()
{
  const int front = randWall ();
  const Eigen::Vector2f face = -L_.wallInward (front); // students look at the front wall
  const float yaw = yawFacing (-face);                 // desk front (+y) towards the students' chairs
  const int rows = rng_.uniformInt (2, 3), cols = rng_.uniformInt (2, 4);
  const float Lw = L_.wallLength (front), depth = (front % 2 == 0) ? room_.y () : room_.x ();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const float along = (c + 0.5f) * Lw / cols + rng_.uniform (-0.1f, 0.1f);
      const float in = 1.8f + r * (depth - 2.4f) / rows + rng_.uniform (-0.05f, 0.05f);
      const Eigen::Vector2f xy = L_.wallOrigin (front) + along * L_.wallAlong (front) + in * L_.wallInward (front);
      const float desk_yaw = yaw + rng_.uniform (-0.05f, 0.05f);
      const int d = L_.atPose (fb_.make (DESK, 1.f), xy, desk_yaw);
      if (d >= 0) {
        const float dd = 0.5f * (L_.items[d].hi.y () - L_.items[d].lo.y ());
        L_.chairAt (fb_.make (CHAIR), d, 0.f, Eigen::Vector2f (0.f, 1.f), dd);
        if (chance (0.15))
          L_.onTop (fb_.make (MONITOR), d, 0.5f, 0.1f, 0.2f);
      }
    }
  const int td = L_.onWall (fb_.make (DESK), (front + 1) % 4, -1.f, 0.02f, 0.f);
  deskWithChair (td, true);
  if (chance (0.3))
    anyWall (BOOKSHELF);
  if (chance (0.5))
    freeStanding (GARBAGE_BIN);
  if (chance (0.2))
    L_.onWall (fb_.make (TV, 1.f), front, -1.f, 0.02f, 1.2f);
}

/** Extra pieces, more in larger rooms. */
void
Furnisher::extras (const std::string& type)
{
  const std::vector<Extra> extras = extraClasses (type, R_.balanced);
  const int n_extra = rng_.uniformInt (2, 3 + static_cast<int> (room_.x () * room_.y () / 6.f));
  for (int k = 0; k < n_extra; ++k) {
    const Extra& e = extras[rng_.uniformInt (0, static_cast<int> (extras.size ()) - 1)];
    if (e.wall)
      anyWall (e.label, e.hint);
    else
      L_.freeStanding (fb_.make (e.label, e.hint), kNaN);
  }
}

/** Things on surfaces: boxes on tables, desks, dressers and other boxes. */
void
Furnisher::boxesOnSurfaces ()
{
  const std::size_t placed = L_.items.size ();
  for (std::size_t i = 0; i < placed; ++i) {
    const Item& it = L_.items[i];
    if (!it.has_support || it.kind != SyntheticObjectInfo::OBJECT)
      continue;
    if ((it.label == TABLE || it.label == DESK || it.label == DRESSER || it.label == COUNTER || it.label == BOX)
        && chance (it.label == BOX ? R_.box_on_box : R_.box_on_furniture))
      L_.onTop (fb_.make (BOX), static_cast<int> (i), -1.f, -1.f, 0.5f);
  }
}

} // namespace

const FurnishRules&
furnishRules (SyntheticSceneGenerator::ClassMix mix)
{
  // clang-format off
  static const FurnishRules natural = {false,
      0.8, 0.5, 0.35, 0.35, 0.12, 0.1, // bedroom: night stand left, right of the bed; desk, chair, sofa, tv
      0, 0.35, 0.45, 0.5, 0.35,        // living room: fewest pillows; arm chair, tv on a stand, else on the wall; chair
      0.6, 0.6, 0.5, 0.6,              // bathroom: bathtub, vanity, two sinks in it, garbage bin
      0.85, 0.6, 0.6,                  // kitchen: sink, second counter, table
      6, 10, 0.15, 0.5,                // most chairs around dining, conference tables; their TVs
      0.3, 0.25};                      // a box on furniture, on a box
  static const FurnishRules balanced = {true,
      0.95, 0.85, 0.2, 0.1, 0.3, 0.8,
      1, 0.2, 0.5, 1.0, 0.15,
      0.95, 0.8, 0.7, 0.4,
      0.95, 0.8, 0.3,
      4, 6, 0.6, 0.8,
      0.15, 0.1};
  // clang-format on
  return mix == SyntheticSceneGenerator::ClassMix::NATURAL ? natural : balanced;
}

void
furnish (const std::string& type, const FurnishRules& rules, Layout& L, FurnitureBuilder& fb, Rng& rng)
{
  Furnisher f (rules, L, fb, rng);

  if (type == "bedroom")
    f.bedroom ();
  else if (type == "living_room")
    f.livingRoom ();
  else if (type == "office")
    f.office ();
  else if (type == "bathroom")
    f.bathroom ();
  else if (type == "kitchen")
    f.kitchen ();
  else if (type == "dining_room")
    f.diningRoom ();
  else if (type == "conference_room")
    f.conferenceRoom ();
  else
    f.classroom ();
  f.extras (type);
  f.boxesOnSurfaces ();
}

} // namespace synth_detail
} // namespace dss
} // namespace pcl
