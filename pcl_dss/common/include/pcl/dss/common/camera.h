/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl {
namespace dss {

/** \brief A pinhole RGB-D camera with SUN RGB-D's conventions (see DESIGN.md, "Coordinate frames").
 *
 * Camera frame: x right, y down, z forward. Upright frame: x right, y forward, z up, reached by
 * p_up = Rtilt * (x, z, -y). Pixel (u, v) are 0-based array indices; \a pixel_offset is added before
 * back-projection: 1 reproduces the SUN RGB-D toolbox, which back-projects 1-based pixel coordinates, 0 the usual
 * convention (TUM, PCL).
 */
struct CameraModel
{
  float fx = 0.f, fy = 0.f, cx = 0.f, cy = 0.f;
  int width = 0, height = 0;
  Eigen::Matrix3f Rtilt = Eigen::Matrix3f::Identity (); ///< tilt only (no yaw), camera-like -> upright
  float pixel_offset = 1.f;

  CameraModel () = default;
  CameraModel (float fx_, float fy_, float cx_, float cy_, int w, int h, float offset = 1.f)
      : fx (fx_), fy (fy_), cx (cx_), cy (cy_), width (w), height (h), pixel_offset (offset)
  {}

  /** \brief From a 3x3 intrinsics matrix K = [fx 0 cx; 0 fy cy; 0 0 1]. */
  static CameraModel
  fromK (const Eigen::Matrix3f& K, int width, int height, float pixel_offset = 1.f);

  /** \brief The 3x3 intrinsics matrix. */
  Eigen::Matrix3f
  K () const;

  /** \brief True if focal lengths are positive and finite and the image size is positive. */
  bool
  isValid () const;

  /** \brief Back-project pixel (u, v) (0-based) with depth \a z (m) into the camera frame. */
  Eigen::Vector3f
  backProject (float u, float v, float z) const
  {
    return {(u + pixel_offset - cx) * z / fx, (v + pixel_offset - cy) * z / fy, z};
  }

  /** \brief Project a camera-frame point to pixel coordinates (0-based, continuous). z must be > 0. */
  Eigen::Vector2f
  project (const Eigen::Vector3f& p) const
  {
    return {fx * p.x () / p.z () + cx - pixel_offset, fy * p.y () / p.z () + cy - pixel_offset};
  }

  /** \brief The rotation taking camera-frame points to the upright frame: Rtilt * [1 0 0; 0 0 1; 0 -1 0]. */
  Eigen::Matrix3f
  cameraToUpright () const;

  /** \brief Camera frame -> upright frame. */
  Eigen::Vector3f
  toUpright (const Eigen::Vector3f& p_cam) const
  {
    return cameraToUpright () * p_cam;
  }

  /** \brief Upright frame -> camera frame. */
  Eigen::Vector3f
  toCamera (const Eigen::Vector3f& p_up) const
  {
    return cameraToUpright ().transpose () * p_up;
  }

  /** \brief Project an upright-frame point; returns false if it lies behind the camera. */
  bool
  projectUpright (const Eigen::Vector3f& p_up, Eigen::Vector2f& uv, float& depth) const;

  /** \brief Rtilt from a SUN RGB-D extrinsics 3x3 block E: [1 0 0;0 0 1;0 -1 0] * E * [1 0 0;0 0 -1;0 1 0]. */
  static Eigen::Matrix3f
  rtiltFromExtrinsics (const Eigen::Matrix3f& E);

  /** \brief The inverse of \ref rtiltFromExtrinsics. */
  static Eigen::Matrix3f
  extrinsicsFromRtilt (const Eigen::Matrix3f& Rtilt);

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

/** \brief Which frame back-projected points are expressed in. */
enum class PointFrame
{
  CAMERA, ///< x right, y down, z forward
  UPRIGHT ///< x right, y forward, z up (after Rtilt)
};

/** \brief The back-projection factors of a camera's pixels, (u + pixel_offset - cx) / fx per column and
 * (v + pixel_offset - cy) / fy per row, as depthRowToPoints takes them. Both converters (depthToPoints and
 * DepthImageToPointCloud) get them from here, so they give the same floats. */
class PixelFactors
{
public:
  /** \brief Fills the column factors of \a camera (reusing the storage of a previous call). */
  void
  setCamera (const CameraModel& camera);
  /** \brief camera.width factors, one per column. */
  const float*
  columns () const
  {
    return x_.data ();
  }
  /** \brief The factor of row \a v. */
  float
  row (int v) const
  {
    return (static_cast<float> (v) + oy_) * ify_;
  }

private:
  std::vector<float> x_;
  float oy_ = 0.f, ify_ = 0.f;
};

/** \brief One image row of depthToPoints, as three arrays: the converter's inner loop, shared by depthToPoints and
 * DepthImageToPointCloud so both give the same floats. Branch-free (a hole is a NaN, not a jump), so compilers
 * vectorise it.
 * \param[in] depth_row \a width depths in metres; 0, negative, NaN or > \a max_depth = missing
 * \param[in] x_factor per column, (u + pixel_offset - cx) * (1 / fx) (PixelFactors::columns)
 * \param[in] y_factor of the row, (v + pixel_offset - cy) * (1 / fy) (PixelFactors::row)
 * \param[in] R camera-to-upright rotation (CameraModel::cameraToUpright), or nullptr for the camera frame
 * \param[out] x, y, z \a width coordinates each; NaN where depth is missing
 * \return the number of valid pixels of the row
 */
int
depthRowToPoints (const float* depth_row, int width, const float* x_factor, float y_factor, const Eigen::Matrix3f* R,
                  float max_depth, float* x, float* y, float* z);

/** \brief PCL-free core of depth-to-cloud conversion.
 *
 * \param[in] depth row-major depth in metres, width x height; 0, negative, NaN or > \a max_depth = missing
 * \param[in] camera intrinsics (and Rtilt for the upright frame)
 * \param[in] frame the frame of the output points
 * \param[out] xyz 3 floats per pixel (organised, row-major); NaN where depth is missing
 * \param[in] max_depth depths beyond this are treated as missing (SUN RGB-D ignores > 8 m)
 * \return the number of valid points
 */
std::size_t
depthToPoints (const float* depth, const CameraModel& camera, PointFrame frame, float* xyz, float max_depth = 8.f);

} // namespace dss
} // namespace pcl
