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

namespace {

/** Depth edges: a neighbour (8-connected) much farther or nearer, or with no return at all; then widened to a
 * band of edge_band pixels. */
std::vector<std::uint8_t>
depthEdges (const DepthSensorModel& model, const IdealDepthInput& in)
{
  const int W = in.width, H = in.height;
  std::vector<std::uint8_t> edge (static_cast<std::size_t> (W) * H, 0);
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
  return edge;
}

/** About standard normal from one hash: the sum of four 16-bit uniforms (Irwin-Hall), centred and scaled. */
float
hashNormal (std::uint64_t h)
{
  float s = 0.f;
  for (int k = 0; k < 4; ++k, h >>= 16)
    s += static_cast<float> (h & 0xffffu) * (1.f / 65536.f);
  return (s - 2.f) * 1.7320508f;
}

/** One octave of value noise at lattice spacing \a cell (pixels): normal values on the lattice, smoothstep
 * interpolation renormalised so that every pixel has unit variance (no grid pattern in the thresholded field);
 * \a acc gets \a weight times it. */
void
addOctave (std::uint64_t key, int W, int H, float cell, float weight, std::vector<float>& acc)
{
  const float ou = cell * hashUniform (hash64 (key, 1)), ov = cell * hashUniform (hash64 (key, 2));
  const int nu = static_cast<int> ((W + ou) / cell) + 2, nv = static_cast<int> ((H + ov) / cell) + 2;
  std::vector<float> node (static_cast<std::size_t> (nu) * nv);
  for (int j = 0; j < nv; ++j)
    for (int k = 0; k < nu; ++k)
      node[static_cast<std::size_t> (j) * nu + k]
          = hashNormal (hash64 (key, (static_cast<std::uint64_t> (j) << 32) | static_cast<std::uint64_t> (k)));
  std::vector<int> iu (W);
  std::vector<float> wu (W);
  for (int u = 0; u < W; ++u) {
    const float x = (u + ou) / cell;
    iu[u] = static_cast<int> (x);
    const float f = x - iu[u];
    wu[u] = f * f * (3.f - 2.f * f);
  }
  for (int v = 0; v < H; ++v) {
    const float y = (v + ov) / cell;
    const int iv = static_cast<int> (y);
    const float fy = y - iv, wv = fy * fy * (3.f - 2.f * fy);
    const float* r0 = &node[static_cast<std::size_t> (iv) * nu];
    const float* r1 = r0 + nu;
    const float nv2 = (1.f - wv) * (1.f - wv) + wv * wv;
    for (int u = 0; u < W; ++u) {
      const float a = wu[u], k0 = r0[iu[u]], k1 = r0[iu[u] + 1], k2 = r1[iu[u]], k3 = r1[iu[u] + 1];
      const float val = (1.f - wv) * ((1.f - a) * k0 + a * k1) + wv * ((1.f - a) * k2 + a * k3);
      const float norm = std::sqrt (((1.f - a) * (1.f - a) + a * a) * nv2);
      acc[static_cast<std::size_t> (v) * W + u] += weight * val / norm;
    }
  }
}

/** The hole field: three octaves of value noise (blob size \a scale, scale / 2, scale / 4) and per-pixel noise of
 * weight \a roughness, mapped through the normal CDF to about uniform in [0, 1) at every pixel. A pixel is lost
 * where the field is below its loss probability: the share lost follows the probability, the holes are blobs. */
void
holeField (std::uint64_t key, int W, int H, float scale, float roughness, std::vector<float>& field)
{
  const std::size_t N = static_cast<std::size_t> (W) * H;
  field.assign (N, 0.f);
  const float weights[3] = {1.f, 0.6f, 0.35f};
  float var = roughness * roughness;
  for (int o = 0; o < 3; ++o) {
    addOctave (hash64 (key, 100 + o), W, H, std::max (1.f, scale / static_cast<float> (1 << o)), weights[o], field);
    var += weights[o] * weights[o];
  }
  const float inv = 1.f / std::sqrt (2.f * var);
  for (std::size_t i = 0; i < N; ++i) {
    const float g = field[i] + roughness * hashNormal (hash64 (key, i));
    field[i] = 0.5f * std::erfc (-g * inv);
  }
}

/** Loss probability of the border bands: 1 inside a side's hard band (its inner edge ragged), then a ramp of
 * soft_amp falling to 0 across the soft width. Widths are drawn per frame. */
class BorderLoss
{
public:
  BorderLoss (const DepthSensorModel& m, std::uint64_t key, int W, int H) : W_ (W), H_ (H)
  {
    const BorderBand* bands[4] = {&m.border_left, &m.border_right, &m.border_top, &m.border_bottom};
    for (int s = 0; s < 4; ++s) {
      const BorderBand& b = *bands[s];
      const float extent = s < 2 ? static_cast<float> (W) : static_cast<float> (H);
      const float t = hashUniform (hash64 (key, s));
      side_[s].hard = (b.hard_min + (b.hard_max - b.hard_min) * t) * extent;
      side_[s].soft = b.soft * extent;
      side_[s].amp = b.soft_amp;
      side_[s].active = side_[s].hard > 0.f || (side_[s].soft > 0.f && side_[s].amp > 0.f);
      // ragged inner edge: a smooth profile along the side (period about 1/20 of the side), clipped to
      // +-raggedness of the band's width so that the band never closes
      const int len = s < 2 ? H : W;
      side_[s].hard_at.assign (len, side_[s].hard);
      const float cell = std::max (2.f, len / 20.f), rag = std::max (0.f, std::min (1.f, m.border_raggedness));
      for (int k = 0; k < len && side_[s].hard > 0.f; ++k) {
        const float x = k / cell;
        const int i0 = static_cast<int> (x);
        const float f = x - i0, w = f * f * (3.f - 2.f * f);
        const std::uint64_t row = static_cast<std::uint64_t> (s) << 32;
        const float a = hashNormal (hash64 (key ^ 0x5eedull, row | static_cast<std::uint64_t> (i0)));
        const float b2 = hashNormal (hash64 (key ^ 0x5eedull, row | static_cast<std::uint64_t> (i0 + 1)));
        const float j = std::max (-1.f, std::min (1.f, 0.5f * ((1.f - w) * a + w * b2)));
        side_[s].hard_at[k] = side_[s].hard * (1.f + rag * j);
      }
    }
  }

