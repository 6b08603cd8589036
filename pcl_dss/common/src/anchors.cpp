/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/anchors.h>
#include <pcl/dss/common/error.h>

#include <cmath>
#include <limits>
#include <string>

namespace pcl {
namespace dss {

std::vector<AnchorType>
paperAnchorTypes ()
{
  // DESIGN.md: full sizes w x d x h (m); a non-square footprint comes twice, the 90-degree twin with w and d swapped
  std::vector<AnchorType> t;
  auto add = [&t] (float w, float d, float h, int level, bool twin) {
    t.push_back ({Eigen::Vector3f (w, d, h), level});
    if (twin)
      t.push_back ({Eigen::Vector3f (d, w, h), level});
  };
  add (0.5f, 0.5f, 0.2f, 1, false);
  add (0.3f, 0.3f, 0.5f, 1, false);
  add (0.6f, 0.2f, 0.4f, 1, true);
  add (0.55f, 0.55f, 0.65f, 2, false);
  add (1.25f, 1.25f, 0.75f, 2, false);
  add (2.0f, 2.0f, 0.95f, 2, false);
  add (0.6f, 0.6f, 1.0f, 2, false);
  add (0.95f, 0.95f, 0.9f, 2, false);
  add (1.6f, 0.8f, 0.75f, 2, true);
  add (1.2f, 0.5f, 0.8f, 2, true);
  add (2.0f, 1.5f, 1.0f, 2, true);
  add (0.7f, 0.3f, 1.1f, 2, true);
  add (0.5f, 0.25f, 0.7f, 2, true);
  return t;
}

Eigen::Matrix3f
yawRotation (float yaw)
{
  return Eigen::AngleAxisf (yaw, Eigen::Vector3f::UnitZ ()).toRotationMatrix ();
}

AnchorSet::AnchorSet ()
: AnchorSet (paperAnchorTypes (), Eigen::Vector3f (-2.6f, 0.4f, -1.5f), 0.1f, Eigen::Vector3i (53, 53, 26))
{}

AnchorSet::AnchorSet (std::vector<AnchorType> types, const Eigen::Vector3f& first_center, float stride,
                      const Eigen::Vector3i& positions)
: types_ (std::move (types)), first_center_ (first_center), stride_ (stride), positions_ (positions)
{
  static const char* where = "pcl::dss::AnchorSet::AnchorSet";
  if (types_.empty ())
    DSS_THROW (InvalidInput, where, "no anchor types");
  for (std::size_t i = 0; i < types_.size (); ++i) {
    const AnchorType& a = types_[i];
    if (!a.size.allFinite () || !(a.size.array () > 0.f).all ())
      DSS_THROW (InvalidInput, where, "anchor type " + std::to_string (i) + ": sizes must be finite and > 0");
    if (a.level != 1 && a.level != 2)
      DSS_THROW (InvalidInput, where, "anchor type " + std::to_string (i) + ": level must be 1 or 2");
  }
  if (!first_center_.allFinite ())
    DSS_THROW (InvalidInput, where, "first centre is not finite");
  if (!std::isfinite (stride_) || !(stride_ > 0.f))
    DSS_THROW (InvalidInput, where, "stride must be finite and > 0");
  if (!(positions_.array () > 0).all ())
    DSS_THROW (InvalidInput, where, "grid positions must be > 0 along each axis");
  const double cells = static_cast<double> (positions_.x ()) * positions_.y () * positions_.z ();
  if (cells > std::numeric_limits<int>::max ())
    DSS_THROW (InvalidInput, where, "grid has too many positions");
}

std::vector<int>
AnchorSet::typesOfLevel (int level) const
{
  std::vector<int> out;
  for (int i = 0; i < numTypes (); ++i)
    if (types_[i].level == level)
      out.push_back (i);
  return out;
}

OrientedBox3D
AnchorSet::box (int type, int ix, int iy, int iz, float room_yaw) const
{
  if (type < 0 || type >= numTypes ())
    DSS_THROW (InvalidInput, "pcl::dss::AnchorSet::box",
               "anchor type " + std::to_string (type) + " out of range [0, " + std::to_string (numTypes ()) + ")");
  if (ix < 0 || iy < 0 || iz < 0 || ix >= positions_.x () || iy >= positions_.y () || iz >= positions_.z ())
    DSS_THROW (InvalidInput, "pcl::dss::AnchorSet::box",
               "grid position (" + std::to_string (ix) + ", " + std::to_string (iy) + ", " + std::to_string (iz) +
                   ") out of range");
  if (!std::isfinite (room_yaw))
    DSS_THROW (InvalidInput, "pcl::dss::AnchorSet::box", "room yaw is not finite");
  const Eigen::Vector3f c = yawRotation (room_yaw) * center (ix, iy, iz);
  return OrientedBox3D::fromYaw (c, room_yaw, 0.5f * types_[type].size);
}

OrientedBox3D
AnchorSet::box (std::size_t index, float room_yaw) const
{
  if (index >= numAnchors ())
    DSS_THROW (InvalidInput, "pcl::dss::AnchorSet::box",
               "anchor index " + std::to_string (index) + " out of range [0, " + std::to_string (numAnchors ()) + ")");
  const std::size_t nz = positions_.z (), ny = positions_.y (), nx = positions_.x ();
  const int iz = static_cast<int> (index % nz);
  index /= nz;
  const int iy = static_cast<int> (index % ny);
  index /= ny;
  const int ix = static_cast<int> (index % nx);
  const int type = static_cast<int> (index / nx);
  return box (type, ix, iy, iz, room_yaw);
}

namespace {
/** Half sizes of \a gt along the anchor's horizontal axes: swapped when gt's first axis is closer to the anchor's
 * second one (a box turned by 90 degrees is the same box with w and d exchanged). */
Eigen::Vector3f
halfSizeInAnchorAxes (const OrientedBox3D& anchor, const OrientedBox3D& gt)
{
  const float d0 = std::abs (gt.basis.row (0).dot (anchor.basis.row (0)));
  const float d1 = std::abs (gt.basis.row (0).dot (anchor.basis.row (1)));
  Eigen::Vector3f h = gt.half_size;
  if (d1 > d0)
    std::swap (h.x (), h.y ());
  return h;
}
} // namespace

Eigen::Matrix<float, 6, 1>
AnchorSet::encode (const OrientedBox3D& anchor, const OrientedBox3D& gt)
{
  static const char* where = "pcl::dss::AnchorSet::encode";
  if (!anchor.centroid.allFinite () || !anchor.basis.allFinite () || !anchor.half_size.allFinite () ||
      !(anchor.half_size.array () > 0.f).all ())
    DSS_THROW (InvalidInput, where, "anchor must be finite with half sizes > 0");
  if (!gt.centroid.allFinite () || !gt.basis.allFinite () || !gt.half_size.allFinite () ||
      !(gt.half_size.array () > 0.f).all ())
    DSS_THROW (InvalidInput, where, "ground-truth box must be finite with half sizes > 0");
  Eigen::Matrix<float, 6, 1> o;
  const Eigen::Vector3f d = anchor.toLocal (gt.centroid);
  o.head<3> () = d.cwiseQuotient (anchor.half_size);
  o.tail<3> () = halfSizeInAnchorAxes (anchor, gt).cwiseQuotient (anchor.half_size).array ().log ().matrix ();
  return o;
}

OrientedBox3D
AnchorSet::decode (const OrientedBox3D& anchor, const Eigen::Matrix<float, 6, 1>& offsets)
{
  static const char* where = "pcl::dss::AnchorSet::decode";
  if (!offsets.allFinite ())
    DSS_THROW (InvalidInput, where, "offsets are not finite");
  if (!anchor.centroid.allFinite () || !anchor.basis.allFinite () || !anchor.half_size.allFinite ())
    DSS_THROW (InvalidInput, where, "anchor is not finite");
  OrientedBox3D b = anchor;
  b.centroid = anchor.centroid + anchor.basis.transpose () * offsets.head<3> ().cwiseProduct (anchor.half_size);
  b.half_size = anchor.half_size.cwiseProduct (offsets.tail<3> ().array ().exp ().matrix ());
  if (!b.half_size.allFinite ())
    DSS_THROW (InvalidInput, where, "size offsets overflow");
  return b;
}

} // namespace dss
} // namespace pcl
