/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "furniture.h"

#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>

#include <algorithm>
#include <cmath>

namespace pcl {
namespace dss {
namespace synth_detail {

// ---------------------------------------------------------------------------------------------------------------
void
Item::box (float cx, float cy, float z0, float w, float d, float h, int material)
{
  Primitive p;
  p.type = PrimitiveType::BOX;
  p.center = Eigen::Vector3f (cx, cy, z0 + 0.5f * h);
  p.half_size = Eigen::Vector3f (0.5f * w, 0.5f * d, 0.5f * h);
  p.material = material;
  ent.primitives.push_back (p);
}

void
Item::cyl (float cx, float cy, float z0, float rx, float ry, float h, int material)
{
  Primitive p;
  p.type = PrimitiveType::CYLINDER;
  p.center = Eigen::Vector3f (cx, cy, z0 + 0.5f * h);
  p.half_size = Eigen::Vector3f (rx, ry, 0.5f * h);
  p.material = material;
  ent.primitives.push_back (p);
}

void
Item::finalize ()
{
  auto b = ent.localBounds ();
  const Eigen::Vector2f shift = 0.5f * (b.first.head<2> () + b.second.head<2> ());
  for (auto& p : ent.primitives)
    p.center.head<2> () -= shift;
  if (has_support) {
    sup_lo -= shift;
    sup_hi -= shift;
  }
  b = ent.localBounds ();
  lo = b.first;
  hi = b.second;
}

// ---------------------------------------------------------------------------------------------------------------
namespace {
/** Names \a it, marks it as clutter that may cross the wall plane and computes its bounds. */
Item
finishWallClutter (Item& it, const char* name)
{
  it.name = name;
  it.kind = SyntheticObjectInfo::CLUTTER;
  it.in_wall = true;
  it.finalize ();
  return it;
}

} // namespace

float
FurnitureBuilder::vary (float rel)
{
  return std::max (1.f - 2.f * rel, std::min (1.f + 2.f * rel, rng_.normal (1.f, rel)));
}

Eigen::Vector3f
FurnitureBuilder::randomHsv (float h0, float h1, float s0, float s1, float v0, float v1)
{
  const float v = rng_.uniform (v0, v1);
  const float s = rng_.uniform (s0, s1);
  const float h = rng_.uniform (h0, h1);
  return hsv (h, s, v);
}

Eigen::Vector3f
FurnitureBuilder::hsv (float h, float s, float v) const
{
  h = h - std::floor (h);
  const float c = v * s, x = c * (1.f - std::abs (std::fmod (h * 6.f, 2.f) - 1.f)), m = v - c;
  Eigen::Vector3f r;
  const int k = static_cast<int> (h * 6.f) % 6;
  switch (k) {
  case 0:
    r = {c, x, 0};
    break;
  case 1:
    r = {x, c, 0};
    break;
  case 2:
    r = {0, c, x};
    break;
  case 3:
    r = {0, x, c};
    break;
  case 4:
    r = {x, 0, c};
    break;
  default:
    r = {c, 0, x};
    break;
  }
  r.array () += m;
  // to linear
  return r.array ().pow (2.2f).matrix ();
}

int
FurnitureBuilder::wood ()
{
  static const float tones[][3] = {{0.55f, 0.36f, 0.20f}, {0.42f, 0.25f, 0.12f}, {0.26f, 0.14f, 0.07f},
                                   {0.62f, 0.47f, 0.30f}, {0.35f, 0.17f, 0.09f}, {0.70f, 0.58f, 0.42f}};
  const int k = rng_.uniformInt (0, 5);
  SurfaceMaterial m;
  m.albedo = Eigen::Vector3f (tones[k][0], tones[k][1], tones[k][2]) * rng_.uniform (0.85f, 1.1f);
  m.albedo2 = m.albedo * rng_.uniform (0.55f, 0.75f);
  m.texture = TextureType::WOOD;
  m.texture_scale = rng_.uniform (0.02f, 0.06f);
  m.specular = rng_.uniform (0.f, 0.15f);
  return add (m);
}

int
FurnitureBuilder::paintedWood ()
{
  SurfaceMaterial m;
  const int k = rng_.uniformInt (0, 3);
  if (k == 0)
    m.albedo = Eigen::Vector3f (0.78f, 0.78f, 0.75f);
  else if (k == 1)
    m.albedo = Eigen::Vector3f (0.05f, 0.05f, 0.05f);
  else if (k == 2)
    m.albedo = Eigen::Vector3f (0.3f, 0.3f, 0.32f);
  else
    m.albedo = randomHsv (0.f, 1.f, 0.1f, 0.4f, 0.5f, 0.85f);
  m.albedo2 = m.albedo * 0.45f;
  m.texture = TextureType::PLAIN;
  m.specular = 0.1f;
  return add (m);
}

int
FurnitureBuilder::fabric ()
{
  SurfaceMaterial m;
  if (rng_.bernoulli (0.45))
    m.albedo = randomHsv (0.05f, 0.12f, 0.05f, 0.35f, 0.35f, 0.85f);
  else
    m.albedo = randomHsv (0.f, 1.f, 0.2f, 0.7f, 0.25f, 0.8f);
  m.albedo2 = m.albedo * 0.7f;
  m.texture = TextureType::FABRIC;
  m.texture_scale = 0.05f;
  return add (m);
}

int
FurnitureBuilder::leather ()
{
  SurfaceMaterial m;
  static const float tones[][3] = {{0.03f, 0.03f, 0.03f}, {0.2f, 0.08f, 0.03f}, {0.5f, 0.4f, 0.3f}};
  const int k = rng_.uniformInt (0, 2);
  m.albedo = Eigen::Vector3f (tones[k][0], tones[k][1], tones[k][2]);
  m.albedo2 = m.albedo * 0.8f;
  m.texture = TextureType::NOISE;
  m.texture_scale = 0.1f;
  m.specular = 0.25f;
  m.ir_absorption = k == 0 ? 0.3f : 0.f; // black leather returns little IR
  return add (m);
}

int
FurnitureBuilder::metal ()
{
  SurfaceMaterial m;
  const float g = rng_.uniform (0.15f, 0.6f);
  m.albedo = Eigen::Vector3f (g, g, g * 1.03f);
  m.albedo2 = m.albedo * 0.9f;
  m.texture = TextureType::PLAIN;
  m.specular = 0.6f;
  return add (m);
}

int
FurnitureBuilder::ceramic ()
{
  SurfaceMaterial m;
  m.albedo = Eigen::Vector3f (0.82f, 0.82f, 0.8f) * rng_.uniform (0.9f, 1.05f);
  m.texture = TextureType::PLAIN;
  m.specular = 0.8f;
  return add (m);
}

int
FurnitureBuilder::plastic ()
{
  SurfaceMaterial m;
  m.albedo = rng_.bernoulli (0.5) ? randomHsv (0.f, 1.f, 0.3f, 0.8f, 0.4f, 0.9f)
                                  : Eigen::Vector3f::Constant (rng_.uniform (0.15f, 0.7f));
  m.texture = TextureType::PLAIN;
  m.specular = 0.3f;
  return add (m);
}

int
FurnitureBuilder::darkPlastic ()
{
  SurfaceMaterial m;
  m.albedo = Eigen::Vector3f::Constant (rng_.uniform (0.02f, 0.06f));
  m.texture = TextureType::PLAIN;
  m.specular = 0.3f;
  m.ir_absorption = 0.15f;
  return add (m);
}

int
FurnitureBuilder::screen ()
{
  SurfaceMaterial m;
  m.albedo = Eigen::Vector3f (0.015f, 0.017f, 0.02f);
  m.texture = TextureType::PLAIN;
  m.specular = 1.2f;
  // glossy screens return next to no depth, matte (anti-glare) ones do, as in SUN RGB-D's frames
  m.ir_absorption = rng_.bernoulli (0.4) ? 0.95f : 0.1f;
  if (rng_.bernoulli (0.3)) { // switched on
    m.albedo = randomHsv (0.5f, 0.7f, 0.2f, 0.6f, 0.5f, 0.9f);
    m.albedo2 = Eigen::Vector3f::Constant (0.9f);
    m.texture = TextureType::NOISE;
    m.texture_scale = 0.08f;
    m.emission = 1.2f;
  }
  return add (m);
}

int
FurnitureBuilder::glass ()
{
  SurfaceMaterial m;
  m.albedo = Eigen::Vector3f (0.55f, 0.68f, 0.82f);
  m.albedo2 = Eigen::Vector3f (0.85f, 0.9f, 0.95f);
  m.texture = TextureType::NOISE;
  m.texture_scale = 0.4f;
  m.emission = rng_.uniform (0.9f, 1.6f);
  m.specular = 0.5f;
  m.ir_absorption = 0.9f;
  return add (m);
}

int
FurnitureBuilder::cardboard ()
{
  SurfaceMaterial m;
  if (rng_.bernoulli (0.7)) {
    m.albedo = Eigen::Vector3f (0.45f, 0.3f, 0.16f) * rng_.uniform (0.8f, 1.15f);
    m.albedo2 = m.albedo * 0.8f;
    m.texture = TextureType::NOISE;
    m.texture_scale = 0.05f;
  } else {
    m.albedo = randomHsv (0.f, 1.f, 0.1f, 0.6f, 0.4f, 0.95f);
    m.texture = TextureType::PLAIN;
    m.specular = 0.2f;
  }
  return add (m);
}

int
FurnitureBuilder::stone ()
{
  SurfaceMaterial m;
  const float g = rng_.uniform (0.1f, 0.75f);
  m.albedo = Eigen::Vector3f (g, g * 0.97f, g * 0.93f);
  m.albedo2 = m.albedo * rng_.uniform (0.5f, 0.8f);
  m.texture = TextureType::NOISE;
  m.texture_scale = 0.03f;
  m.specular = 0.4f;
  return add (m);
}

int
FurnitureBuilder::books ()
{
  SurfaceMaterial m;
  m.albedo = Eigen::Vector3f (0.6f, 0.55f, 0.45f);
  m.texture = TextureType::STRIPES;
  m.texture_scale = rng_.uniform (0.025f, 0.045f);
  return add (m);
}

int
FurnitureBuilder::paper ()
{
  SurfaceMaterial m;
  m.albedo = randomHsv (0.f, 1.f, 0.2f, 0.8f, 0.3f, 0.9f);
  m.albedo2 = randomHsv (0.f, 1.f, 0.2f, 0.8f, 0.3f, 0.9f);
  m.texture = TextureType::NOISE;
  m.texture_scale = rng_.uniform (0.05f, 0.2f);
  return add (m);
}

int
FurnitureBuilder::lampShade ()
{
  SurfaceMaterial m;
  m.albedo = Eigen::Vector3f (0.9f, 0.82f, 0.65f) * rng_.uniform (0.8f, 1.f);
  m.albedo2 = m.albedo * 0.9f;
  m.texture = TextureType::FABRIC;
  m.emission = rng_.bernoulli (0.6) ? rng_.uniform (0.6f, 1.5f) : 0.f;
  return add (m);
}

int
FurnitureBuilder::panelled (int base, TextureType texture, float dark, float scale)
{
  SurfaceMaterial m = scene_.materials ()[base];
  m.texture = texture;
  m.albedo2 = m.albedo * dark;
  m.texture_scale = scale;
  return add (m);
}

// ---------------------------------------------------------------------------------------------------------------
Item
FurnitureBuilder::make (int label, float hint)
{
  Item it;
  switch (label) {
  case BATHTUB:
    it = bathtub ();
    break;
  case BED:
    it = bed ();
    break;
  case BOOKSHELF:
    it = bookshelf ();
    break;
  case BOX:
    it = cardBox ();
    break;
  case CHAIR:
    it = chair ();
    break;
  case COUNTER:
    it = counter (hint);
    break;
  case DESK:
    it = desk (hint > 0.5f);
    break;
  case DOOR:
    it = door ();
    break;
  case DRESSER:
    it = dresser ();
    break;
  case GARBAGE_BIN:
    it = garbageBin ();
    break;
  case LAMP:
    it = lamp (hint > 0.5f);
    break;
  case MONITOR:
    it = monitor ();
    break;
  case NIGHT_STAND:
    it = nightStand ();
    break;
  case PILLOW:
    it = pillow (hint > 0.5f);
    break;
  case SINK:
    it = sink (hint > 0.5f);
    break;
  case SOFA:
    it = sofa ();
    break;
  case TABLE:
    it = table (static_cast<int> (hint + 0.5f));
    break;
  case TV:
    it = tv (hint > 0.5f);
    break;
  case TOILET:
    it = toilet ();
    break;
  default:
    DSS_THROW (InvalidInput, "pcl::dss::FurnitureBuilder::make", "unknown label " + std::to_string (label));
  }
  it.label = label;
  it.name = className (label);
  it.kind = SyntheticObjectInfo::OBJECT;
  it.finalize ();
  return it;
}

// ---- clutter
// -------------------------------------------------------------------------------------------------
Item
FurnitureBuilder::picture (float w, float h)
{
  Item it;
  const int fm = rng_.bernoulli (0.5) ? wood () : darkPlastic (), pm = paper ();
  it.box (0.f, 0.f, 0.f, w, 0.025f, h, fm);
  it.box (0.f, 0.0135f, 0.04f, w - 0.08f, 0.002f, h - 0.08f, pm);
  return finishWallClutter (it, "picture");
}

Item
FurnitureBuilder::window (float w, float h)
{
  Item it;
  SurfaceMaterial fm;
  fm.albedo = Eigen::Vector3f::Constant (0.8f);
  fm.specular = 0.2f;
  const int f = add (fm), g = glass ();
  const float ft = 0.06f;    // frame width
  const float depth = 0.16f; // frame depth, half of it in the wall
  it.box (0.f, 0.f, 0.f, w, depth, ft, f);
  it.box (0.f, 0.f, h - ft, w, depth, ft, f);
  for (int sx = -1; sx <= 1; sx += 2)
    it.box (sx * (0.5f * w - 0.5f * ft), 0.f, ft, ft, depth, h - 2.f * ft, f);
  if (w > 1.f)
    it.box (0.f, 0.f, ft, 0.04f, depth, h - 2.f * ft, f);
  it.box (0.f, -0.03f, ft, w - 2.f * ft, 0.01f, h - 2.f * ft, g);
  it.box (0.f, 0.07f, -0.02f, w + 0.1f, 0.06f, 0.03f, f); // sill
  return finishWallClutter (it, "window");
}

Item
FurnitureBuilder::whiteboard (float w, float h)
{
  Item it;
  SurfaceMaterial bm;
  bm.albedo = Eigen::Vector3f::Constant (0.85f);
  bm.specular = 0.7f;
  bm.texture = TextureType::PLAIN;
  const int f = metal (), b = add (bm);
  it.box (0.f, 0.f, 0.f, w, 0.02f, h, f);
  it.box (0.f, 0.011f, 0.02f, w - 0.04f, 0.002f, h - 0.04f, b);
  return finishWallClutter (it, "whiteboard");
}

Item
FurnitureBuilder::ceilingLight (float r)
{
  Item it;
  SurfaceMaterial lm;
  lm.albedo = Eigen::Vector3f (1.f, 0.97f, 0.9f);
  lm.emission = 3.f;
  const int l = add (lm);
  if (rng_.bernoulli (0.5))
    it.cyl (0.f, 0.f, 0.f, r, r, 0.06f, l);
  else
    it.box (0.f, 0.f, 0.f, 2.f * r, 2.f * r, 0.04f, l);
  return finishWallClutter (it, "light");
}

Item
FurnitureBuilder::baseboard (float length, int material)
{
  Item it;
  it.box (0.f, 0.f, 0.f, length, 0.012f, rng_.uniform (0.06f, 0.1f), material);
  return finishWallClutter (it, "baseboard");
}

Item
FurnitureBuilder::doorFrame (float door_w, float door_h)
{
  Item it;
  SurfaceMaterial fm;
  fm.albedo = Eigen::Vector3f::Constant (rng_.uniform (0.6f, 0.85f));
  fm.specular = 0.15f;
  const int f = add (fm);
  const float tw = 0.07f, td = 0.02f;
  for (int sx = -1; sx <= 1; sx += 2)
    it.box (sx * (0.5f * door_w + 0.5f * tw + 0.002f), 0.f, 0.f, tw, td, door_h + tw, f);
  it.box (0.f, 0.f, door_h + 0.002f, door_w + 0.004f, td, tw, f);
  return finishWallClutter (it, "door_frame");
}

} // namespace synth_detail
} // namespace dss
} // namespace pcl