  float
  loss (int u, int v) const
  {
    float keep = 1.f;
    const float dist[4] = {u + 0.5f, W_ - u - 0.5f, v + 0.5f, H_ - v - 0.5f};
    const int along[4] = {v, v, u, u};
    for (int s = 0; s < 4; ++s) {
      const Side& sd = side_[s];
      if (!sd.active)
        continue;
      const float d = dist[s] - sd.hard_at[along[s]];
      if (d < 0.f)
        return 1.f;
      if (d < sd.soft)
        keep *= 1.f - sd.amp * (1.f - d / sd.soft);
    }
    return 1.f - keep;
  }

private:
  struct Side
  {
    float hard = 0.f, soft = 0.f, amp = 0.f;
    bool active = false;
    std::vector<float> hard_at; ///< the hard band's width at each pixel along the side
  };
  int W_, H_;
  Side side_[4];
};

} // namespace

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
    // SUN RGB-D kv1 (NYUv2 / B3DO crops): 561 x 427; the registration leaves a band without depth on the right
    // and a few rows at the bottom
    m.intrinsics = CameraModel (518.857901f, 519.469611f, 284.582449f, 208.736166f, 561, 427, 1.f);
    m.min_range = 0.5f;
    m.max_range = 6.5f;
    m.disparity_based = true;
    m.baseline = 0.075f;
    m.disparity_step = 0.125f;
    m.disparity_noise = 0.055f;
    m.hole_rate_min = 0.10f;
    m.hole_rate_max = 0.20f;
    m.border_right = {0.03f, 0.05f, 0.02f, 0.5f};
    m.border_left = {0.f, 0.008f, 0.03f, 0.3f};
    m.border_bottom = {0.f, 0.012f, 0.02f, 0.4f};
    break;
  case SensorType::KINECT_V2:
    // time of flight: no registration band, ragged speckle towards the left and right borders
    m.intrinsics = CameraModel (529.5f, 529.5f, 365.f, 265.f, 730, 530, 1.f);
    m.min_range = 0.5f;
    m.max_range = 7.0f;
    m.disparity_based = false;
    m.baseline = 0.f;
    m.grazing_cos_min = 0.12f;
    m.grazing_cos_soft = 0.3f;
    m.edge_drop = 0.85f;
    m.edge_band = 2;
    m.hole_rate_min = 0.06f;
    m.hole_rate_max = 0.12f;
    m.far_dropout = 0.5f;
    m.hole_scale = 10.f;
    m.border_right = {0.f, 0.004f, 0.10f, 0.6f};
    m.border_left = {0.f, 0.002f, 0.07f, 0.4f};
    break;
  case SensorType::XTION:
    // the same PrimeSense design as Kinect v1: its noise, its registration bands on all four sides
    m.intrinsics = CameraModel (570.342205f, 570.342205f, 291.f, 231.f, 591, 441, 1.f);
    m.min_range = 0.5f;
    m.max_range = 6.0f;
    m.disparity_based = true;
    m.baseline = 0.075f;
    m.disparity_step = 0.125f;
    m.disparity_noise = 0.055f;
    m.hole_rate_min = 0.09f;
    m.hole_rate_max = 0.18f;
    m.border_right = {0.03f, 0.065f, 0.02f, 0.5f};
    m.border_left = {0.f, 0.015f, 0.02f, 0.4f};
    m.border_top = {0.005f, 0.025f, 0.02f, 0.4f};
    m.border_bottom = {0.005f, 0.02f, 0.02f, 0.4f};
    break;
  case SensorType::REALSENSE:
    // active stereo: shorter range, more noise and holes; the left columns have no match in the right image
    m.intrinsics = CameraModel (693.74469f, 693.74469f, 360.431915f, 264.75f, 681, 531, 1.f);
    m.min_range = 0.35f;
    m.max_range = 5.5f;
    m.disparity_based = true;
    m.baseline = 0.07f;
    m.disparity_step = 0.0625f;
    m.disparity_noise = 0.12f;
    m.grazing_cos_min = 0.15f;
    m.grazing_cos_soft = 0.38f;
    m.hole_rate_min = 0.05f;
    m.hole_rate_max = 0.15f;
    m.far_dropout = 0.4f;
    m.edge_band = 2;
    m.hole_scale = 18.f;
    m.border_left = {0.03f, 0.06f, 0.03f, 0.6f};
    m.border_top = {0.f, 0.01f, 0.02f, 0.3f};
    m.border_bottom = {0.f, 0.01f, 0.02f, 0.3f};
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

