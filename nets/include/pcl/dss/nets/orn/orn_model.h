/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/common/camera.h>
#include <pcl/dss/common/class_size_stats.h>
#include <pcl/dss/common/detection_postprocess.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/features/tsdf_volume.h>
#include <pcl/dss/nets/tensor.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace dss {

/** \brief Version of an ORN model.json that this library writes and reads (docs/orn.md, "The model folder"). */
constexpr int kORNModelFormatVersion = 1;

/** \brief File names inside an ORN model folder (the same names as an RPN's). */
constexpr const char* kORNModelFile = "model.json";
constexpr const char* kORNSpecFile = "spec.json";
constexpr const char* kORNWeightsFile = "weights.safetensors";

/** \brief Blob names the ORN specs use (models/orn_*.json): the proposals' volumes [B, C, 30, 30, 30], the 2D
 * branch's colour image [1, 3, H, W] and its regions [B, 5] (0, x1, y1, x2, y2 in the image's pixels), the class
 * scores [B, 20] and the per-class box offsets [B, 120]. */
constexpr const char* kORNInputBlob = "data";
constexpr const char* kORNImageBlob = "image";
constexpr const char* kORNRoisBlob = "rois";
constexpr const char* kORNScoreBlob = "cls_score";
constexpr const char* kORNBBoxBlob = "bbox_pred";

/** \brief What an ORN model is besides its layers and weights (model.json): the proposals' TSDF (encoding,
 * truncation, padding, grid dims), the 2D branch's image size (0 x 0: a depth-only model), the per-class
 * normalisation of the regression targets, the class size statistics of the training boxes, the weights' storage
 * type and how it was trained. */
struct ORNModelConfig
{
  TSDFEncoding encoding = TSDFEncoding::DIRECTIONAL;     ///< TSDF channels fed to the 3D branch
  float truncation = 2.f;                                ///< TSDF truncation (voxels)
  float padding = 1.25f;                                 ///< each proposal's grid covers the box scaled by this
  Eigen::Vector3i dims = Eigen::Vector3i::Constant (30); ///< voxels of a proposal's grid along its axes
  int image_width = 0;                                   ///< the 2D branch's input image (0: no 2D branch)
  int image_height = 0;
  BoxRegressionNormalization normalization = BoxRegressionNormalization::identity ();
  ClassSizeStats sizes;                                ///< size pruning ranges (no range: nothing pruned)
  DType weights_storage = DType::Float32;              ///< element type of weights.safetensors
  nlohmann::json training = nlohmann::json::object (); ///< free-form: commands, log file, iterations, seeds

  /** \brief True when the model has the 2D (image) branch. */
  bool
  hasImage () const
  {
    return image_width > 0 && image_height > 0;
  }

  /** \brief Shape of the 3D branch's input for \a batch proposals: [batch, channels, dims]. */
  Shape
  inputShape (int batch = 1) const;

  /** \brief Shape of the 2D branch's image input [1, 3, image_height, image_width]. */
  Shape
  imageShape () const;

  /** \brief Throws InvalidInput naming \a origin and the problem (bad dims, padding, truncation, image size, an
   * encoding that needs colour with no colour source, a normalisation of the wrong size). */
  void
  validate (const std::string& origin) const;

  /** \brief model.json's content. */
  nlohmann::json
  toJson () const;

  /** \brief Parse model.json; throws IOError naming \a origin and the key on a missing key, a wrong type or a
   * version other than kORNModelFormatVersion. */
  static ORNModelConfig
  fromJson (const nlohmann::json& j, const std::string& origin);
};

/** \brief A copy of \a spec with its inputs set for \a batch proposals of \a config (the image and the regions
 * when the model has the 2D branch). Throws InvalidInput when the spec lacks an input or a head, or has an image
 * input while \a config has no image size (and the other way round). */
nlohmann::json
ornSpecWithInputs (const nlohmann::json& spec, const ORNModelConfig& config, int batch);

/** \brief TSDF options of \a config (encoding, truncation) with \a threads CPU threads. */
TSDFOptions
ornTSDFOptions (const ORNModelConfig& config, int threads);

/** \brief The tight 2D box of each proposal: the pixels of the organised upright cloud \a upright_xyz (3 floats a
 * pixel, camera.width x camera.height, NaN = missing) whose points lie inside the box, as (x1, y1, x2, y2) in pixel
 * units (x2 = last column + 1); a box with no point inside gets the bounding box of its projected corners clipped
 * to the image (the whole image when none is in front of the camera). */
std::vector<Eigen::Vector4f>
proposalImageBoxes (const float* upright_xyz, const CameraModel& camera, const OrientedBox3DVector& proposals);

/** \brief The 2D branch's image input from 8-bit RGB (3 bytes a pixel, \a width x \a height): resized to
 * \a out_width x \a out_height (bilinear), scaled to [0, 1] and centred (value - 0.5), channel-major
 * [3, out_height, out_width]. */
std::vector<float>
ornImageInput (const std::uint8_t* rgb, int width, int height, int out_width, int out_height);

} // namespace dss
} // namespace pcl
