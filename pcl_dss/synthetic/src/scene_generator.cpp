/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/synthetic/scene_generator.h>

#include <pcl/dss/common/classes.h>
#include <pcl/dss/common/error.h>

#include "furniture.h"
#include "layout.h"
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
using synth_detail::kPi;
using synth_detail::Layout;
using synth_detail::rotZ;
using namespace synth_detail::labels;
using synth_detail::Rng;

namespace {

// ---------------------------------------------------------------------------------------------------------------
// ---------------------------------------------------------------------------------------------------------------
/** A room type: its name, its share of the scenes under ClassMix::NATURAL and ::BALANCED (more bathrooms, living
 * rooms and kitchens for their rare classes, fewer of the chair-filled classrooms and conference rooms), its sides. */
struct SceneType
{
  const char* name;
  float natural_weight, balanced_weight;
  float min_side, max_side;
};

const std::array<SceneType, 8>&
sceneTypes ()
{
  static const std::array<SceneType, 8> t = {{{"bedroom", 0.2f, 0.21f, 3.0f, 5.5f},
                                              {"office", 0.18f, 0.09f, 3.0f, 7.0f},
                                              {"living_room", 0.14f, 0.17f, 3.8f, 8.0f},
                                              {"kitchen", 0.1f, 0.13f, 3.0f, 6.0f},
                                              {"bathroom", 0.1f, 0.22f, 3.0f, 4.0f},
                                              {"dining_room", 0.1f, 0.08f, 3.5f, 6.5f},
                                              {"conference_room", 0.08f, 0.04f, 5.0f, 8.0f},
                                              {"classroom", 0.1f, 0.06f, 6.0f, 8.0f}}};
  return t;
}

bool
balancedMix (const SyntheticSceneGenerator::Params& P)
{
  return P.class_mix == SyntheticSceneGenerator::ClassMix::BALANCED;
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

/** The room of a scene: its type and size (width x, depth y, height z). */
struct RoomDraw
{
  const SceneType* type = nullptr;
  Eigen::Vector3f size = Eigen::Vector3f::Zero ();
};

RoomDraw
drawRoom (const SyntheticSceneGenerator::Params& P, Rng& rng)
{
  const auto& types = sceneTypes ();
  std::array<float, 8> w;
  for (std::size_t k = 0; k < types.size (); ++k)
    w[k] = balancedMix (P) ? types[k].balanced_weight : types[k].natural_weight;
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
  RoomDraw r;
  r.type = &st;
  r.size = Eigen::Vector3f (room_w, room_d, room_h);
  return r;
}

/** The items into the ray caster (keep-out zones are not rendered). \a item_entity: per item its entity (-1: none);
 * \a entity_item: per entity its item. Instance ids: 1..6 shell faces, then the entities in order. */
void
addEntities (const Layout& layout, RayCastScene& scene, std::vector<int>& item_entity, std::vector<int>& entity_item)
{
  item_entity.assign (layout.items.size (), -1);
  entity_item.clear ();
  for (std::size_t i = 0; i < layout.items.size (); ++i) {
    if (layout.items[i].keep_out)
      continue;
    item_entity[i] = scene.addEntity (layout.items[i].ent);
    entity_item.push_back (static_cast<int> (i));
  }
}

/** A camera pose in the room: position (m), heading (radians about z from the room's x axis), pitch down, roll. */
struct CamPose
{
  Eigen::Vector3f pos;
  float heading, pitch, roll;
};

Eigen::Matrix3f
rtiltOf (float pitch, float roll)
{
  // Rtilt = Rx(-pitch) * Ry(roll): forward (0, 1, 0) of the camera-like frame goes to (0, cos p, -sin p)
  Eigen::Matrix3f rx, ry;
  const float cp = std::cos (-pitch), sp = std::sin (-pitch), cr = std::cos (roll), sr = std::sin (roll);
  rx << 1.f, 0.f, 0.f, 0.f, cp, -sp, 0.f, sp, cp;
  ry << cr, 0.f, sr, 0.f, 1.f, 0.f, -sr, 0.f, cr;
  return Eigen::Matrix3f (rx * ry);
}

Eigen::Matrix3f
roomFromCamera (const CamPose& c)
{
  Eigen::Matrix3f flip;
  flip << 1.f, 0.f, 0.f, 0.f, 0.f, 1.f, 0.f, -1.f, 0.f; // camera (x, y, z) -> (x, z, -y)
  const float phi = 0.5f * kPi - c.heading;             // upright = Rz(phi) * (room - cam)
  return Eigen::Matrix3f (rotZ (-phi) * rtiltOf (c.pitch, c.roll) * flip);
}

/** Under ClassMix::BALANCED the camera favours views of the classes rarest in the boxes: the score a candidate
 * pose gains per object of class \a label in view (one object more or less than the target of 10 costs 10). TVs
 * count most: their screens return no depth, so fewer of them reach the ground truth's minimum of valid points. */
int
rareClassBonus (int label)
{
  if (label == TV)
    return 24;
  if (label == BATHTUB || label == BED)
    return 12;
  const bool rare = label == TOILET || label == SINK || label == COUNTER || label == SOFA || label == NIGHT_STAND;
  return rare ? 8 : 0;
}

/** Camera candidates: keep the one that sees a good number of objects (about 10), not facing a wall at arm's length
 * and with no object closer than 0.9 m; under ClassMix::BALANCED objects of rare classes in view count extra. */
CamPose
chooseCamera (const SyntheticSceneGenerator::Params& P, const CameraModel& K, const Eigen::Vector3f& room,
              const Layout& layout, const RayCastScene& scene, const std::vector<int>& item_entity, Rng& rng)
{
  const float max_pitch = P.max_pitch_deg * kPi / 180.f, max_roll = P.max_roll_deg * kPi / 180.f;
  std::vector<int> object_items;
  for (std::size_t i = 0; i < layout.items.size (); ++i)
    if (layout.items[i].kind == SyntheticObjectInfo::OBJECT)
      object_items.push_back (static_cast<int> (i));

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
    int seen = 0, rare_bonus = 0;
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
      rare_bonus += rareClassBonus (o.label);
      nearest = std::min (nearest, pc.z ());
    }
    // also: not facing a wall at arm's length
    RayHit fwd;
    const Eigen::Vector3f axis = Rc.col (2);
    const bool close_wall = scene.intersect (cp.pos, axis, 0.f, 1.2f, fwd);
    const int score = -std::abs (seen - 10) * 10 - (close_wall ? 50 : 0) - (nearest < 0.9f ? 25 : 0)
                      + (balancedMix (P) ? rare_bonus : 0);
    if (score > best_score) {
      best_score = score;
      best_pose = cp;
    }
  }
  return best_pose;
}

