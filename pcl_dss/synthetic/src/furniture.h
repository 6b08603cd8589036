/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_synthetic: furniture of the 19 classes (and clutter) built from boxes and cylinders.
// Entity frame of every piece: origin at the centre of its footprint on its bottom, x = width (lateral),
// y = depth with +y its front, z up.

#include <pcl/dss/synthetic/ray_caster.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include "random.h"

#include <string>

namespace pcl {
namespace dss {
namespace synth_detail {

/** \brief Class labels in pcl/dss/common/classes.h order (0 = background), for the builders and the generator. */
namespace labels {
enum Label
{
  BATHTUB = 1,
  BED,
  BOOKSHELF,
  BOX,
  CHAIR,
  COUNTER,
  DESK,
  DOOR,
  DRESSER,
  GARBAGE_BIN,
  LAMP,
  MONITOR,
  NIGHT_STAND,
  PILLOW,
  SINK,
  SOFA,
  TABLE,
  TV,
  TOILET
};
} // namespace labels
using namespace labels;

/** \brief A piece of a scene before it is placed: primitives, class, and where other pieces may stand on it.
 */
struct Item
{
  SceneEntity ent;
  int label = 0;
  std::string name;
  SyntheticObjectInfo::Kind kind = SyntheticObjectInfo::OBJECT;
  int parent = -1;          ///< index of the item it stands on
  bool has_support = false; ///< children may stand on [sup_lo, sup_hi] (entity frame) at height sup_z
  Eigen::Vector2f sup_lo = Eigen::Vector2f::Zero (), sup_hi = Eigen::Vector2f::Zero ();
  float sup_z = 0.f;
  bool in_wall = false;  ///< may cross the wall plane (doors, windows, pictures, baseboards)
  bool keep_out = false; ///< a free zone only (in front of doors): collides, is never rendered
  Eigen::Vector3f lo = Eigen::Vector3f::Zero (), hi = Eigen::Vector3f::Zero (); ///< local bounds

  void
  box (float cx, float cy, float z0, float w, float d, float h, int material);
  void
  cyl (float cx, float cy, float z0, float rx, float ry, float h, int material);
  /** \brief Compute the local bounds; re-centre x/y so the footprint centre is the origin. */
  void
  finalize ();
  void
  setSupport (float x0, float y0, float x1, float y1, float z)
  {
    has_support = true;
    sup_lo = Eigen::Vector2f (x0, y0);
    sup_hi = Eigen::Vector2f (x1, y1);
    sup_z = z;
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Makes materials and furniture for one scene. */
class FurnitureBuilder
{
public:
  FurnitureBuilder (RayCastScene& scene, Rng& rng) : scene_ (scene), rng_ (rng) {}

  // ---- materials
  int
  wood ();
  int
  paintedWood ();
  int
  fabric ();
  int
  leather ();
  int
  metal ();
  int
  ceramic ();
  int
  plastic ();
  int
  darkPlastic ();
  int
  screen ();
  int
  glass ();
  int
  cardboard ();
  int
  stone ();
  int
  books ();
  int
  paper ();
  int
  lampShade ();
  int
  add (const SurfaceMaterial& m)
  {
    return scene_.addMaterial (m);
  }

  /** \brief The piece of class \a label (1..19) in a typical variant. \a hint selects variants: for table
   * 1 = coffee table, 2 = conference table; for lamp 1 = floor lamp; for sink 1 = pedestal; for tv 1 =
   * wall-mounted; for pillow 1 = standing (sofa); for desk 1 = small (classroom); for counter the width (m)
   * if > 0. */
  Item
  make (int label, float hint = 0.f);

  // ---- clutter
  Item
  picture (float w, float h);
  Item
  window (float w, float h);
  Item
  whiteboard (float w, float h);
  Item
  ceilingLight (float r);
  Item
  baseboard (float length, int material);
  Item
  doorFrame (float door_w, float door_h);

  /** \brief Size factor around 1 (clipped to [1 - 2 rel, 1 + 2 rel]). */
  float
  vary (float rel = 0.1f);

private:
  Item
  chair ();
  Item
  table (int variant);
  Item
  desk (bool small);
  Item
  bed ();
  Item
  sofa ();
  Item
  bookshelf ();
  Item
  dresser ();
  Item
  nightStand ();
  Item
  counter (float width);
  Item
  sink (bool pedestal);
  Item
  toilet ();
  Item
  bathtub ();
  Item
  lamp (bool floor);
  Item
  pillow (bool standing);
  Item
  cardBox ();
  Item
  garbageBin ();
  Item
  monitor ();
  Item
  tv (bool wall);
  Item
  door ();

  Eigen::Vector3f
  hsv (float h, float s, float v) const;
  /** \brief hsv() of a colour drawn uniformly in [h0, h1) x [s0, s1) x [v0, v1): value first, then saturation, then
   * hue, one draw per statement (the order GCC gave the former hsv (rng_.uniform (..), ..) calls, so GCC scenes stay
   * as they were, and now every compiler draws the same). */
  Eigen::Vector3f
  randomHsv (float h0, float h1, float s0, float s1, float v0, float v1);

  /** \brief A copy of material \a base with \a texture (panels, doors) drawn in \a dark x its albedo every
   * \a scale metres; returns the new material's index. */
  int
  panelled (int base, TextureType texture, float dark, float scale);

  RayCastScene& scene_;
  Rng& rng_;
};

} // namespace synth_detail
} // namespace dss
} // namespace pcl
