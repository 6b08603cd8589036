/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The pieces of furniture of FurnitureBuilder::make, one builder per kind (furniture.cpp has the materials).
 */
#include "furniture.h"

#include <algorithm>
#include <cmath>

namespace pcl {
namespace dss {
namespace synth_detail {

namespace {
/** Four walls of thickness \a t on the rim of a w x d footprint, from \a z0 up \a h (sinks, bathtubs). */
void
addRimWalls (Item& it, float w, float d, float z0, float t, float h, int material)
{
  it.box (0.f, 0.5f * d - 0.5f * t, z0, w, t, h, material);
  it.box (0.f, -0.5f * d + 0.5f * t, z0, w, t, h, material);
  for (int sx = -1; sx <= 1; sx += 2)
    it.box (sx * (0.5f * w - 0.5f * t), 0.f, z0, t, d - 2.f * t, h, material);
}
} // namespace

Item
FurnitureBuilder::chair ()
{
  Item it;
  const float d = 0.59f * vary (0.1f), w = 0.55f * vary (0.1f), h = 0.83f * vary (0.08f);
  const float seat_h = std::min (0.48f, 0.45f * vary (0.05f));
  const int variant = rng_.uniformInt (0, 2);
  if (variant == 0) { // wooden chair with four legs and a slatted back
    const int m = wood ();
    const float leg = rng_.uniform (0.03f, 0.045f), t = 0.04f;
    const float lx = 0.5f * w - 0.02f - 0.5f * leg, ly = 0.5f * d - 0.02f - 0.5f * leg;
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        it.box (sx * lx, sy * ly, 0.f, leg, leg, seat_h - t, m);
    const int seat = rng_.bernoulli (0.5) ? fabric () : m;
    it.box (0.f, 0.f, seat_h - t, w, d, t, seat);
    // back posts and back rest at the rear (-y)
    for (int sx = -1; sx <= 1; sx += 2)
      it.box (sx * lx, -ly, seat_h, leg, leg, h - seat_h, m);
    const float rest_h = rng_.uniform (0.12f, 0.3f);
    it.box (0.f, -ly, h - rest_h, w - 0.03f, 0.025f, rest_h, m);
    if (rng_.bernoulli (0.5))
      it.box (0.f, -ly, seat_h + 0.12f, w - 0.05f, 0.02f, 0.05f, m);
  } else if (variant == 1) { // office chair: star base, column, seat, back, maybe arms
    const int m = darkPlastic (), cover = rng_.bernoulli (0.6) ? fabric () : leather ();
    const float star = std::min (w, d) * 0.95f;
    it.box (0.f, 0.f, 0.03f, star, 0.05f, 0.035f, m);
    it.box (0.f, 0.f, 0.03f, 0.05f, star, 0.035f, m);
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        it.cyl (sx * 0.45f * star, sy * 0.45f * star, 0.f, 0.025f, 0.025f, 0.035f, m);
    const float seat_t = 0.08f;
    it.cyl (0.f, 0.f, 0.065f, 0.03f, 0.03f, seat_h - seat_t - 0.065f, metal ());
    it.box (0.f, 0.04f, seat_h - seat_t, w * 0.9f, d * 0.8f, seat_t, cover);
    const float back_t = 0.06f;
    it.box (0.f, -0.5f * d + 0.5f * back_t, seat_h + 0.08f, w * 0.85f, back_t, h - seat_h - 0.08f, cover);
    it.box (0.f, -0.5f * d + 0.5f * back_t, seat_h - 0.02f, 0.05f, 0.03f, 0.1f, m);
    if (rng_.bernoulli (0.6))
      for (int sx = -1; sx <= 1; sx += 2) {
        it.box (sx * (0.45f * w - 0.02f), 0.02f, seat_h + 0.18f, 0.05f, 0.3f, 0.03f, m);
        it.box (sx * (0.45f * w - 0.02f), 0.02f, seat_h, 0.03f, 0.04f, 0.18f, m);
      }
  } else { // upholstered arm chair
    const int cover = rng_.bernoulli (0.7) ? fabric () : leather ();
    const float arm = rng_.uniform (0.08f, 0.14f), wa = std::max (w, 0.65f);
    it.box (0.f, 0.f, 0.06f, wa, d, seat_h - 0.06f, cover);
    const int legm = wood ();
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        it.box (sx * (0.5f * wa - 0.05f), sy * (0.5f * d - 0.05f), 0.f, 0.04f, 0.04f, 0.06f, legm);
    for (int sx = -1; sx <= 1; sx += 2)
      it.box (sx * (0.5f * wa - 0.5f * arm), 0.f, seat_h, arm, d, 0.2f, cover);
    it.box (0.f, -0.5f * d + 0.08f, seat_h, wa, 0.16f, h - seat_h, cover);
  }
  return it;
}

Item
FurnitureBuilder::table (int variant)
{
  Item it;
  const int m = rng_.bernoulli (0.75) ? wood () : paintedWood ();
  if (variant == 1) { // coffee table
    const float w = rng_.uniform (0.8f, 1.3f), d = rng_.uniform (0.45f, 0.7f), h = rng_.uniform (0.38f, 0.5f);
    const float t = 0.04f, leg = 0.045f;
    it.box (0.f, 0.f, h - t, w, d, t, m);
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        it.box (sx * (0.5f * w - 0.04f), sy * (0.5f * d - 0.04f), 0.f, leg, leg, h - t, m);
    if (rng_.bernoulli (0.5))
      it.box (0.f, 0.f, 0.1f, w - 0.1f, d - 0.1f, 0.02f, m); // lower shelf
    it.setSupport (-0.5f * w + 0.05f, -0.5f * d + 0.05f, 0.5f * w - 0.05f, 0.5f * d - 0.05f, h);
    return it;
  }
  const float h = 0.72f * vary (0.06f);
  if (variant == 0 && rng_.bernoulli (0.25)) { // round table on a pedestal
    const float r = rng_.uniform (0.4f, 0.6f), t = 0.035f;
    it.cyl (0.f, 0.f, h - t, r, r, t, m);
    it.cyl (0.f, 0.f, 0.03f, 0.05f, 0.05f, h - t - 0.03f, m);
    it.cyl (0.f, 0.f, 0.f, 0.25f, 0.25f, 0.03f, m);
    const float s = 0.7f * r;
    it.setSupport (-s, -s, s, s, h);
    return it;
  }
  float w = 1.28f * vary (0.15f), d = 0.79f * vary (0.12f);
  if (variant == 2) { // conference table
    w = rng_.uniform (1.8f, 3.2f);
    d = rng_.uniform (0.9f, 1.3f);
  }
  const float t = rng_.uniform (0.025f, 0.05f), leg = rng_.uniform (0.04f, 0.07f);
  it.box (0.f, 0.f, h - t, w, d, t, m);
  const int lm = rng_.bernoulli (0.3) ? metal () : m;
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2)
      it.box (sx * (0.5f * w - 0.06f), sy * (0.5f * d - 0.06f), 0.f, leg, leg, h - t, lm);
  if (rng_.bernoulli (0.5)) { // apron
    it.box (0.f, 0.5f * d - 0.06f, h - t - 0.08f, w - 0.14f, 0.02f, 0.08f, m);
    it.box (0.f, -0.5f * d + 0.06f, h - t - 0.08f, w - 0.14f, 0.02f, 0.08f, m);
  }
  it.setSupport (-0.5f * w + 0.05f, -0.5f * d + 0.05f, 0.5f * w - 0.05f, 0.5f * d - 0.05f, h);
  return it;
}

Item
FurnitureBuilder::desk (bool small)
{
  Item it;
  const int m = rng_.bernoulli (0.6) ? wood () : paintedWood ();
  const float w = small ? rng_.uniform (0.9f, 1.2f) : 1.35f * vary (0.12f);
  const float d = small ? rng_.uniform (0.5f, 0.65f) : 0.70f * vary (0.1f);
  const float h = 0.74f * vary (0.04f);
  const float t = 0.03f;
  it.box (0.f, 0.f, h - t, w, d, t, m);
  const float panel = 0.025f;
  if (!small && rng_.bernoulli (0.7)) { // drawer pedestal on one side
    SurfaceMaterial dm = scene_.materials ()[m];
    dm.texture = TextureType::PANELS;
    dm.albedo2 = dm.albedo * 0.35f;
    dm.texture_scale = rng_.uniform (0.18f, 0.25f);
    const int drawers = add (dm);
    const float pw = rng_.uniform (0.38f, 0.45f), side = rng_.bernoulli (0.5) ? 1.f : -1.f;
    it.box (side * (0.5f * w - 0.5f * pw), 0.f, 0.f, pw, d - 0.02f, h - t, drawers);
    it.box (-side * (0.5f * w - 0.5f * panel), 0.f, 0.f, panel, d - 0.02f, h - t, m);
  } else if (rng_.bernoulli (0.5)) { // two side panels
    for (int sx = -1; sx <= 1; sx += 2)
      it.box (sx * (0.5f * w - 0.5f * panel), 0.f, 0.f, panel, d - 0.02f, h - t, m);
  } else { // metal frame legs
    const int lm = metal ();
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        it.box (sx * (0.5f * w - 0.04f), sy * (0.5f * d - 0.04f), 0.f, 0.04f, 0.04f, h - t, lm);
  }
  if (rng_.bernoulli (0.6)) // modesty panel at the back
    it.box (0.f, -0.5f * d + 0.03f, 0.3f, w - 0.1f, 0.02f, h - t - 0.3f, m);
  it.setSupport (-0.5f * w + 0.04f, -0.5f * d + 0.04f, 0.5f * w - 0.04f, 0.5f * d - 0.04f, h);
  return it;
}

Item
FurnitureBuilder::bed ()
{
  Item it;
  const int size_class = rng_.pick (std::array<float, 3>{0.3f, 0.45f, 0.25f});
  const float w = (size_class == 0   ? rng_.uniform (0.9f, 1.1f)
                   : size_class == 1 ? rng_.uniform (1.35f, 1.65f)
                                     : rng_.uniform (1.65f, 1.95f));
  const float d = 2.11f * vary (0.05f);
  const float frame_top = rng_.uniform (0.25f, 0.4f), mattress = rng_.uniform (0.18f, 0.28f);
  const float top = frame_top + mattress;
  const float head_h = std::max (top + 0.2f, 0.93f * vary (0.12f));
  const int fm = rng_.bernoulli (0.7) ? wood () : fabric ();
  const int mm = fabric ();
  SurfaceMaterial sheet;
  sheet.albedo = Eigen::Vector3f::Constant (rng_.uniform (0.7f, 0.85f));
  sheet.texture = TextureType::FABRIC;
  const int sm = add (sheet);
  const float head_t = rng_.uniform (0.04f, 0.08f);
  it.box (0.f, -0.5f * d + 0.5f * head_t, 0.f, w, head_t, head_h, fm);
  const float body_d = d - head_t;
  const float cy = 0.5f * d - 0.5f * body_d;
  it.box (0.f, cy, 0.08f, w, body_d, frame_top - 0.08f, fm);
  for (int sx = -1; sx <= 1; sx += 2)
    it.box (sx * (0.5f * w - 0.05f), 0.5f * d - 0.05f, 0.f, 0.06f, 0.06f, 0.08f, fm);
  it.box (0.f, cy, frame_top, w - 0.04f, body_d - 0.04f, mattress, sm);
  // blanket over the lower two thirds, hanging over the sides
  const float bl = body_d * rng_.uniform (0.55f, 0.8f);
  it.box (0.f, 0.5f * d - 0.5f * bl - 0.01f, frame_top - 0.12f, w, bl, mattress + 0.14f, mm);
  if (rng_.bernoulli (0.35)) // foot board
    it.box (0.f, 0.5f * d - 0.02f, 0.f, w, 0.04f, frame_top + 0.15f, fm);
  const float py0 = -0.5f * d + head_t + 0.03f;
  it.setSupport (-0.5f * w + 0.05f, py0, 0.5f * w - 0.05f, py0 + 0.6f, top);
  return it;
}

Item
FurnitureBuilder::sofa ()
{
  Item it;
  const int seats = rng_.pick (std::array<float, 3>{0.15f, 0.45f, 0.4f}) + 1;
  const float w = (0.75f + 0.6f * seats) * vary (0.06f), d = 0.92f * vary (0.07f), h = 0.85f * vary (0.06f);
  const int cm = rng_.bernoulli (0.75) ? fabric () : leather ();
  const float leg = 0.08f, base_top = 0.38f, seat_t = 0.08f, arm = rng_.uniform (0.14f, 0.24f);
  const float arm_h = rng_.uniform (0.55f, 0.68f), back_t = rng_.uniform (0.16f, 0.24f);
  const int lm = wood ();
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2)
      it.cyl (sx * (0.5f * w - 0.08f), sy * (0.5f * d - 0.08f), 0.f, 0.025f, 0.025f, leg, lm);
  it.box (0.f, 0.f, leg, w, d, base_top - leg, cm);
  it.box (0.f, -0.5f * d + 0.5f * back_t, base_top, w, back_t, h - base_top, cm);
  for (int sx = -1; sx <= 1; sx += 2)
    it.box (sx * (0.5f * w - 0.5f * arm), 0.f, base_top, arm, d, arm_h - base_top, cm);
  const float inner = w - 2.f * arm, cd = d - back_t - 0.02f;
  const float cw = inner / seats;
  for (int s = 0; s < seats; ++s)
    it.box (-0.5f * inner + (s + 0.5f) * cw, 0.5f * d - 0.5f * cd - 0.01f, base_top, cw - 0.01f, cd, seat_t, cm);
  const float sy0 = -0.5f * d + back_t + 0.01f;
  it.setSupport (-0.5f * inner + 0.02f, sy0, 0.5f * inner - 0.02f, sy0 + 0.25f, base_top + seat_t);
  return it;
}

Item
FurnitureBuilder::bookshelf ()
{
  Item it;
  const float w = std::max (0.5f, 1.07f * vary (0.2f)), d = std::max (0.25f, 0.40f * vary (0.15f));
  const float h = std::max (0.8f, 1.69f * vary (0.15f));
  const int m = rng_.bernoulli (0.65) ? wood () : paintedWood ();
  const float t = 0.02f, plinth = 0.06f;
  for (int sx = -1; sx <= 1; sx += 2)
    it.box (sx * (0.5f * w - 0.5f * t), 0.f, 0.f, t, d, h, m);
  it.box (0.f, 0.f, h - t, w - 2.f * t, d, t, m);
  it.box (0.f, 0.5f * d - 0.01f, 0.f, w - 2.f * t, 0.02f, plinth, m);
  it.box (0.f, 0.f, plinth, w - 2.f * t, d, t, m);
  it.box (0.f, -0.5f * d + 0.005f, plinth, w - 2.f * t, 0.01f, h - plinth - t, m);
  const int shelves = std::max (1, static_cast<int> ((h - plinth) / rng_.uniform (0.3f, 0.4f)));
  const float gap = (h - plinth - t) / shelves;
  const int bm = books ();
  const float inner = w - 2.f * t;
  for (int s = 0; s < shelves; ++s) {
    const float z = plinth + t + s * gap;
    if (s > 0)
      it.box (0.f, 0.f, z - t, inner, d - 0.01f, t, m);
    // runs of books
    float x = -0.5f * inner + rng_.uniform (0.f, 0.1f);
    while (x < 0.5f * inner - 0.08f) {
      if (rng_.bernoulli (0.3)) { // an empty stretch
        x += rng_.uniform (0.05f, 0.3f);
        continue;
      }
      const float rw = std::min (rng_.uniform (0.1f, 0.5f), 0.5f * inner - x);
      const float bh = std::min (gap - t - 0.02f, rng_.uniform (0.16f, 0.3f));
      const float bd = std::min (d - 0.04f, rng_.uniform (0.14f, 0.24f));
      if (rw > 0.04f && bh > 0.05f)
        it.box (x + 0.5f * rw, 0.5f * d - 0.02f - 0.5f * bd, z, rw, bd, bh, bm);
      x += rw + rng_.uniform (0.f, 0.08f);
    }
  }
  return it;
}

Item
FurnitureBuilder::dresser ()
{
  Item it;
  const float w = 1.0f * vary (0.18f), d = 0.53f * vary (0.1f), h = 1.17f * vary (0.18f);
  const int m = rng_.bernoulli (0.7) ? wood () : paintedWood ();
  const int rows = std::max (2, static_cast<int> (h / rng_.uniform (0.22f, 0.3f)));
  const int drawers = panelled (m, TextureType::PANELS, 0.3f, (h - 0.1f) / rows);
  const float legs = 0.08f, top_t = 0.03f;
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2)
      it.box (sx * (0.5f * w - 0.04f), sy * (0.5f * d - 0.04f), 0.f, 0.04f, 0.04f, legs, m);
  it.box (0.f, -0.01f, legs, w - 0.02f, d - 0.02f, h - legs - top_t, drawers);
  it.box (0.f, 0.f, h - top_t, w, d, top_t, m);
  const int km = metal ();
  const float dh = (h - legs - top_t) / rows;
  for (int r = 0; r < rows; ++r)
    for (int sx = -1; sx <= 1; sx += 2)
      it.box (sx * 0.22f * w, 0.5f * d - 0.01f, legs + (r + 0.5f) * dh - 0.01f, 0.08f, 0.02f, 0.02f, km);
  it.setSupport (-0.5f * w + 0.04f, -0.5f * d + 0.04f, 0.5f * w - 0.04f, 0.5f * d - 0.04f, h);
  return it;
}

