/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/frame.h>
#include <pcl/dss/synthetic/ray_caster.h>
#include <pcl/dss/synthetic/sensor_model.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief What one entity of a synthetic scene is, and how much of it the camera sees. */
struct SyntheticObjectInfo
{
  /** \brief Kind of entity. */
  enum Kind
  {
    STRUCTURE, ///< floor, ceiling or a wall of the room shell
    OBJECT,    ///< furniture of one of the 19 classes (label > 0)
    CLUTTER    ///< other things (pictures, windows, baseboards, ceiling lights): label 0, no ground-truth box
  };

  int instance_id = 0; ///< value of this entity in \ref SyntheticSceneInfo::instance_ids (1-based)
  Kind kind = OBJECT;
  int label = 0;             ///< class label 1..19 for OBJECT, 0 otherwise
  std::string name;          ///< class name, or "floor" / "wall" / "ceiling" / "picture" / ...
  int box_index = -1;        ///< index into RGBDFrame::boxes, -1 if not part of the ground truth
  int parent = -1;           ///< instance id of the object it stands on (monitor on desk, pillow on bed), -1 = floor
  OrientedBox3D box;         ///< amodal box in the upright frame (also for entities not in the ground truth)
  int visible_pixels = 0;    ///< pixels where it is the first surface hit (before sensor effects)
  int visible_points = 0;    ///< of those, pixels with valid measured depth (points of the back-projected cloud)
  int unoccluded_pixels = 0; ///< pixels whose ray meets it at all (its image footprint without occlusion)
  float occlusion = 0.f;     ///< 1 - visible_pixels / unoccluded_pixels (0 when not in view)
  float truncation = 0.f;    ///< share of its amodal box volume (sampled) that projects outside the image
  bool occluded = false;     ///< occlusion > SyntheticSceneGenerator::Params::occluded_threshold
  bool truncated = false;    ///< truncation > SyntheticSceneGenerator::Params::truncated_threshold
};

/** \brief The side output of \ref SyntheticSceneGenerator::generate: everything the SUN RGB-D layout has no
 * place for. */
struct SyntheticSceneInfo
{
  std::uint64_t scene_index = 0;
  SensorType sensor = SensorType::KINECT_V1;
  std::string scene_type;                               ///< bedroom, living_room, office, ...
  Eigen::Vector3f room_size = Eigen::Vector3f::Zero (); ///< width (x), depth (y), height (z) of the room (m)
  float room_yaw = 0.f;                                 ///< angle of the room's x axis in the upright frame (radians)
  float camera_height = 0.f;                            ///< above the floor (m)
  float camera_pitch = 0.f;                             ///< downwards (radians)
  float camera_roll = 0.f;                              ///< radians
  std::vector<SyntheticObjectInfo> objects;             ///< every entity; objects[k].instance_id == k + 1
  std::vector<std::uint16_t> instance_ids; ///< per depth pixel: instance id of the first surface hit, 0 = none
  float missing_depth = 0.f;               ///< share of pixels with no measured depth

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Synthetic indoor RGB-D frames with amodal ground truth, in the SUN RGB-D conventions.
 *
 * Each scene is a Manhattan room (floor, walls, ceiling, doors, windows, pictures) furnished after a room
 * type with objects of the 19 classes built from boxes and cylinders at class-typical sizes, placed against
 * walls, on the floor and on top of each other without interpenetration. A camera of one of SUN RGB-D's
 * sensors looks into the room from 1.0 to 1.7 m, pitched down and slightly rolled; depth and colour are
 * ray-cast (\ref RayCastScene) and the depth passes the sensor's error model (\ref simulateDepthSensor).
 *
 * \ref generate is a pure function of (Params, scene index): the same index gives the same frame bit for bit,
 * whatever thread calls it and in which order, so scenes may be drawn in parallel.
 *
 * \code
 * pcl::dss::SyntheticSceneGenerator::Params p;
 * p.seed = 7;
 * pcl::dss::SyntheticSceneGenerator gen (p);
 * pcl::dss::SyntheticSceneInfo info;
 * pcl::dss::RGBDFrame f = gen.generate (42, &info);
 * \endcode
 */
class SyntheticSceneGenerator
{
public:
  using Ptr = std::shared_ptr<SyntheticSceneGenerator>;
  using ConstPtr = std::shared_ptr<const SyntheticSceneGenerator>;

