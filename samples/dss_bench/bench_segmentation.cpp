/*
 * pcl_dss: benchmarks of pcl_dss_segmentation (3D Selective Search per frame, and its grouping stage alone).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/segmentation/selective_search_3d.h>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

namespace {

/** The upright cloud of a real SUN RGB-D frame of ../shared/data (null when the data is absent). */
pcl::PointCloud<pcl::PointXYZRGB>::Ptr
realFrame (const std::string& name)
{
  const std::filesystem::path f = std::filesystem::path (DSS_SOURCE_DIR) / ".." / "shared" / "data" / "sunrgbd" / name;
  if (!std::filesystem::exists (f))
    return nullptr;
  pcl::dss::FrameSourceOptions o;
  o.cloud_frame = pcl::dss::PointFrame::UPRIGHT;
  return pcl::dss::loadInputFrame (f.string (), o).cloud;
}

/** Whole 3D Selective Search on a real frame (room yaw and floor estimated, as dss_3dss does). */
void
BM_SelectiveSearch3D_Frame (benchmark::State& state, const std::string& name)
{
  const auto cloud = realFrame (name);
  if (!cloud) {
    state.SkipWithError (("no frame " + name + " in ../shared/data/sunrgbd").c_str ());
    return;
  }
  pcl::dss::SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (cloud);
  std::vector<pcl::dss::OrientedBox3D> props;
  double seg = 0.0, group = 0.0;
  for (auto _ : state) {
    ss.compute (props);
    benchmark::DoNotOptimize (props.data ());
    seg += ss.getResult ().seconds_segmentation;
    group += ss.getResult ().seconds_grouping;
  }
  state.counters["proposals"] = static_cast<double> (props.size ());
  state.counters["segments"] = ss.getResult ().segments.num_labels;
  state.counters["segmentation_s"] = seg / static_cast<double> (state.iterations ());
  state.counters["grouping_s"] = group / static_cast<double> (state.iterations ());
  state.counters["pixels"] = static_cast<double> (cloud->size ());
}
BENCHMARK_CAPTURE (BM_SelectiveSearch3D_Frame, b3do_561x427, std::string ("b3do_img_0063"))
    ->Unit (benchmark::kMillisecond)
    ->UseRealTime ();
BENCHMARK_CAPTURE (BM_SelectiveSearch3D_Frame, kv2_730x530, std::string ("kv2_0000144"))
    ->Unit (benchmark::kMillisecond)
    ->UseRealTime ();

/** The grouping stage alone (adjacency, five hierarchies, ranking, boxes, duplicate removal) on a frame's segments. */
void
BM_HierarchicalGrouping (benchmark::State& state)
{
  const auto cloud = realFrame ("kv2_0000144");
  if (!cloud) {
    state.SkipWithError ("no frame kv2_0000144 in ../shared/data/sunrgbd");
    return;
  }
  pcl::dss::SelectiveSearch3D<pcl::PointXYZRGB> ss;
  ss.setInputCloud (cloud);
  ss.setRoomYaw (0.f);
  ss.setFloorHeight (-1.2f);
  std::vector<pcl::dss::OrientedBox3D> props;
  ss.compute (props);
  const pcl::dss::LabelImage seg = ss.getResult ().segments;
  std::vector<float> xyz (3 * cloud->size ());
  std::vector<std::uint8_t> rgb (3 * cloud->size ());
  for (std::size_t i = 0; i < cloud->size (); ++i) {
    const auto& p = (*cloud)[i];
    xyz[3 * i] = p.x, xyz[3 * i + 1] = p.y, xyz[3 * i + 2] = p.z;
    rgb[3 * i] = p.r, rgb[3 * i + 1] = p.g, rgb[3 * i + 2] = p.b;
  }
  for (auto _ : state) {
    const auto initial = pcl::dss::computeInitialRegions (seg, xyz.data (), rgb.data (), 25);
    const auto adjacency = pcl::dss::regionAdjacency (seg, 2);
    const auto scene = pcl::dss::groupingScene (initial);
    std::vector<std::vector<pcl::dss::GroupingRegion>> h;
    for (const auto& w : pcl::dss::defaultWeightings ())
      h.push_back (pcl::dss::groupRegions (initial, adjacency, w, scene));
    const auto order = pcl::dss::rankRegions (h, 1);
    std::vector<pcl::dss::OrientedBox3D> boxes;
    for (const auto& [hi, ri] : order) {
      const auto b
          = pcl::dss::regionBoxes (h[static_cast<std::size_t> (hi)][static_cast<std::size_t> (ri)], 0.f, -1.2f);
      boxes.push_back (b.first);
      boxes.push_back (b.second);
    }
    benchmark::DoNotOptimize (pcl::dss::removeDuplicateBoxes (boxes, 0.f, 0.9f, 2000));
  }
  state.counters["segments"] = seg.num_labels;
}
BENCHMARK (BM_HierarchicalGrouping)->Unit (benchmark::kMillisecond)->UseRealTime ();

} // namespace