Item
FurnitureBuilder::nightStand ()
{
  Item it;
  const float w = std::max (0.38f, 0.63f * vary (0.15f) - 0.1f), d = 0.50f * vary (0.1f) - 0.05f;
  const float h = 0.68f * vary (0.1f) - 0.05f;
  const int m = rng_.bernoulli (0.7) ? wood () : paintedWood ();
  const float top_t = 0.03f;
  if (rng_.bernoulli (0.6)) {
    const int drawers = panelled (m, TextureType::PANELS, 0.3f, (h - top_t) / rng_.uniformInt (1, 3));
    it.box (0.f, 0.f, 0.f, w, d, h - top_t, drawers);
    it.box (0.f, 0.5f * d + 0.005f, 0.5f * (h - top_t) - 0.01f, 0.08f, 0.01f, 0.02f, metal ());
  } else { // open shelf
    const float t = 0.02f;
    for (int sx = -1; sx <= 1; sx += 2)
      it.box (sx * (0.5f * w - 0.5f * t), 0.f, 0.f, t, d, h - top_t, m);
    it.box (0.f, 0.f, 0.05f, w - 2.f * t, d, t, m);
    it.box (0.f, -0.5f * d + 0.005f, 0.05f, w - 2.f * t, 0.01f, h - top_t - 0.05f, m);
    it.box (0.f, 0.f, 0.5f * h, w - 2.f * t, d, t, m);
  }
  it.box (0.f, 0.f, h - top_t, w, d, top_t, m);
  it.setSupport (-0.5f * w + 0.03f, -0.5f * d + 0.03f, 0.5f * w - 0.03f, 0.5f * d - 0.03f, h);
  return it;
}

