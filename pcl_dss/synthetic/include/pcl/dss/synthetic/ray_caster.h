/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/camera.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Procedural texture of a \ref SurfaceMaterial (evaluated on the hit point in its entity's own
 * frame). */
enum class TextureType : std::uint8_t
{
  PLAIN,   ///< albedo with faint noise (paint, plastic)
  NOISE,   ///< mottled blend of albedo and albedo2 (stone, carpet)
  WOOD,    ///< wavy grain stripes along the longest in-plane axis
  TILES,   ///< square tiles of size texture_scale with grout lines in albedo2
  FABRIC,  ///< fine woven noise
  STRIPES, ///< vertical bands of random hue (book spines)
  PANELS,  ///< horizontal gaps of albedo2 every texture_scale (drawers, slats)
  DOORS,   ///< vertical gaps of albedo2 every texture_scale (cabinet doors)
  PLANKS   ///< floor boards of width texture_scale with staggered seams, per-board tone and fine grain
};

/** \brief How a surface looks to the colour camera and to the depth sensor. */
struct SurfaceMaterial
{
  Eigen::Vector3f albedo = Eigen::Vector3f::Constant (0.7f);  ///< linear RGB reflectance in [0, 1]
  Eigen::Vector3f albedo2 = Eigen::Vector3f::Constant (0.5f); ///< second colour of the texture
  TextureType texture = TextureType::PLAIN;
  float texture_scale = 0.2f; ///< texture period (m)
  float specular = 0.f;       ///< Blinn-Phong highlight strength (0 = matte)
  float emission = 0.f;       ///< self-lit share (lamp shades, windows, screens that are on)
  float ir_absorption = 0.f;  ///< probability that the depth sensor sees nothing here (1 = screens, glass)

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Shape of a \ref Primitive. */
enum class PrimitiveType : std::uint8_t
{
  BOX,     ///< axis-aligned box in the entity frame
  CYLINDER ///< elliptic cylinder with a vertical (z) axis in the entity frame
};

/** \brief One solid of an entity, in the entity's own frame (x right, y front, z up).
 * Box: \a center +- \a half_size. Cylinder: radii half_size.x (along x) and half_size.y (along y), height
 * 2 half_size.z about \a center. */
struct Primitive
{
  PrimitiveType type = PrimitiveType::BOX;
  Eigen::Vector3f center = Eigen::Vector3f::Zero ();
  Eigen::Vector3f half_size = Eigen::Vector3f::Zero ();
  int material = 0; ///< index into the scene's material list

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief A rigid group of primitives (one piece of furniture): its frame is placed in the room by a
 * translation and a rotation \a yaw about z. */
struct SceneEntity
{
  std::vector<Primitive, Eigen::aligned_allocator<Primitive>> primitives;
  Eigen::Vector3f position = Eigen::Vector3f::Zero (); ///< room-frame position of the entity frame's origin
  float yaw = 0.f;                                     ///< rotation of the entity frame about z (radians)

  /** \brief Tight bounds of the primitives in the entity frame (min, max). */
  std::pair<Eigen::Vector3f, Eigen::Vector3f>
  localBounds () const;

  /** \brief Entity frame -> room frame. */
  Eigen::Vector3f
  toRoom (const Eigen::Vector3f& p_local) const;

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Result of a ray query. */
struct RayHit
{
  float t = 0.f;                                          ///< ray parameter of the hit (distance for unit rays)
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ ();     ///< unit surface normal in the room frame, facing the ray
  Eigen::Vector3f local_point = Eigen::Vector3f::Zero (); ///< hit point in the frame of the entity (room for shell)
  int entity = -1;  ///< entity index, or -1 - face for the room shell (faces: 0 floor, 1 ceiling, 2 x=0 wall,
                    ///< 3 x=max wall, 4 y=0 wall, 5 y=max wall)
  int material = 0; ///< material index

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief A point light for \ref RayCastScene::render. */
struct PointLight
{
  Eigen::Vector3f position = Eigen::Vector3f::Zero (); ///< room frame (m)
  Eigen::Vector3f color = Eigen::Vector3f::Ones ();    ///< linear intensity (irradiance at 1 m)
  bool cast_shadows = true;

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief What \ref RayCastScene::render computes per pixel, plus per-entity pixel counts. */
struct RenderBuffers
{
  int width = 0, height = 0;
  std::vector<float> depth;                   ///< camera z (m) of the first hit, 0 = no hit
  std::vector<float> cos_incidence;           ///< |cos| of the angle between the ray and the surface normal
  std::vector<std::int32_t> entity;           ///< \ref RayHit::entity of the first hit; INT32_MIN = no hit
  std::vector<std::int16_t> material;         ///< material of the first hit, -1 = no hit
  std::vector<std::uint8_t> projector_shadow; ///< 1 where the hit is hidden from the sensor's IR projector
  std::vector<float> color;                   ///< linear RGB radiance, 3 floats per pixel (empty unless shading is on)
  std::vector<int> coverage;   ///< per entity: pixels whose ray meets the entity at all (occluded or not)
  std::vector<int> first_hits; ///< per entity: pixels where it is the first surface hit
};

/** \brief Options of \ref RayCastScene::render. */
struct RayCastOptions
{
  bool shading = true;            ///< compute colour (Lambert + Blinn-Phong, textures, shadows)
  bool count_coverage = true;     ///< fill RenderBuffers::coverage (tests every entity on every ray)
  float projector_baseline = 0.f; ///< IR projector offset along the camera's x (m); 0 = no projector shadows.
                                  ///< Computed in image space: rows are epipolar lines of the camera-projector pair
  float ambient = 0.25f;          ///< ambient light share
  std::vector<PointLight, Eigen::aligned_allocator<PointLight>> lights;
};

/** \brief A ray-casting scene: a Manhattan room shell (the inside of an axis-aligned box [0, size]) and
 * entities made of boxes and vertical elliptic cylinders.
 *
 * Intersections are analytic. Acceleration: per-object bounding boxes: each ray is moved into an entity's
 * frame once and tested against the entity's tight local bounds before its primitives; camera rays only visit
 * entities whose projected bounds cover their pixel, shadow rays only entities whose room-frame bounds meet
 * the segment. Everything is const after the last \ref addEntity, so one scene may be rendered from several
 * threads.
 */
class RayCastScene
{
public:
  using Ptr = std::shared_ptr<RayCastScene>;
  using ConstPtr = std::shared_ptr<const RayCastScene>;

