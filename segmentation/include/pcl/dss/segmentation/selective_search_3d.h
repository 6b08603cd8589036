/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/dss/common/box.h>
#include <pcl/dss/filters/room_orientation.h>
#include <pcl/dss/segmentation/selective_search_core.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <vector>

namespace pcl {
namespace dss {

/** \brief The planar segmentation 3D Selective Search starts from, by PCL's organised algorithms: integral-image
 * normals of the frame's points with small holes filled (\ref fillSmallHoles), pcl::OrganizedMultiPlaneSegmentation,
 * \ref growPlanes, then organised Euclidean clustering (pcl::OrganizedConnectedComponentSegmentation) of the rest.
 * \a frame must be valid (\ref validateSelectiveSearchInput). */
PlanarSegmentation
planarSegmentation (const SelectiveSearchFrame& frame, const SelectiveSearchParams& params);

/** \brief 3D Selective Search on an organised XYZRGB cloud in the upright frame: the planar segmentation with PCL's
 * organised algorithms (integral-image normals, pcl::OrganizedMultiPlaneSegmentation, organised Euclidean
 * clustering), then the PCL-free core (\ref selectiveSearch3D on a \ref SelectiveSearchFrame).
 * \throws InvalidInput (not organised, too few valid points, bad parameters). */
std::vector<OrientedBox3D>
selectiveSearch3D (const pcl::PointCloud<pcl::PointXYZRGB>& upright, float room_yaw, float floor_height,
                   const SelectiveSearchParams& params, SelectiveSearchResult* result = nullptr);

/** \brief 3D Selective Search (the Deep Sliding Shapes paper's proposal baseline).
 *
 * Input: an organised cloud in the upright frame (x right, y forward, z up; e.g. DepthImageToPointCloud with
 * PointFrame::UPRIGHT). Initial segmentations: planes by pcl::OrganizedMultiPlaneSegmentation on
 * integral-image normals; the non-planar rest by organised Euclidean clustering; then, per \ref
 * SegmentationStrategy (colour space, k, shares of the image above which a plane or a cluster is split), planes and
 * clusters are split by a graph-based colour + depth segmentation (Felzenszwalb's, standing in for the paper's RGB-D
 * UCM). Hierarchical grouping of adjacent segments of each strategy's segmentation under each of the five weightings of
 * the four similarities (colour in the strategy's colour space, size in pixels, size in 3D, fill) gives regions; each
 * region gives a tight box and a box extended to the floor, oriented with the room. All hierarchies' boxes are
 * ranked together as in Selective Search, near duplicates (3D IoU > 0.9) removed, at most 2000 kept. A
 * hierarchy that would repeat an earlier one exactly (same segmentation, same weighting, and the same colour
 * space or no colour weight) is not computed again. Room yaw and floor height come from \ref
 * setRoomYaw / \ref setFloorHeight or \ref setRoomLayout; otherwise compute() estimates them with \ref
 * RoomOrientation.
 *
 * Indices (setIndices) are honoured: only the indexed points are used, the others count as missing depth (the
 * image grid stays, since the segmentation works on it); an index outside the cloud is an InvalidInput.
 *
 * \code
 * pcl::dss::SelectiveSearch3D<pcl::PointXYZRGB> ss;
 * ss.setInputCloud (upright_cloud);
 * std::vector<pcl::dss::OrientedBox3D> proposals;
 * ss.compute (proposals);   // best first, score descending
 * \endcode
 */
template <typename PointT> class SelectiveSearch3D : public pcl::PCLBase<PointT>
{
protected:
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;
  using pcl::PCLBase<PointT>::fake_indices_;

public:
  using PointCloud = pcl::PointCloud<PointT>;
  using Ptr = pcl::shared_ptr<SelectiveSearch3D<PointT>>;
  using ConstPtr = pcl::shared_ptr<const SelectiveSearch3D<PointT>>;

  SelectiveSearch3D () = default;

  /** \brief Parameters. */
  void
  setParams (const SelectiveSearchParams& params)
  {
    params_ = params;
  }
  /** \brief Parameters. */
  const SelectiveSearchParams&
  getParams () const
  {
    return params_;
  }

  /** \brief Yaw of the room's axes about z (radians); boxes are oriented by it. */
  void
  setRoomYaw (float yaw)
  {
    room_yaw_ = yaw;
    has_yaw_ = true;
  }
  /** \brief Height of the floor (z, m) that floor-extended boxes reach down to. */
  void
  setFloorHeight (float z)
  {
    floor_height_ = z;
    has_floor_ = true;
  }
  /** \brief Room yaw and floor height from a \ref RoomOrientation result. */
  void
  setRoomLayout (const RoomLayout& layout)
  {
    setRoomYaw (layout.yaw);
    setFloorHeight (layout.floor_height);
  }
  /** \brief Forget a given yaw / floor height: compute() estimates them again. */
  void
  resetRoomLayout ()
  {
    has_yaw_ = has_floor_ = false;
  }

  /** \brief Maximum number of proposals (default 2000; < 0: all). */
  void
  setMaxProposals (int n)
  {
    params_.max_proposals = n;
  }

  /** \brief Run 3D Selective Search (initCompute, the search on the indexed points, deinitCompute). \a proposals:
   * boxes in the upright frame, best first, label 0, score in (0, 1] descending. \throws InvalidInput for no,
   * empty, unorganised or all-NaN input (fewer than min_valid_points finite indexed points), or indices outside the
   * cloud. */
  void
  compute (std::vector<OrientedBox3D>& proposals);

  /** \brief Details of the last compute(). */
  const SelectiveSearchResult&
  getResult () const
  {
    return result_;
  }

protected:
  SelectiveSearchParams params_;
  float room_yaw_ = 0.f;
  float floor_height_ = 0.f;
  bool has_yaw_ = false;
  bool has_floor_ = false;
  SelectiveSearchResult result_;
};

} // namespace dss
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl/dss/segmentation/impl/selective_search_3d.hpp>
#endif