Item
FurnitureBuilder::counter (float width)
{
  Item it;
  const float w = width > 0.f ? width : rng_.uniform (1.5f, 3.f);
  const float d = 0.6f * vary (0.05f), h = 0.9f * vary (0.03f);
  const int cab = rng_.bernoulli (0.6) ? wood () : paintedWood ();
  const int doors
      = panelled (cab, TextureType::DOORS, 0.35f, w / std::max (1, static_cast<int> (std::lround (w / 0.5f))));
  const int top = stone ();
  const float top_t = 0.04f, kick = 0.1f;
  it.box (0.f, -0.05f, 0.f, w, d - 0.1f, kick, darkPlastic ());
  it.box (0.f, -0.015f, kick, w, d - 0.03f, h - top_t - kick, doors);
  it.box (0.f, 0.f, h - top_t, w, d, top_t, top);
  it.setSupport (-0.5f * w + 0.03f, -0.5f * d + 0.03f, 0.5f * w - 0.03f, 0.5f * d - 0.03f, h);
  return it;
}

Item
FurnitureBuilder::sink (bool pedestal)
{
  Item it;
  const int cm = ceramic (), fm = metal ();
  const float w = rng_.uniform (0.4f, 0.6f), d = rng_.uniform (0.38f, 0.5f);
  float z0 = 0.f;
  float bh = rng_.uniform (0.13f, 0.2f);
  if (pedestal) {
    z0 = 0.85f * vary (0.03f) - bh;
    it.cyl (0.f, -0.05f, 0.f, 0.1f, 0.09f, z0, cm);
  }
  const float t = 0.03f;
  it.box (0.f, 0.f, z0, w, d, t, cm);
  addRimWalls (it, w, d, z0, t, bh, cm);
  // faucet at the back
  const float fh = rng_.uniform (0.08f, 0.15f);
  it.cyl (0.f, -0.5f * d + 0.05f, z0 + bh, 0.015f, 0.015f, fh, fm);
  it.box (0.f, -0.5f * d + 0.1f, z0 + bh + fh - 0.02f, 0.025f, 0.12f, 0.02f, fm);
  return it;
}

