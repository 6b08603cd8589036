/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "layout.h"

#include <algorithm>
#include <array>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace dss {
namespace synth_detail {

/** Materials of walls (one may get an accent colour), floor (wood, tiles or carpet) and ceiling; the room shell. */
void
paintShell (const Eigen::Vector3f& room, RayCastScene& scene, Rng& rng)
{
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
}

/** Doors (in walls, with a free zone in front, and a frame) and windows. */
void
addDoorsAndWindows (const Eigen::Vector3f& room, Layout& layout, FurnitureBuilder& fb, Rng& rng)
{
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
}

/** Baseboards along the walls, broken at doors, in material \a base_m. */
void
addBaseboards (Layout& layout, FurnitureBuilder& fb, int base_m)
{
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
}

/** Pictures / whiteboards on walls (above the furniture, where free). */
void
addPictures (const std::string& type, const Eigen::Vector3f& room, Layout& layout, FurnitureBuilder& fb, Rng& rng)
{
  const int pictures = rng.uniformInt (0, 3);
  for (int k = 0; k < pictures; ++k) {
    const bool board = (type == "office" || type == "classroom" || type == "conference_room") && rng.bernoulli (0.5);
    const float pw = board ? rng.uniform (1.2f, 2.4f) : rng.uniform (0.3f, 1.1f);
    const float ph = board ? rng.uniform (0.9f, 1.2f) : rng.uniform (0.3f, 0.8f);
    Item pic = board ? fb.whiteboard (pw, ph) : fb.picture (pw, ph);
    const float z0 = std::min (room.z () - ph - 0.15f, rng.uniform (1.1f, 1.6f));
    layout.onWall (pic, rng.uniformInt (0, 3), -1.f, 0.001f, z0, 0.f, 6);
  }
}

/** Ceiling lights (one, two in rooms over 18 m^2); returns the lights' positions (m, room frame). */
std::vector<Eigen::Vector3f, Eigen::aligned_allocator<Eigen::Vector3f>>
addCeilingLights (const Eigen::Vector3f& room, Layout& layout, FurnitureBuilder& fb, Rng& rng)
{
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
  return light_pos;
}

} // namespace synth_detail
} // namespace dss
} // namespace pcl
