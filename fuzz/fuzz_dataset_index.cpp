// fuzz-module: io synthetic common
/*
 * pcl_dss: libFuzzer target for a dataset's index: train.txt as the tools' loader lists it (FrameSource on a dataset
 * folder), the split file reader, and dataset.json as a resume checks it (checkDatasetDescription). The input is
 * split at the first NUL byte: train.txt before it, dataset.json after it; both are written into a scratch folder.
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
    return r;
  }();
  const std::string in (reinterpret_cast<const char*> (data), size);
  const std::size_t nul = in.find ('\0');
  const std::string train = in.substr (0, nul), dj = nul == std::string::npos ? std::string () : in.substr (nul + 1);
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
  return 0;
}
