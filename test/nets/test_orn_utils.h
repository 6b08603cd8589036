/*
 * pcl_dss: helpers of the ORN tests (test_orn_*.cpp, test_cuda_orn.cpp): down-scaled models, a small scene with
 * proposals, and the ORN assembled by hand from Net + computeTSDF + postprocessDetections as the reference.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "test_rpn_utils.h"

#include <pcl/dss/common/frame.h>
#include <pcl/dss/features/tsdf_core.h>
#include <pcl/dss/nets/backend.h>
#include <pcl/dss/nets/orn/object_recognition_network.h>
#include <pcl/dss/nets/orn/orn_model.h>
#include <pcl/dss/nets/rpn/rpn_model.h>
#include <pcl/dss/nets/weights.h>
#include <pcl/dss/synthetic/scene_generator.h>

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

namespace pcl {
namespace dss {
namespace test {

/** Grids of 8^3 (orn_tiny*.json), a non-trivial regression normalisation; \a rgbd: the 32 x 24 image branch. */
inline ORNModelConfig
tinyORNConfig (bool rgbd)
{
  ORNModelConfig c;
  c.dims = Eigen::Vector3i (8, 8, 8);
  if (rgbd) {
    c.image_width = 32;
    c.image_height = 24;
  }
  for (std::size_t i = 0; i < c.normalization.mean.size (); ++i) {
    c.normalization.mean[i] = 0.01f * static_cast<float> (i % 7) - 0.03f;
    c.normalization.stddev[i] = 0.1f + 0.02f * static_cast<float> (i % 5);
  }
  return c;
}

/** Tight 2D boxes by brute force: every pixel whose point lies in the box (x2, y2 exclusive); a box without
 * points: (-1, -1, -1, -1). */
inline std::vector<Eigen::Vector4f>
bruteForceImageBoxes (const std::vector<float>& xyz, const CameraModel& camera, const OrientedBox3DVector& boxes)
{
  std::vector<Eigen::Vector4f> out;
  for (const OrientedBox3D& b : boxes) {
    int u0 = std::numeric_limits<int>::max (), v0 = u0, u1 = -1, v1 = -1;
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u) {
        const float* p = xyz.data () + 3 * (static_cast<std::size_t> (v) * camera.width + u);
        const Eigen::Vector3f q (p[0], p[1], p[2]);
        if (!q.allFinite () || !b.contains (q))
          continue;
        u0 = std::min (u0, u);
        v0 = std::min (v0, v);
        u1 = std::max (u1, u);
        v1 = std::max (v1, v);
      }
    out.push_back (u1 < 0 ? Eigen::Vector4f::Constant (-1.f) : Eigen::Vector4f (u0, v0, u1 + 1, v1 + 1));
  }
  return out;
}

/** A synthetic frame (quarter size, with colour) with its upright cloud and proposals: each ground-truth box
 * shifted and scaled a little, and random boxes in front of the camera. */
struct ORNScene
{
  RPNTrainingImage image;
  std::vector<std::uint8_t> rgb;
  OrientedBox3DVector proposals;

  ORNFrame
  frame (bool with_colour = true) const
  {
    ORNFrame f;
    f.upright_xyz = image.points.data ();
    f.rgb = with_colour ? rgb.data () : nullptr;
    f.camera = image.camera;
    return f;
  }
};

