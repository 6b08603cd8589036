/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/error.h>
#include <pcl/dss/common/nms.h>
#include <pcl/dss/common/rpn_proposals.h>

#include "omp_threads.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <string>

namespace pcl {
namespace dss {

namespace {

/** The kept proposals of one anchor type. */
struct TypeProposals
{
  OrientedBox3DVector boxes;
  std::vector<std::int64_t> anchor;
};

} // namespace

RpnProposals
decodeRpnProposals (const AnchorSet& anchors, const RpnHeadOutputs& heads, const std::vector<std::uint8_t>& non_empty,
                    float room_yaw, const RpnProposalOptions& options)
{
  static const char* where = "pcl::dss::decodeRpnProposals";
  if (!non_empty.empty () && non_empty.size () != anchors.numAnchors ())
    DSS_THROW (InvalidInput, where,
               "non-empty mask has " + std::to_string (non_empty.size ()) + " flags for "
                   + std::to_string (anchors.numAnchors ()) + " anchors");
  if (!std::isfinite (room_yaw))
    DSS_THROW (InvalidInput, where, "room yaw is not finite");
  if (!(options.nms_iou >= 0.f && options.nms_iou <= 1.f))
    DSS_THROW (InvalidInput, where, "nms_iou must be in [0, 1] (got " + std::to_string (options.nms_iou) + ")");
  if (!(options.max_log_size > 0.f) || !std::isfinite (options.max_log_size))
    DSS_THROW (InvalidInput, where, "max_log_size must be finite and > 0");
  const int nt = anchors.numTypes ();
  std::vector<int> slot (nt), count_of_level (2, 0);
  for (int lv = 1; lv <= 2; ++lv) {
    const std::vector<int> types = anchors.typesOfLevel (lv);
    count_of_level[lv - 1] = static_cast<int> (types.size ());
    for (std::size_t a = 0; a < types.size (); ++a)
      slot[types[a]] = static_cast<int> (a);
    if (!types.empty () && (heads.score[lv - 1] == nullptr || heads.bbox[lv - 1] == nullptr))
      DSS_THROW (InvalidInput, where, "missing score or bbox output of level " + std::to_string (lv));
  }
  const Eigen::Vector3i& n = anchors.positions ();
  const std::size_t P = static_cast<std::size_t> (n.prod ());
  std::vector<TypeProposals> per_type (nt);
  std::vector<std::exception_ptr> errors (nt);

#pragma omp parallel for schedule(dynamic, 1) num_threads(detail::ompThreads(options.threads))
  for (int t = 0; t < nt; ++t) {
    try {
      const int lv = anchors.types ()[t].level - 1, a = slot[t], A = count_of_level[lv];
      const float* score = heads.score[lv] + static_cast<std::size_t> (A + a) * P;
      const float* bbox = heads.bbox[lv] + static_cast<std::size_t> (6 * a) * P;
      OrientedBox3D room_anchor; // axis-aligned in the room frame
      room_anchor.half_size = 0.5f * anchors.types ()[t].size;
      OrientedBox3DVector room_boxes;
      std::vector<std::size_t> pos;
      std::vector<Eigen::Matrix<float, 6, 1>> offs;
      for (int ix = 0; ix < n.x (); ++ix)
        for (int iy = 0; iy < n.y (); ++iy)
          for (int iz = 0; iz < n.z (); ++iz) {
            const std::size_t p = (static_cast<std::size_t> (ix) * n.y () + iy) * n.z () + iz;
            if (!non_empty.empty () && !non_empty[t * P + p])
              continue;
            Eigen::Matrix<float, 6, 1> d;
            for (int k = 0; k < 6; ++k)
              d[k] = bbox[k * P + p];
            if (!std::isfinite (score[p]) || !d.allFinite ())
              DSS_THROW (InvalidInput, where,
                         "non-finite score or offset at level " + std::to_string (lv + 1) + ", anchor type "
                             + std::to_string (t) + ", position (" + std::to_string (ix) + ", " + std::to_string (iy)
                             + ", " + std::to_string (iz) + ")");
            d.tail<3> () = d.tail<3> ().cwiseMax (-options.max_log_size).cwiseMin (options.max_log_size);
            room_anchor.centroid = anchors.center (ix, iy, iz);
            room_boxes.push_back (AnchorSet::decode (room_anchor, d));
            room_boxes.back ().score = score[p];
            pos.push_back (p);
            offs.push_back (d);
          }
      TypeProposals& out = per_type[t];
      for (int k : nms3d (room_boxes, options.nms_iou, options.top_per_type)) {
        const std::size_t p = pos[k];
        const int iz = static_cast<int> (p % n.z ()), iy = static_cast<int> ((p / n.z ()) % n.y ()),
                  ix = static_cast<int> (p / (static_cast<std::size_t> (n.z ()) * n.y ()));
        out.boxes.push_back (AnchorSet::decode (anchors.box (t, ix, iy, iz, room_yaw), offs[k]));
        out.boxes.back ().score = room_boxes[k].score;
        out.anchor.push_back (static_cast<std::int64_t> (t * P + p));
      }
    } catch (...) {
      errors[t] = std::current_exception ();
    }
  }
  for (const auto& e : errors)
    if (e)
      std::rethrow_exception (e);

  std::vector<std::pair<int, int>> all; // (type, rank within the type)
  for (int t = 0; t < nt; ++t)
    for (std::size_t k = 0; k < per_type[t].boxes.size (); ++k)
      all.emplace_back (t, static_cast<int> (k));
  std::stable_sort (all.begin (), all.end (), [&] (const std::pair<int, int>& u, const std::pair<int, int>& v) {
    const float su = per_type[u.first].boxes[u.second].score, sv = per_type[v.first].boxes[v.second].score;
    if (su != sv)
      return su > sv;
    return per_type[u.first].anchor[u.second] < per_type[v.first].anchor[v.second];
  });
  if (options.top_total >= 0 && all.size () > static_cast<std::size_t> (options.top_total))
    all.resize (options.top_total);
  RpnProposals r;
  r.boxes.reserve (all.size ());
  r.anchor.reserve (all.size ());
  for (const auto& [t, k] : all) {
    r.boxes.push_back (per_type[t].boxes[k]);
    r.anchor.push_back (per_type[t].anchor[k]);
  }
  return r;
}

} // namespace dss
} // namespace pcl