  /** \brief An empty scene (no room shell, no materials). */
  RayCastScene () = default;

  /** \brief Set the room shell: the inside of [0, size.x] x [0, size.y] x [0, size.z] with one material per
   * face (order of \ref RayHit::entity). \throws InvalidInput for a non-positive size or an unknown material.
   */
  void
  setRoom (const Eigen::Vector3f& size, const std::array<int, 6>& face_materials);

  /** \brief True if a room shell is set. */
  bool
  hasRoom () const
  {
    return has_room_;
  }

  /** \brief The room size (zero without a shell). */
  const Eigen::Vector3f&
  roomSize () const
  {
    return room_size_;
  }

  /** \brief Add a material; returns its index. */
  int
  addMaterial (const SurfaceMaterial& m);

  /** \brief The material list. */
  const std::vector<SurfaceMaterial, Eigen::aligned_allocator<SurfaceMaterial>>&
  materials () const
  {
    return materials_;
  }

  /** \brief Add an entity; returns its index. \throws InvalidInput for an entity without primitives, a
   * negative or non-finite size or an unknown material. */
  int
  addEntity (const SceneEntity& e);

  /** \brief The entities in order of addition. */
  const std::vector<SceneEntity, Eigen::aligned_allocator<SceneEntity>>&
  entities () const
  {
    return entities_;
  }

  /** \brief Closest hit along o + t d with t in (tmin, tmax). \a d need not be unit length (t scales with
   * it). \return false if nothing is hit */
  bool
  intersect (const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax, RayHit& hit) const;

  /** \brief True if anything other than the room shell lies on o + t d for t in (tmin, tmax). The shell is
   * included when \a with_shell. */
  bool
  occluded (const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax, bool with_shell = false) const;

  /** \brief Ray-cast a pinhole camera.
   * \param[in] camera intrinsics (width, height, fx, fy, cx, cy, pixel_offset; Rtilt is not used here)
   * \param[in] room_from_camera rotation taking camera-frame directions (x right, y down, z forward) to the
   * room \param[in] position camera centre in the room frame \param[in] options shading, coverage and
   * projector settings \param[out] out per-pixel buffers; pixel (u, v) casts the ray through backProject (u,
   * v, 1), so CameraModel::backProject (u, v, depth) gives back the hit point exactly
   */
  void
  render (const CameraModel& camera, const Eigen::Matrix3f& room_from_camera, const Eigen::Vector3f& position,
          const RayCastOptions& options, RenderBuffers& out) const;

  /** \brief Shaded linear radiance of a hit seen along \a view_dir (used by \ref render; exposed for tests).
   */
  Eigen::Vector3f
  shade (const RayHit& hit, const Eigen::Vector3f& point, const Eigen::Vector3f& view_dir,
         const RayCastOptions& options) const;

  /** \brief Texture colour (albedo after the procedural texture) of material \a m at \a local_point with
   * normal \a normal_local (entity frame). */
  Eigen::Vector3f
  textureColor (int m, const Eigen::Vector3f& local_point, const Eigen::Vector3f& normal_local) const;

private:
  struct EntityCache
  {
    Eigen::Vector3f lo, hi;           // local bounds
    float c = 1.f, s = 0.f;           // cos / sin of yaw
    Eigen::Vector3f room_lo, room_hi; // axis-aligned bounds in the room frame (culling of shadow rays)
  };

  bool
  intersectEntity (int e, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax,
                   RayHit* hit) const;
  bool
  intersectShell (const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax, RayHit& hit) const;

  bool has_room_ = false;
  Eigen::Vector3f room_size_ = Eigen::Vector3f::Zero ();
  std::array<int, 6> face_materials_{};
  std::vector<SurfaceMaterial, Eigen::aligned_allocator<SurfaceMaterial>> materials_;
  std::vector<SceneEntity, Eigen::aligned_allocator<SceneEntity>> entities_;
  std::vector<EntityCache, Eigen::aligned_allocator<EntityCache>> cache_;
};

/** \brief Analytic ray / axis-aligned box intersection: entry and exit parameters of o + t d.
 * \return false if the ray misses the box or the interval is empty */
bool
rayBoxInterval (const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& lo,
                const Eigen::Vector3f& hi, float& t0, float& t1);

} // namespace dss
} // namespace pcl