Item
FurnitureBuilder::toilet ()
{
  Item it;
  const int cm = ceramic ();
  const float d = 0.70f * vary (0.06f), w = 0.45f * vary (0.06f), h = 0.76f * vary (0.06f);
  const float tank_d = 0.2f, seat_z = 0.4f;
  it.box (0.f, -0.5f * d + 0.5f * tank_d, seat_z, w, tank_d, h - seat_z - 0.03f, cm);
  it.box (0.f, -0.5f * d + 0.5f * tank_d, h - 0.03f, w + 0.01f, tank_d + 0.01f, 0.03f, cm);
  const float bowl_ry = 0.5f * (d - tank_d) + 0.03f, bowl_cy = 0.5f * d - bowl_ry;
  it.cyl (0.f, bowl_cy + 0.03f, 0.f, 0.12f, 0.17f, 0.2f, cm);
  it.cyl (0.f, bowl_cy, 0.2f, 0.5f * w - 0.03f, bowl_ry, seat_z - 0.2f - 0.025f, cm);
  const int seat = rng_.bernoulli (0.8) ? cm : plastic ();
  it.cyl (0.f, bowl_cy, seat_z - 0.025f, 0.5f * w - 0.02f, bowl_ry + 0.01f, 0.025f, seat);
  it.box (0.f, -0.5f * d + tank_d + 0.04f, 0.2f, 0.16f, 0.1f, seat_z - 0.225f, cm); // neck to the tank
  return it;
}