  /** \brief Sensor choice: one sensor, or a mix in SUN RGB-D's proportions. */
  enum class SensorMix
  {
    KINECT_V1,
    KINECT_V2,
    XTION,
    REALSENSE,
    MIXED ///< per scene: kv2 35%, kv1 30%, xtion 20%, realsense 15% (about SUN RGB-D's shares)
  };

  /** \brief How often each of the 19 classes occurs: the room-type mix and the furnishing rules. */
  enum class ClassMix
  {
    BALANCED, ///< for training: room types and rules chosen so that every class makes 2 to 15% of the boxes
              ///< (more bathrooms and living rooms, fewer chairs and boxes, TVs facing beds, second sofas ...)
    NATURAL   ///< the rules' own mix (chairs about 27% of the boxes, bathtubs 0.3%); the scenes of the generator
              ///< before BALANCED existed, bit for bit, for a given seed
  };

  /** \brief Generation parameters. */
  struct Params
  {
    std::uint64_t seed = 1; ///< scene k is a function of (seed, k)
    SensorMix sensor = SensorMix::MIXED;
    ClassMix class_mix = ClassMix::BALANCED;
    float image_scale = 1.f;   ///< scales the sensor's image size and intrinsics (tests use 0.5)
    float min_room_side = 3.f; ///< room sides (m) are drawn in [min, max]
    float max_room_side = 8.f;
    float min_camera_height = 1.0f; ///< m above the floor
    float max_camera_height = 1.7f;
    float max_pitch_deg = 30.f;        ///< camera pitched down by 0 .. max
    float max_roll_deg = 5.f;          ///< rolled by -max .. max
    int min_visible_points = 60;       ///< an object enters the ground truth with at least this many valid depth
                                       ///< pixels (at image_scale 1; scaled by image_scale^2)
    int camera_candidates = 16;        ///< camera poses tried per scene; the one seeing the best number of objects
                                       ///< (target 5 to 15) is kept
    bool sensor_effects = true;        ///< apply the depth sensor model (false: ideal depth)
    bool color_noise = true;           ///< shot noise and vignetting on the colour image
    float occluded_threshold = 0.25f;  ///< occlusion above this sets SyntheticObjectInfo::occluded
    float truncated_threshold = 0.10f; ///< truncation above this sets SyntheticObjectInfo::truncated
  };

  /** \brief A generator with default parameters. */
  SyntheticSceneGenerator () = default;

  /** \brief A generator with \a params. \throws InvalidInput for inconsistent parameters. */
  explicit SyntheticSceneGenerator (const Params& params);

  /** \brief Set the parameters. \throws InvalidInput for inconsistent parameters (see \ref validate). */
  void
  setParams (const Params& params);

  /** \brief The parameters. */
  const Params&
  getParams () const
  {
    return params_;
  }

  /** \brief Throw InvalidInput if \a params are inconsistent (ranges reversed, non-positive sizes ...). */
  static void
  validate (const Params& params);

  /** \brief The sensor scene \a scene_index uses. */
  SensorType
  sensorOf (std::uint64_t scene_index) const;

  /** \brief Generate scene \a scene_index.
   * \return depth (m, 0 = missing), registered rgb, camera (SUN intrinsics, Rtilt with pitch and roll,
   * pixel_offset 1), amodal boxes of the visible objects of the 19 classes in the upright frame, scene_type,
   * and the name "synth_<sensor>_<7-digit index>" \param[out] info optional side output: per-entity
   * visibility, occlusion, truncation, the instance-id image
   */
  RGBDFrame
  generate (std::uint64_t scene_index, SyntheticSceneInfo* info = nullptr) const;

  /** \brief Folder name of scene \a scene_index ("synth_<sensor>_<index>"). */
  std::string
  frameName (std::uint64_t scene_index) const;

  /** \brief True if scene \a scene_index belongs to the test split (a hash of (seed, index) below
   * \a test_share), else to the training split. */
  bool
  isTestScene (std::uint64_t scene_index, double test_share = 0.5) const;

private:
  Params params_;
};

} // namespace dss
} // namespace pcl