DepthSensorModel
DepthSensorModel::withoutRandomHoles () const
{
  DepthSensorModel m = *this;
  m.hole_rate_min = m.hole_rate_max = 0.f;
  m.far_dropout = 0.f;
  m.border_left = m.border_right = m.border_top = m.border_bottom = BorderBand ();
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

float
DepthSensorModel::depthSigma (float z) const
{
  const float clipped = 0.98872f; // deviation of a unit Gaussian clipped at +-2.5
  if (!(z > 0.f))
    return 0.f;
  if (disparity_based) {
    const float fb = intrinsics.fx * baseline;
    const float n = clipped * disparity_noise;
    return z * z / fb * std::sqrt (n * n + disparity_step * disparity_step / 12.f);
  }
  return clipped * (tof_noise_const + tof_noise_quad * z * z);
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
  const std::vector<std::uint8_t> edge = depthEdges (model, in);

  // the frame's blob share, the smooth hole field (uniform in [0, 1) at every pixel) and the border bands
  const float hole_rate
      = model.hole_rate_min + (model.hole_rate_max - model.hole_rate_min) * hashUniform (hash64 (seed, 0x4a7eull));
  std::vector<float> field;
  holeField (hash64 (seed, 0xf1e1dull), W, H, std::max (1.f, model.hole_scale * W / 640.f), model.hole_roughness,
             field);
  const BorderLoss border (model, hash64 (seed, 0xb0bdull), W, H);
  // the blob share varies over the image (a log-normal factor of mean 1 on regions of 10 blob sizes) and, given
  // the surfaces, from one surface to the next
  std::vector<float> patch;
  if (hole_rate > 0.f && model.hole_patchiness > 0.f) {
    const float sp = model.hole_patchiness;
    patch.assign (N, 0.f);
    addOctave (hash64 (seed, 0x9a7cull), W, H, std::max (1.f, 10.f * model.hole_scale * W / 640.f), 1.f, patch);
    for (float& x : patch)
      x = std::exp (sp * x - 0.5f * sp * sp);
  }
  const float ss = in.surface ? model.surface_spread : 0.f;
  std::int32_t last_surface = 0;
  bool have_surface = false;
  float surface_factor = 1.f;

  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t> (v) * W + u;
      const float z = in.depth[i];
      if (!(z > 0.f) || z < model.min_range || z > model.max_range)
        continue;
      if (in.shadow && in.shadow[i])
        continue;
      const float c = in.cos_incidence ? in.cos_incidence[i] : 1.f;
      if (c < cmin)
        continue;
      // probability of keeping the pixel, one factor per cause; the pixel is lost where the field lies below
      // the loss, so that neighbours with similar losses go together (blobs) instead of one by one
      const float zr = z / model.max_range;
      const float grazing = std::max (0.f, std::min (1.f, (csoft - c) / (csoft - cmin)));
      if (ss > 0.f && (!have_surface || in.surface[i] != last_surface)) {
        have_surface = true;
        last_surface = in.surface[i];
        const float n = hashNormal (hash64 (seed ^ 0x5afull, static_cast<std::uint64_t> (last_surface)));
        surface_factor = std::exp (ss * n - 0.5f * ss * ss);
      }
      const float local = hole_rate * (patch.empty () ? 1.f : patch[i]) * surface_factor;
      const float blob = std::min (1.f, local * (0.5f + zr) * (2.f - c));
      float keep = (1.f - blob) * (1.f - std::min (1.f, model.far_dropout * zr * zr * zr * zr)) * (1.f - grazing)
                   * (1.f - border.loss (u, v));
      if (in.ir_absorption)
        keep *= 1.f - std::max (0.f, std::min (1.f, in.ir_absorption[i]));
      if (!(keep > 0.f) || field[i] < 1.f - keep)
        continue;
      const std::uint64_t key = hash64 (seed, i);
      if (edge[i] && hashUniform (hash64 (key, 4)) < model.edge_drop)
        continue;
      // Gaussian noise clipped at 2.5 sigma (two uniforms -> Box-Muller)
      const float u1 = std::max (hashUniform (hash64 (key, 5)), 1e-7f), u2 = hashUniform (hash64 (key, 6));
      float g = std::sqrt (-2.f * std::log (u1)) * std::cos (6.2831853f * u2);
      g = std::max (-2.5f, std::min (2.5f, g));
      const float noise = model.disparity_based ? g * model.disparity_noise : g;
      const float m = model.measure (z, noise);
      if (m > 0.f && m <= model.max_range * 1.2f)
        out[i] = m;
    }
  }
}

} // namespace dss
} // namespace pcl