Item
FurnitureBuilder::bathtub ()
{
  Item it;
  const int cm = ceramic ();
  const float w = rng_.uniform (1.4f, 1.75f), d = 0.77f * vary (0.06f), h = 0.5f * vary (0.1f);
  const float t = rng_.uniform (0.06f, 0.1f);
  it.box (0.f, 0.f, 0.f, w, d, 0.1f, cm);
  addRimWalls (it, w, d, 0.f, t, h, cm);
  return it;
}

Item
FurnitureBuilder::lamp (bool floor)
{
  Item it;
  const int bm = rng_.bernoulli (0.5) ? metal () : (rng_.bernoulli (0.5) ? ceramic () : wood ());
  const int sm = lampShade ();
  const float h = floor ? rng_.uniform (1.4f, 1.8f) : rng_.uniform (0.4f, 0.7f);
  const float r = floor ? rng_.uniform (0.14f, 0.22f) : rng_.uniform (0.1f, 0.18f);
  const float shade_h = floor ? rng_.uniform (0.22f, 0.35f) : std::min (0.4f * h, rng_.uniform (0.15f, 0.25f));
  const float base_r = floor ? 0.14f : rng_.uniform (0.06f, 0.09f);
  it.cyl (0.f, 0.f, 0.f, base_r, base_r, 0.03f, bm);
  if (!floor && rng_.bernoulli (0.5)) // bulbous ceramic body
    it.cyl (0.f, 0.f, 0.03f, 0.7f * r, 0.7f * r, 0.45f * (h - shade_h), bm);
  it.cyl (0.f, 0.f, 0.03f, 0.012f, 0.012f, h - shade_h - 0.03f + 0.05f, bm);
  it.cyl (0.f, 0.f, h - shade_h, r, r, shade_h, sm);
  return it;
}

