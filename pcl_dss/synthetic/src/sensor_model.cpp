/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/synthetic/sensor_model.h>

#include <pcl/dss/common/error.h>

#include "random.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl {
namespace dss {

using synth_detail::hash64;
using synth_detail::hashUniform;
using synth_detail::Rng;

std::string
sensorName (SensorType type)
{
  switch (type) {
  case SensorType::KINECT_V1:
    return "kv1";
  case SensorType::KINECT_V2:
    return "kv2";
  case SensorType::XTION:
    return "xtion";
  case SensorType::REALSENSE:
    return "realsense";
  }
  return "unknown";
}

bool
sensorFromName (const std::string& name, SensorType& type)
{
  for (SensorType t : {SensorType::KINECT_V1, SensorType::KINECT_V2, SensorType::XTION, SensorType::REALSENSE})
    if (sensorName (t) == name) {
      type = t;
      return true;
    }
  return false;
}

DepthSensorModel
DepthSensorModel::preset (SensorType type)
{
  DepthSensorModel m;
  m.type = type;
  switch (type) {
  case SensorType::KINECT_V1:
    // SUN RGB-D kv1 (NYUv2 / B3DO crops): 561 x 427
    m.intrinsics = CameraModel (518.857901f, 519.469611f, 284.582449f, 208.736166f, 561, 427, 1.f);
    m.min_range = 0.5f;
    m.max_range = 6.5f;
    m.disparity_based = true;
    m.baseline = 0.075f;
    m.disparity_step = 0.125f;
    m.disparity_noise = 0.07f;
    break;
  case SensorType::KINECT_V2:
    m.intrinsics = CameraModel (529.5f, 529.5f, 365.f, 265.f, 730, 530, 1.f);
    m.min_range = 0.5f;
    m.max_range = 7.0f;
    m.disparity_based = false;
    m.baseline = 0.f;
    m.grazing_cos_min = 0.12f;
    m.grazing_cos_soft = 0.3f;
    m.edge_drop = 0.85f;
    m.edge_band = 2;
    m.dropout_rate = 0.02f;
    m.far_dropout = 0.5f;
    m.dropout_blobs = 8;
    m.blob_radius = 16.f;
    break;
  case SensorType::XTION:
    m.intrinsics = CameraModel (570.342205f, 570.342205f, 291.f, 231.f, 591, 441, 1.f);
    m.min_range = 0.5f;
    m.max_range = 6.0f;
    m.disparity_based = true;
    m.baseline = 0.075f;
    m.disparity_step = 0.125f;
    m.disparity_noise = 0.08f;
    break;
  case SensorType::REALSENSE:
    // active stereo: shorter range, more noise and holes
    m.intrinsics = CameraModel (693.74469f, 693.74469f, 360.431915f, 264.75f, 681, 531, 1.f);
    m.min_range = 0.35f;
    m.max_range = 5.5f;
    m.disparity_based = true;
    m.baseline = 0.07f;
    m.disparity_step = 0.0625f;
    m.disparity_noise = 0.12f;
    m.grazing_cos_min = 0.15f;
    m.grazing_cos_soft = 0.38f;
    m.dropout_rate = 0.03f;
    m.far_dropout = 0.4f;
    m.edge_band = 2;
    m.dropout_blobs = 10;
    m.blob_radius = 16.f;
    break;
  }
  return m;
}

DepthSensorModel
DepthSensorModel::scaled (float s) const
{
  if (!(s > 0.f) || !std::isfinite (s))
    DSS_THROW (InvalidInput, "pcl::dss::DepthSensorModel::scaled", "scale must be positive");
  DepthSensorModel m = *this;
  m.intrinsics.fx *= s;
  m.intrinsics.fy *= s;
  m.intrinsics.cx = (intrinsics.cx - intrinsics.pixel_offset + 0.5f) * s + intrinsics.pixel_offset - 0.5f;
  m.intrinsics.cy = (intrinsics.cy - intrinsics.pixel_offset + 0.5f) * s + intrinsics.pixel_offset - 0.5f;
  m.intrinsics.width = std::max (1, static_cast<int> (std::lround (intrinsics.width * s)));
  m.intrinsics.height = std::max (1, static_cast<int> (std::lround (intrinsics.height * s)));
  return m;
}

float
DepthSensorModel::measure (float z, float noise) const
{
  if (!(z > 0.f))
    return 0.f;
  if (disparity_based) {
    const float fb = intrinsics.fx * baseline;
    const float d = fb / z + noise;
    const float q = std::round (d / disparity_step) * disparity_step;
    if (!(q > 0.f))
      return 0.f;
    return fb / q;
  }
  return z + noise * (tof_noise_const + tof_noise_quad * z * z);
}

float
DepthSensorModel::maxDepthError (float z) const
{
  const float file_rounding = 0.0005f;
  if (disparity_based) {
    const float fb = intrinsics.fx * baseline;
    const float e = 2.5f * disparity_noise + 0.5f * disparity_step;
    const float d = fb / z;
    if (d - e <= 0.f)
      return std::numeric_limits<float>::infinity ();
    return std::max (fb / (d - e) - z, z - fb / (d + e)) + file_rounding;
  }
  return 2.5f * (tof_noise_const + tof_noise_quad * z * z) + file_rounding;
}

void
simulateDepthSensor (const DepthSensorModel& model, const IdealDepthInput& in, std::uint64_t seed,
                     std::vector<float>& out)
{
  if (!in.depth || in.width <= 0 || in.height <= 0)
    DSS_THROW (InvalidInput, "pcl::dss::simulateDepthSensor", "no ideal depth");
  const int W = in.width, H = in.height;
  const std::size_t N = static_cast<std::size_t> (W) * H;
  out.assign (N, 0.f);
  const float cmin = model.grazing_cos_min, csoft = std::max (model.grazing_cos_soft, cmin + 1e-6f);
  const int clump = std::max (1, static_cast<int> (std::lround (3.f * W / 640.f))); // dropout clump size (pixels)

  // depth edges: a neighbour (8-connected) much farther or nearer, or with no return at all; then widened to
  // a band of edge_band pixels
  std::vector<std::uint8_t> edge (N, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t> (v) * W + u;
      const float z = in.depth[i];
      if (!(z > 0.f))
        continue;
      for (int dv = -1; dv <= 1 && !edge[i]; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if ((du == 0 && dv == 0) || uu < 0 || vv < 0 || uu >= W || vv >= H)
            continue;
          const float zn = in.depth[static_cast<std::size_t> (vv) * W + uu];
          if (!(zn > 0.f) || std::abs (zn - z) > model.edge_threshold * z) {
            edge[i] = 1;
            break;
          }
        }
    }
  for (int pass = 1; pass < model.edge_band; ++pass) {
    std::vector<std::uint8_t> grown = edge;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const std::size_t i = static_cast<std::size_t> (v) * W + u;
        if (edge[i])
          continue;
        if ((u > 0 && edge[i - 1]) || (u + 1 < W && edge[i + 1]) || (v > 0 && edge[i - W])
            || (v + 1 < H && edge[i + W]))
          grown[i] = 1;
      }
    edge.swap (grown);
  }

  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t> (v) * W + u;
      const float z = in.depth[i];
      if (!(z > 0.f) || z < model.min_range || z > model.max_range)
        continue;
      if (in.shadow && in.shadow[i])
        continue;
      const std::uint64_t key = hash64 (seed, i);
      auto rnd = [&] (std::uint64_t k) { return hashUniform (hash64 (key, k)); };
      if (in.ir_absorption && rnd (1) < in.ir_absorption[i])
        continue;
      if (in.cos_incidence) {
        const float c = in.cos_incidence[i];
        if (c < cmin)
          continue;
        if (c < csoft && rnd (2) < (csoft - c) / (csoft - cmin))
          continue;
      }
      // random dropouts come in small ragged clumps (real sensors rarely lose isolated pixels): a cell of
      // clump x clump pixels drops with probability p / 0.75, then 75% of its pixels
      const float zr = z / model.max_range;
      const float p_drop = model.dropout_rate + model.far_dropout * zr * zr * zr * zr;
      const std::uint64_t cell = hash64 (seed ^ 0xd50ull, (static_cast<std::uint64_t> (v / clump) << 32)
                                                              | static_cast<std::uint64_t> (u / clump));
      if (hashUniform (cell) < p_drop / 0.75f && rnd (3) < 0.75f)
        continue;
      if (edge[i] && rnd (4) < model.edge_drop)
        continue;
      // Gaussian noise clipped at 2.5 sigma (two uniforms -> Box-Muller)
      const float u1 = std::max (rnd (5), 1e-7f), u2 = rnd (6);
      float g = std::sqrt (-2.f * std::log (u1)) * std::cos (6.2831853f * u2);
      g = std::max (-2.5f, std::min (2.5f, g));
      const float noise = model.disparity_based ? g * model.disparity_noise : g;
      const float m = model.measure (z, noise);
      if (m > 0.f && m <= model.max_range * 1.2f)
        out[i] = m;
    }
  }

  // missing blobs (specularities, IR interference): ragged ellipses
  Rng rng (hash64 (seed, 0xb10bull));
  const int blobs = rng.uniformInt (0, std::max (0, model.dropout_blobs));
  const float rscale = static_cast<float> (W) / 640.f;
  for (int b = 0; b < blobs; ++b) {
    const float cu = rng.uniform (0.f, static_cast<float> (W)), cv = rng.uniform (0.f, static_cast<float> (H));
    const float ru = rng.uniform (2.f, model.blob_radius) * rscale + 0.5f;
    const float rv = rng.uniform (2.f, model.blob_radius) * rscale + 0.5f;
    const std::uint64_t bkey = rng.next ();
    for (int v = std::max (0, static_cast<int> (cv - rv)); v <= std::min (H - 1, static_cast<int> (cv + rv)); ++v)
      for (int u = std::max (0, static_cast<int> (cu - ru)); u <= std::min (W - 1, static_cast<int> (cu + ru)); ++u) {
        const float a = (u - cu) / ru, c = (v - cv) / rv;
        const float r2 = a * a + c * c;
        const std::size_t i = static_cast<std::size_t> (v) * W + u;
        if (r2 < 1.f && hashUniform (hash64 (bkey, i)) < 1.2f - 0.5f * r2)
          out[i] = 0.f;
      }
  }
}

} // namespace dss
} // namespace pcl