/** Ambient light, the projector baseline and the ceiling lights' colour and power. */
RayCastOptions
renderOptions (const SyntheticSceneGenerator::Params& P, const DepthSensorModel& model, const Eigen::Vector3f& room,
               const std::vector<Eigen::Vector3f, Eigen::aligned_allocator<Eigen::Vector3f>>& light_pos, Rng& rng)
{
  const int nlights = static_cast<int> (light_pos.size ());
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
  return ro;
}

/** The measured depth: the ideal depth through the sensor model, or cut at the sensor's range. */
std::vector<float>
senseDepth (const SyntheticSceneGenerator::Params& P, const DepthSensorModel& model, const RayCastScene& scene,
            const RenderBuffers& rb, std::uint64_t noise_seed)
{
  const int W = model.intrinsics.width, H = model.intrinsics.height;
  const std::size_t N = static_cast<std::size_t> (W) * H;
  // scratch buffer reused by the thread (large fresh allocations cost page faults on every frame)
  thread_local std::vector<float> ir;
  ir.assign (N, 0.f);
  for (std::size_t i = 0; i < N; ++i)
    if (rb.material[i] >= 0)
      ir[i] = scene.materials ()[rb.material[i]].ir_absorption;
  std::vector<float> depth;
  if (P.sensor_effects) {
    IdealDepthInput in;
    in.width = W;
    in.height = H;
    in.depth = rb.depth.data ();
    in.cos_incidence = rb.cos_incidence.data ();
    in.ir_absorption = ir.data ();
    in.shadow = rb.projector_shadow.data ();
    in.surface = rb.entity.data (); // each surface gets its own share of blob holes
    simulateDepthSensor (model, in, noise_seed, depth);
  } else {
    depth = rb.depth;
    for (float& z : depth)
      if (z > model.max_range)
        z = 0.f;
  }
  return depth;
}

/** The colour image: auto exposure, white balance, vignetting, noise, gamma. */
std::vector<std::uint8_t>
exposeColour (const SyntheticSceneGenerator::Params& P, const RenderBuffers& rb, int W, int H, std::uint64_t noise_seed,
              Rng& rng)
{
  const std::size_t N = static_cast<std::size_t> (W) * H;
  std::vector<std::uint8_t> rgb (3 * N, 0);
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
        rgb[3 * i + ch] = toByte (c);
      }
    }
  return rgb;
}

/** Room frame -> upright frame of the chosen camera: a rotation by phi about z around the camera position. */
struct UprightFromRoom
{
  Eigen::Matrix3f R;
  Eigen::Vector3f pos;