Item
FurnitureBuilder::pillow (bool standing)
{
  Item it;
  const int m = fabric ();
  if (standing) {
    const float w = rng_.uniform (0.38f, 0.5f), d = rng_.uniform (0.12f, 0.18f), h = rng_.uniform (0.35f, 0.45f);
    it.box (0.f, 0.f, 0.f, w, 0.6f * d, h, m);
    it.box (0.f, 0.f, 0.05f, w - 0.06f, d, h - 0.1f, m);
  } else {
    const float w = rng_.uniform (0.45f, 0.7f), d = rng_.uniform (0.3f, 0.45f), h = rng_.uniform (0.1f, 0.2f);
    it.box (0.f, 0.f, 0.f, w, d, 0.6f * h, m);
    it.box (0.f, 0.f, 0.f, w - 0.08f, d - 0.06f, h, m);
  }
  return it;
}

Item
FurnitureBuilder::cardBox ()
{
  Item it;
  const int m = cardboard ();
  const float w = rng_.uniform (0.2f, 0.6f), d = rng_.uniform (0.2f, 0.6f), h = rng_.uniform (0.15f, 0.55f);
  it.box (0.f, 0.f, 0.f, w, d, h, m);
  if (rng_.bernoulli (0.5)) { // a lid or tape strip
    SurfaceMaterial tape = scene_.materials ()[m];
    tape.albedo *= 0.75f;
    tape.texture = TextureType::PLAIN;
    it.box (0.f, 0.f, h, 0.06f, d, 0.003f, add (tape));
  }
  it.setSupport (-0.5f * w, -0.5f * d, 0.5f * w, 0.5f * d, it.ent.primitives.size () > 1 ? h + 0.003f : h);
  return it;
}

