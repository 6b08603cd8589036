/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/camera.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief The four RGB-D sensors of SUN RGB-D. */
enum class SensorType
{
  KINECT_V1, ///< "kv1": structured light, 561 x 427 (NYUv2, B3DO)
  KINECT_V2, ///< "kv2": time of flight, 730 x 530
  XTION,     ///< "xtion": structured light, 591 x 441
  REALSENSE  ///< "realsense": active stereo, 681 x 531
};

/** \brief Short name of a sensor as SUN RGB-D's folders use it: kv1, kv2, xtion, realsense. */
std::string
sensorName (SensorType type);

/** \brief Sensor from its short name (kv1 | kv2 | xtion | realsense). \return false for any other name */
bool
sensorFromName (const std::string& name, SensorType& type);

/** \brief A band of missing depth along one image border (registration margins, the stereo matcher's unmatched
 * columns). Widths are shares of the image width (left, right) or height (top, bottom), so scaled images keep them. */
struct BorderBand
{
  float hard_min = 0.f; ///< the fully missing band is drawn per frame in [hard_min, hard_max]
  float hard_max = 0.f;
  float soft = 0.f;     ///< inside it, a ramp of this width where the loss falls from \a soft_amp to 0
  float soft_amp = 0.f; ///< loss probability at the inner edge of the hard band
};

/** \brief A depth sensor's geometry and error model (what \ref simulateDepthSensor applies to ideal depth).
 *
 * Structured-light and stereo sensors measure disparity d = f b / z, which is quantised to \a disparity_step
 * pixels after Gaussian noise of \a disparity_noise pixels, so the depth error grows with z^2 (Kinect v1:
 * sigma about 1.7 mm at 1 m and 2.7 cm at 4 m, as Nguyen et al. 2012 measured); the IR projector's shadow leaves
 * no depth behind foreground edges. Time-of-flight (Kinect v2) has noise a + b z^2 and 1 mm steps.
 *
 * Depth is lost where the sensors lose it: at grazing angles, next to depth discontinuities, on IR-absorbing or
 * specular surfaces (screens, glass, black leather), beyond their range, in bands along the image borders, and in
 * ragged blobs. The blobs come from a smooth random field (three octaves of value noise plus a per-pixel share)
 * thresholded per pixel at the local loss probability, which rises with range, incidence and absorption: the
 * holes are spatially correlated, as on real frames, instead of salt noise.
 */
struct DepthSensorModel
{
  SensorType type = SensorType::KINECT_V1;
  CameraModel intrinsics;          ///< image size and K of SUN RGB-D's frames of this sensor (pixel_offset 1)
  float min_range = 0.5f;          ///< nearer depth is missing (m)
  float max_range = 6.f;           ///< farther depth is missing (m)
  bool disparity_based = true;     ///< structured light / stereo (else time of flight)
  float baseline = 0.075f;         ///< projector (or stereo) baseline (m)
  float disparity_step = 0.125f;   ///< disparity quantisation (pixels)
  float disparity_noise = 0.055f;  ///< Gaussian disparity noise (pixels, clipped at 2.5 sigma)
  float tof_noise_const = 0.0012f; ///< time of flight: noise sigma a (m)
  float tof_noise_quad = 0.0002f;  ///< time of flight: noise sigma b (1/m), sigma = a + b z^2
  float grazing_cos_min = 0.10f;   ///< |cos incidence| below this: always missing
  float grazing_cos_soft = 0.30f;  ///< between min and soft: missing with a linearly falling probability
  float edge_threshold = 0.05f;    ///< a neighbour farther by this share of z marks a depth edge
  float edge_drop = 0.65f;         ///< probability that an edge pixel is missing
  int edge_band = 1;               ///< width (pixels) of the band around depth edges where pixels may drop
  float hole_rate_min = 0.04f;     ///< share of blob holes on a frontal surface at 1/2 max_range, per frame in
  float hole_rate_max = 0.14f;     ///< [hole_rate_min, hole_rate_max]
  float hole_scale = 14.f;         ///< size of the coarsest blobs (pixels at 640 px image width)
  float hole_roughness = 0.45f;    ///< weight of per-pixel noise in the hole field (ragged blob edges, speckle)
  float hole_patchiness = 1.4f;    ///< log-deviation of the blob share over regions of 10 hole_scale (0 = even)
  float surface_spread = 0.9f;     ///< log-deviation of the blob share between surfaces (with IdealDepthInput::surface)
  float far_dropout = 0.35f;       ///< extra loss probability at max_range (grows as (z / max_range)^4)
  float border_raggedness = 0.25f; ///< the hard bands' inner edges vary by up to this share of their width
  BorderBand border_left, border_right, border_top, border_bottom; ///< missing bands along the image borders

  /** \brief The preset of \a type: SUN RGB-D's intrinsics and image size, and a typical error model. */
  static DepthSensorModel
  preset (SensorType type);

  /** \brief The model with intrinsics scaled by \a s (image size rounded; for fast tests). */
  DepthSensorModel
  scaled (float s) const;

  /** \brief The model without its random losses (blob holes, far-range loss, border bands); grazing angles,
   * edges, shadows, absorption and range limits still lose depth. */
  DepthSensorModel
  withoutRandomHoles () const;

  /** \brief Largest error |measured - true| that the noise and quantisation can give at true depth \a z (m),
   * including the 1 mm of the SUN RGB-D depth PNG. */
  float
  maxDepthError (float z) const;

  /** \brief Standard deviation of the measured depth at true depth \a z (m), averaged over the quantisation
   * phase (disparity: z^2 / (f b) * sqrt(noise^2 + step^2 / 12)), without the file's 1 mm rounding. */
  float
  depthSigma (float z) const;

  /** \brief The measured value of true depth \a z for disparity noise \a noise_px (pixels; ToF: in sigmas),
   * before the 1 mm rounding of the file. */
  float
  measure (float z, float noise) const;
};

/** \brief Ideal per-pixel quantities the sensor model needs (arrays of width x height, row-major). */
struct IdealDepthInput
{
  int width = 0, height = 0;
  const float* depth = nullptr;         ///< true camera z (m), 0 = nothing
  const float* cos_incidence = nullptr; ///< |cos| of the incidence angle (may be null: no grazing loss)
  const float* ir_absorption = nullptr; ///< probability of no return (may be null)
  const std::uint8_t* shadow = nullptr; ///< 1 = hidden from the projector (may be null)
  const std::int32_t* surface
      = nullptr; ///< id of the surface seen (entity); each gets its own blob share (may be null)
};

/** \brief Apply \a model to ideal depth: \a out gets the measured depth in metres, 0 where missing.
 * Deterministic in (\a seed, pixel) and independent of threads. \throws InvalidInput for a size mismatch or
 * null depth. */
void
simulateDepthSensor (const DepthSensorModel& model, const IdealDepthInput& in, std::uint64_t seed,
                     std::vector<float>& out);

} // namespace dss
} // namespace pcl