  Eigen::Vector3f
  operator() (const Eigen::Vector3f& p_room) const
  {
    return Eigen::Vector3f (R * (p_room - pos));
  }
};

/** The six shell faces (instance ids 1..6) as thin boxes. */
void
addShellObjects (const Eigen::Vector3f& room, float phi, const UprightFromRoom& toUpright, SyntheticSceneInfo& info)
{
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
}

/** The rendered items (instance ids from 7 on) with their amodal boxes, parents and pixel counts; returns per item
 * its instance id (0: not rendered). */
std::vector<int>
addItemObjects (const Layout& layout, float phi, const UprightFromRoom& toUpright, const std::vector<int>& item_entity,
                const RenderBuffers& rb, SyntheticSceneInfo& info)
{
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
  return item_instance;
}

/** The instance-id image, the shell faces' first hits, every entity's points with valid depth and the share of
 * missing depth. */
void
countInstancePixels (const RenderBuffers& rb, const std::vector<float>& depth, const std::vector<int>& entity_item,
                     const std::vector<int>& item_instance, SyntheticSceneInfo& info)
{
  const std::size_t N = depth.size ();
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
    if (depth[i] > 0.f) {
      if (id > 0)
        ++info.objects[id - 1].visible_points;
    } else
      ++missing;
  }
  info.missing_depth = static_cast<float> (missing) / static_cast<float> (N);
}

/** Occlusion and truncation (\a K: the intrinsics without the frame's pixel offset) of every non-structure entity;
 * objects with enough valid points enter the ground truth (frame.boxes). */
void
occlusionTruncationAndBoxes (const SyntheticSceneGenerator::Params& P, const CameraModel& K, SyntheticSceneInfo& info,
                             RGBDFrame& frame)
{
  const int W = K.width, H = K.height;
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
}

} // namespace

// ---------------------------------------------------------------------------------------------------------------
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

  const RoomDraw rd = drawRoom (P, rng);
  const SceneType& st = *rd.type;
  const Eigen::Vector3f& room = rd.size;
  RayCastScene scene;
  FurnitureBuilder fb (scene, rng);
  paintShell (room, scene, rng);
  Layout layout (room, rng);
  const int base_m = fb.paintedWood ();
  addDoorsAndWindows (room, layout, fb, rng);
  addBaseboards (layout, fb, base_m);
  furnish (st.name, synth_detail::furnishRules (P.class_mix), layout, fb, rng);
  addPictures (st.name, room, layout, fb, rng);
  const auto light_pos = addCeilingLights (room, layout, fb, rng);
  std::vector<int> item_entity, entity_item;
  addEntities (layout, scene, item_entity, entity_item);

  const CameraModel& K = model.intrinsics;
  const CamPose best_pose = chooseCamera (P, K, room, layout, scene, item_entity, rng);

  // ---- render, depth sensor, colour
  const RayCastOptions ro = renderOptions (P, model, room, light_pos, rng);
  // scratch buffers reused by the thread (large fresh allocations cost page faults on every frame)
  thread_local RenderBuffers rb;
  scene.render (K, roomFromCamera (best_pose), best_pose.pos, ro, rb);
  const std::uint64_t noise_seed = hash64 (rng.next (), scene_index);
  RGBDFrame frame;
  frame.depth = senseDepth (P, model, scene, rb, noise_seed);
  frame.color_width = K.width;
  frame.color_height = K.height;
  frame.rgb = exposeColour (P, rb, K.width, K.height, noise_seed, rng);

  // ---- ground truth and side information
  frame.name = frameName (scene_index);
  frame.scene_type = st.name;
  frame.camera = K;
  frame.camera.Rtilt = rtiltOf (best_pose.pitch, best_pose.roll);
  frame.camera.pixel_offset = 1.f;

  const float phi = 0.5f * kPi - best_pose.heading;
  const UprightFromRoom toUpright{rotZ (phi), best_pose.pos};

  SyntheticSceneInfo info;
  info.scene_index = scene_index;
  info.sensor = sensor;
  info.scene_type = st.name;
  info.room_size = room;
  info.room_yaw = std::atan2 (std::sin (phi), std::cos (phi));
  info.camera_height = best_pose.pos.z ();
  info.camera_pitch = best_pose.pitch;
  info.camera_roll = best_pose.roll;
  addShellObjects (room, phi, toUpright, info);
  const std::vector<int> item_instance = addItemObjects (layout, phi, toUpright, item_entity, rb, info);
  countInstancePixels (rb, frame.depth, entity_item, item_instance, info);
  occlusionTruncationAndBoxes (P, K, info, frame);

  if (info_out)
    *info_out = std::move (info);
  return frame;
}

} // namespace dss
} // namespace pcl