Item
FurnitureBuilder::garbageBin ()
{
  Item it;
  const int m = rng_.bernoulli (0.3) ? darkPlastic () : (rng_.bernoulli (0.3) ? metal () : plastic ());
  const float w = rng_.uniform (0.28f, 0.4f), d = rng_.uniform (0.28f, 0.4f), h = rng_.uniform (0.4f, 0.7f);
  if (rng_.bernoulli (0.6)) {
    const float r = 0.5f * std::min (w, d);
    it.cyl (0.f, 0.f, 0.f, r - 0.015f, r - 0.015f, h - 0.03f, m);
    it.cyl (0.f, 0.f, h - 0.03f, r, r, 0.03f, m);
  } else {
    it.box (0.f, 0.f, 0.f, w - 0.03f, d - 0.03f, h - 0.03f, m);
    it.box (0.f, 0.f, h - 0.03f, w, d, 0.03f, m);
  }
  return it;
}

Item
FurnitureBuilder::monitor ()
{
  Item it;
  const int bm = darkPlastic (), sm = screen ();
  const float w = rng_.uniform (0.42f, 0.7f), ph = w * rng_.uniform (0.58f, 0.68f);
  const float base_d = rng_.uniform (0.15f, 0.23f), pt = rng_.uniform (0.02f, 0.05f);
  const float neck_h = rng_.uniform (0.06f, 0.14f);
  it.box (0.f, 0.f, 0.f, rng_.uniform (0.18f, 0.26f), base_d, 0.015f, bm);
  it.box (0.f, -0.02f, 0.015f, 0.05f, 0.03f, neck_h + 0.05f, bm);
  const float py = -0.02f + 0.015f + 0.5f * pt;
  it.box (0.f, py, 0.015f + neck_h, w, pt, ph, bm);
  it.box (0.f, py + 0.5f * pt + 0.002f, 0.015f + neck_h + 0.015f, w - 0.03f, 0.004f, ph - 0.03f, sm);
  return it;
}