inline ORNScene
ornScene (std::uint64_t index, int random_boxes = 4, std::uint64_t seed = 5)
{
  SyntheticSceneGenerator gen (smallScenes ());
  SyntheticSceneInfo info;
  const RGBDFrame f = gen.generate (index, &info);
  ORNScene s;
  s.image = rpnTrainingImage (f, info.room_yaw);
  if (!f.colorRegistered ())
    throw InvalidInput ("[ornScene] the synthetic frame has no registered colour");
  s.rgb = f.rgb;
  std::mt19937_64 rng (seed);
  std::uniform_real_distribution<float> u (-1.f, 1.f);
  for (const OrientedBox3D& g : s.image.boxes) {
    OrientedBox3D b = g;
    b.centroid += 0.1f * Eigen::Vector3f (u (rng), u (rng), u (rng)).cwiseProduct (g.half_size);
    b.half_size = b.half_size.cwiseProduct (Eigen::Vector3f::Constant (1.f)
                                            + 0.1f * Eigen::Vector3f (u (rng), u (rng), u (rng)));
    b.label = 0;
    b.name.clear ();
    s.proposals.push_back (b);
  }
  // random boxes that hold points (those without are covered by TightImageBoxesMatchBruteForce)
  for (int k = 0, tries = 0; k < random_boxes && tries < 1000; ++tries) {
    const OrientedBox3D b = OrientedBox3D::fromYaw (
        Eigen::Vector3f (1.5f * u (rng), 2.5f + 1.5f * u (rng), -0.6f + 0.5f * u (rng)), u (rng),
        Eigen::Vector3f (0.3f, 0.4f, 0.3f) + 0.2f * Eigen::Vector3f (u (rng), u (rng), u (rng)).cwiseAbs ());
    if (bruteForceImageBoxes (s.image.points, s.image.camera, {b})[0][0] < 0)
      continue;
    s.proposals.push_back (b);
    ++k;
  }
  return s;
}

/** Scores and offsets of the ORN assembled by hand: a CPU Net of \a spec for all proposals at once with the
 * weights of \a weights_of, each proposal's grid from its own computeTSDF call over TSDFGrid::fromBox, the image and
 * the brute-force tight boxes for the 2D branch. */
struct ORNReference
{
  std::vector<float> scores, offsets;
};

inline ORNReference
referenceORN (const nlohmann::json& spec, const ORNModelConfig& cfg, const Net& weights_of, const ORNScene& s)
{
  const int n = static_cast<int> (s.proposals.size ());
  Net net (ornSpecWithInputs (spec, cfg, n), makeCPUBackend (2), Phase::Test, 77);
  loadWeights (net, collectWeights (weights_of), "the ORN under test");
  TSDFFrame tf;
  tf.points = s.image.points.data ();
  tf.rgb = s.rgb.data ();
  tf.camera = s.image.camera;
  tf.world_to_camera = s.image.camera.cameraToUpright ().transpose ();
  TSDFOptions o;
  o.encoding = cfg.encoding;
  o.truncation = cfg.truncation;
  std::vector<float> data;
  for (const OrientedBox3D& p : s.proposals) {
    TSDFVolume v;
    computeTSDF (tf, TSDFGridVector{TSDFGrid::fromBox (p, cfg.padding, cfg.dims)}, cfg.dims, o, v);
    data.insert (data.end (), v.data.begin (), v.data.end ());
  }
  net.blob (kORNInputBlob).data.copyFrom (Tensor::fromVector (cfg.inputShape (n), data));
  if (cfg.hasImage ()) {
    const CameraModel& cam = s.image.camera;
    net.blob (kORNImageBlob)
        .data.copyFrom (Tensor::fromVector (cfg.imageShape (), ornImageInput (s.rgb.data (), cam.width, cam.height,
                                                                              cfg.image_width, cfg.image_height)));
    const std::vector<Eigen::Vector4f> boxes = bruteForceImageBoxes (s.image.points, cam, s.proposals);
    const float sx = static_cast<float> (cfg.image_width) / cam.width,
                sy = static_cast<float> (cfg.image_height) / cam.height;
    std::vector<float> rois;
    for (const Eigen::Vector4f& b : boxes) {
      if (b[0] < 0)
        throw InvalidInput ("[referenceORN] a proposal without points (the reference covers boxes with points only)");
      rois.insert (rois.end (), {0.f, b[0] * sx, b[1] * sy, std::max (b[0] * sx, b[2] * sx - 1.f),
                                 std::max (b[1] * sy, b[3] * sy - 1.f)});
    }
    net.blob (kORNRoisBlob).data.copyFrom (Tensor::fromVector ({n, 5}, rois));
  }
  net.forward ();
  return {net.blob (kORNScoreBlob).data.toVector (), net.blob (kORNBBoxBlob).data.toVector ()};
}

} // namespace test
} // namespace dss
} // namespace pcl
