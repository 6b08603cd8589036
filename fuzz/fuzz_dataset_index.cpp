// fuzz-module: io synthetic common
/*
 * pcl_dss: libFuzzer target for a dataset's bookkeeping: train.txt as the tools' loader lists it (FrameSource on a
 * dataset folder), the split file reader, dataset.json as a resume checks it (checkDatasetDescription), and a frame's
 * synth_info.json as the statistics read it (readSceneRecord). The input is split at NUL bytes: train.txt, then
 * dataset.json, then synth_info.json; each is written into a scratch folder.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>
#include <pcl/dss/common/error.h>
#include <pcl/dss/io/frame_source.h>
#include <pcl/dss/synthetic/dataset.h>

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path () / ("fuzz_dataset_index_" + std::to_string (::getpid ()));
    fs::create_directories (r / "frame_a" / "depth");
    pcl::dss::atomicWriteString ((r / "frame_a" / "intrinsics.txt").string (), "500 0 320\n0 500 240\n0 0 1\n");
    std::atexit ([] {
      std::error_code ec;
      fs::remove_all (fs::temp_directory_path () / ("fuzz_dataset_index_" + std::to_string (::getpid ())), ec);
    });
    return r;
  }();
  const std::string in (reinterpret_cast<const char*> (data), size);
  const std::size_t nul = in.find ('\0'), nul2 = nul == std::string::npos ? nul : in.find ('\0', nul + 1);
  const std::string train = in.substr (0, nul);
  const std::string dj = nul == std::string::npos ? std::string () : in.substr (nul + 1, nul2 - nul - 1);
  const std::string info = nul2 == std::string::npos ? std::string () : in.substr (nul2 + 1);
  pcl::dss::atomicWriteString ((root / "train.txt").string (), train);
  std::error_code ec;
  fs::remove (root / "dataset.json", ec);
  if (nul != std::string::npos)
    pcl::dss::atomicWriteString ((root / "dataset.json").string (), dj);
  try {
    pcl::dss::FrameSourceOptions o;
    o.make_cloud = false;
    const pcl::dss::FrameSource src (root.string (), o);
    if (src.getKind () != pcl::dss::InputKind::DATASET || src.size () != 1)
      std::abort (); // the only frame folder there is frame_a
    if (fs::path (src.getItemPath (0)).lexically_normal () != (root / "frame_a").lexically_normal ()
        && fs::path (src.getItemPath (0)).lexically_normal () != (root / "frame_a/").lexically_normal ())
      std::abort (); // an index names frames inside its dataset only
  } catch (const pcl::dss::IOError&) {
  } catch (const pcl::dss::InvalidInput&) {
  }
  try {
    (void)pcl::dss::dataset::readSplitFile ((root / "train.txt").string ());
  } catch (const pcl::dss::IOError&) {
  }
  try {
    pcl::dss::dataset::checkDatasetDescription (root.string (), pcl::dss::dataset::DatasetDescription ());
  } catch (const pcl::dss::IOError&) {
  } catch (const pcl::dss::InvalidInput&) {
  }
  fs::remove (root / "frame_a" / pcl::dss::dataset::kInfoFile, ec);
  if (nul2 != std::string::npos) {
    pcl::dss::atomicWriteString ((root / "frame_a" / pcl::dss::dataset::kInfoFile).string (), info);
    pcl::dss::dataset::DatasetCodec codec; // a frame with two boxes, without images
    codec.read_frame = [] (const std::string&) {
      pcl::dss::RGBDFrame f;
      f.name = "frame_a";
      f.depth.assign (12, 1.f);
      for (int l : {5, 17})
        f.boxes.push_back (pcl::dss::OrientedBox3D::fromYaw (Eigen::Vector3f (0.f, 2.f, 0.f), 0.3f,
                                                             Eigen::Vector3f (0.5f, 0.5f, 0.5f), l));
      return f;
    };
    try {
      const pcl::dss::dataset::SceneRecord r = pcl::dss::dataset::readSceneRecord ((root / "frame_a").string (), codec);
      if (!r.synthetic || r.objects.size () != 2 || r.objects[0].label != 5 || r.objects[1].label != 17)
        std::abort (); // the record keeps the annotation's boxes
    } catch (const pcl::dss::IOError&) {
    }
  }
  return 0;
}