Item
FurnitureBuilder::tv (bool wall)
{
  Item it;
  const int bm = darkPlastic (), sm = screen ();
  const float w = rng_.uniform (0.8f, 1.4f), ph = w * rng_.uniform (0.56f, 0.6f);
  const float pt = rng_.uniform (0.04f, 0.08f);
  float z = 0.f;
  float py = 0.f;
  if (!wall) {
    const float foot_d = rng_.uniform (0.18f, 0.25f);
    it.box (0.f, 0.f, 0.f, rng_.uniform (0.3f, 0.45f), foot_d, 0.02f, bm);
    it.box (0.f, -0.02f, 0.02f, 0.08f, 0.03f, 0.1f, bm);
    z = 0.07f;
    py = -0.02f + 0.015f + 0.5f * pt;
  }
  it.box (0.f, py, z, w, pt, ph, bm);
  it.box (0.f, py + 0.5f * pt + 0.002f, z + 0.02f, w - 0.04f, 0.004f, ph - 0.04f, sm);
  return it;
}

Item
FurnitureBuilder::door ()
{
  Item it;
  const float w = rng_.uniform (0.8f, 1.0f), h = rng_.uniform (2.0f, 2.1f), t = rng_.uniform (0.05f, 0.08f);
  const int m = rng_.bernoulli (0.5) ? wood () : paintedWood ();
  SurfaceMaterial pm = scene_.materials ()[m];
  if (rng_.bernoulli (0.5)) {
    pm.texture = TextureType::PANELS;
    pm.albedo2 = pm.albedo * 0.7f;
    pm.texture_scale = h / rng_.uniformInt (2, 5);
  }
  it.box (0.f, 0.f, 0.f, w, t, h, add (pm));
  const int km = metal ();
  const float kx = 0.5f * w - 0.08f;
  it.box (kx, 0.5f * t + 0.02f, 0.98f, 0.12f, 0.02f, 0.02f, km);
  it.box (kx + 0.04f, 0.5f * t + 0.01f, 0.96f, 0.03f, 0.02f, 0.06f, km);
  it.in_wall = true;
  return it;
}

} // namespace synth_detail
} // namespace dss
} // namespace pcl
