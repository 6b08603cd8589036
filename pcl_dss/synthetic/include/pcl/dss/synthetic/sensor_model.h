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

/** \brief A depth sensor's geometry and error model (what \ref simulateDepthSensor applies to ideal depth).
 *
 * Structured-light and stereo sensors measure disparity d = f b / z, which is quantised to \a disparity_step
 * pixels after Gaussian noise of \a disparity_noise pixels, so the depth step grows with z^2 (Kinect v1:
 * about 3 cm at 3 m); the IR projector's shadow leaves no depth behind foreground edges. Time-of-flight
 * (Kinect v2) has noise a + b z^2 and 1 mm steps. All of them lose depth at grazing angles, next to depth
 * discontinuities, on IR-absorbing or specular surfaces (screens, glass), beyond their range and in random
 * dropouts.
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
  float disparity_noise = 0.07f;   ///< Gaussian disparity noise (pixels, clipped at 2.5 sigma)
  float tof_noise_const = 0.0015f; ///< time of flight: noise sigma a (m)
  float tof_noise_quad = 0.0012f;  ///< time of flight: noise sigma b (1/m), sigma = a + b z^2
  float grazing_cos_min = 0.10f;   ///< |cos incidence| below this: always missing
  float grazing_cos_soft = 0.30f;  ///< between min and soft: missing with a linearly falling probability
  float edge_threshold = 0.05f;    ///< a neighbour farther by this share of z marks a depth edge
  float edge_drop = 0.65f;         ///< probability that an edge pixel is missing
  int edge_band = 1;               ///< width (pixels) of the band around depth edges where pixels may drop
  float dropout_rate = 0.015f;     ///< random missing share, near range (in ragged clumps of ~3 px at 640 px width)
  float far_dropout = 0.35f;       ///< extra missing share at max_range (grows as (z / max_range)^4)
  int dropout_blobs = 10;          ///< at most this many missing blobs per frame
  float blob_radius = 18.f;        ///< largest blob radius (pixels, at 640 px image width)

  /** \brief The preset of \a type: SUN RGB-D's intrinsics and image size, and a typical error model. */
  static DepthSensorModel
  preset (SensorType type);

  /** \brief The model with intrinsics scaled by \a s (image size rounded; for fast tests). */
  DepthSensorModel
  scaled (float s) const;

  /** \brief Largest error |measured - true| that the noise and quantisation can give at true depth \a z (m),
   * including the 1 mm of the SUN RGB-D depth PNG. */
  float
  maxDepthError (float z) const;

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
};

/** \brief Apply \a model to ideal depth: \a out gets the measured depth in metres, 0 where missing.
 * Deterministic in (\a seed, pixel) and independent of threads. \throws InvalidInput for a size mismatch or
 * null depth. */
void
simulateDepthSensor (const DepthSensorModel& model, const IdealDepthInput& in, std::uint64_t seed,
                     std::vector<float>& out);

} // namespace dss
} // namespace pcl
