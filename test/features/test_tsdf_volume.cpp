/*
 * pcl_dss: tests of pcl/dss/features/tsdf_volume.h (layout, half conversion, .tsdf and .npy files,
 * near-surface voxels).
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <dss_test_utils.h>

#include <pcl/dss/common/error.h>
#include <pcl/dss/features/tsdf_volume.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

using namespace pcl::dss;

namespace {

TSDFVolume
randomVolume (std::mt19937& rng, bool half, TSDFEncoding enc = TSDFEncoding::DIRECTIONAL)
{
  std::uniform_real_distribution<float> U (-2.f, 2.f);
  TSDFVolume v;
  v.encoding = enc;
  v.channels = numChannels (enc);
  v.dims = Eigen::Vector3i (3, 4, 5);
  v.half = half;
  v.grids.resize (2);
  v.grids[1].origin = Eigen::Vector3f (1.f, 2.f, 3.f);
  v.grids[1].voxel_size = Eigen::Vector3f (0.01f, 0.02f, 0.03f);
  v.resize (2);
  for (std::size_t i = 0; i < v.size (); ++i) {
    if (half)
      v.half_data[i] = floatToHalf (U (rng));
    else
      v.data[i] = U (rng);
  }
  return v;
}

std::vector<std::uint8_t>
readAll (const std::filesystem::path& p)
{
  std::ifstream f (p, std::ios::binary);
  return std::vector<std::uint8_t> ((std::istreambuf_iterator<char> (f)), std::istreambuf_iterator<char> ());
}

} // namespace

TEST (TSDFVolume, LayoutIsChannelsThenXYZWithZFastest)
{
  TSDFVolume v;
  v.channels = 3;
  v.dims = Eigen::Vector3i (4, 5, 6);
  v.grids.resize (2);
  v.resize (2);
  EXPECT_EQ (v.size (), 2u * 3 * 4 * 5 * 6);
  VoxelGrid g;
  g.dims = v.dims;
  EXPECT_EQ (v.index (0, 0, 1, 2, 3), g.index (1, 2, 3));
  EXPECT_EQ (v.index (0, 1, 0, 0, 0), 120u);
  EXPECT_EQ (v.index (1, 0, 0, 0, 0), 360u);
  EXPECT_EQ (v.index (1, 2, 3, 4, 5), v.size () - 1);
}

TEST (TSDFVolume, EncodingNamesRoundTrip)
{
  for (int e = 0; e < 4; ++e) {
    const auto enc = static_cast<TSDFEncoding> (e);
    EXPECT_EQ (parseEncoding (encodingName (enc)), enc);
  }
  EXPECT_EQ (numChannels (TSDFEncoding::DIRECTIONAL), 3);
  EXPECT_EQ (numChannels (TSDFEncoding::SINGLE), 1);
  EXPECT_EQ (numChannels (TSDFEncoding::DIRECTIONAL_RGB), 6);
  EXPECT_THROW (parseEncoding ("tsdf"), InvalidInput);
}

TEST (TSDFVolume, MetresPerUnit)
{
  std::mt19937 rng (1);
  TSDFVolume v = randomVolume (rng, false, TSDFEncoding::DIRECTIONAL_RGB);
  EXPECT_FLOAT_EQ (v.metresPerUnit (1, 0), 0.01f);
  EXPECT_FLOAT_EQ (v.metresPerUnit (1, 2), 0.03f);
  EXPECT_FLOAT_EQ (v.metresPerUnit (1, 4), 1.f);
  v.encoding = TSDFEncoding::SINGLE;
  EXPECT_FLOAT_EQ (v.metresPerUnit (1, 0), 0.03f);
}

TEST (TSDFVolume, HalfConversionExactOnAllHalves)
{
  for (std::uint32_t h = 0; h < 65536; ++h) {
    const float f = halfToFloat (static_cast<std::uint16_t> (h));
    if (std::isnan (f))
      EXPECT_TRUE (std::isnan (halfToFloat (floatToHalf (f))));
    else
      ASSERT_EQ (floatToHalf (f), h) << h;
  }
  EXPECT_EQ (halfToFloat (0x3c00), 1.f);
  EXPECT_EQ (halfToFloat (0xc000), -2.f);
  EXPECT_EQ (halfToFloat (0x0001), std::ldexp (1.f, -24));
  EXPECT_EQ (floatToHalf (1e6f), 0x7c00);
  EXPECT_EQ (floatToHalf (-1e6f), 0xfc00);
}

TEST (TSDFVolume, HalfConversionRoundsToNearestEven)
{
  // reference: the nearest of all finite halves in float64 (ties to the even bit pattern)
  std::vector<std::pair<double, std::uint16_t>> halves;
  for (std::uint32_t h = 0; h < 0x7c00; ++h)
    halves.emplace_back (halfToFloat (static_cast<std::uint16_t> (h)), static_cast<std::uint16_t> (h));
  std::mt19937 rng (pcl::dss::test::testSeed ());
  std::uniform_real_distribution<float> U (0.f, 1.f);
  for (int t = 0; t < 20000; ++t) {
    const float f = std::ldexp (U (rng), static_cast<int> (U (rng) * 40.f) - 26) * (t % 2 ? -1.f : 1.f);
    const double a = std::abs (static_cast<double> (f));
    auto it = std::lower_bound (halves.begin (), halves.end (), std::make_pair (a, std::uint16_t (0)));
    std::uint16_t ref;
    if (it == halves.end ())
      ref = a >= 65520.0 ? 0x7c00 : 0x7bff;
    else if (it == halves.begin ())
      ref = it->second;
    else {
      const auto lo = *(it - 1), hi = *it;
      const double dl = a - lo.first, dh = hi.first - a;
      ref = dl < dh ? lo.second : dh < dl ? hi.second : ((lo.second & 1) ? hi.second : lo.second);
    }
    if (f < 0.f)
      ref |= 0x8000;
    ASSERT_EQ (floatToHalf (f), ref) << f;
  }
}

TEST (TSDFVolume, SaveLoadRoundTrip)
{
  std::mt19937 rng (pcl::dss::test::testSeed ());
  const auto dir = pcl::dss::test::tempDir ("tsdf_vol");
  for (bool half : {false, true}) {
    const TSDFVolume v = randomVolume (rng, half, half ? TSDFEncoding::SINGLE : TSDFEncoding::DIRECTIONAL_RGB);
    const std::string p = (dir / (half ? "h.tsdf" : "f.tsdf")).string ();
    saveTSDFVolume (p, v);
    const TSDFVolume w = loadTSDFVolume (p);
    EXPECT_EQ (w.encoding, v.encoding);
    EXPECT_EQ (w.channels, v.channels);
    EXPECT_EQ (w.dims, v.dims);
    EXPECT_EQ (w.half, v.half);
    EXPECT_EQ (w.truncation, v.truncation);
    ASSERT_EQ (w.grids.size (), 2u);
    EXPECT_EQ (w.grids[1].origin, v.grids[1].origin);
    EXPECT_EQ (w.grids[1].voxel_size, v.grids[1].voxel_size);
    EXPECT_EQ (w.data, v.data);
    EXPECT_EQ (w.half_data, v.half_data);
    // no temporary left behind
    std::size_t files = 0;
    for (auto& e : std::filesystem::directory_iterator (dir))
      files += e.is_regular_file ();
    EXPECT_EQ (files, half ? 2u : 1u);
  }
  std::filesystem::remove_all (dir);
}

TEST (TSDFVolume, MalformedFilesAreRejected)
{
  std::mt19937 rng (3);
  const auto dir = pcl::dss::test::tempDir ("tsdf_bad");
  const std::string p = (dir / "v.tsdf").string ();
  saveTSDFVolume (p, randomVolume (rng, false));
  const std::vector<std::uint8_t> good = readAll (p);
  EXPECT_NO_THROW (parseTSDFVolume (good.data (), good.size ()));
  // every truncation fails cleanly
  for (std::size_t n = 0; n < good.size (); n += (n < 200 ? 1 : 97))
    EXPECT_THROW (parseTSDFVolume (good.data (), n), IOError) << n;
  // one extra byte
  std::vector<std::uint8_t> b = good;
  b.push_back (0);
  EXPECT_THROW (parseTSDFVolume (b.data (), b.size ()), IOError);
  // corrupt fields: magic, version, encoding, channels, dtype, dims, truncation, grid count, voxel size
  const std::size_t offs[] = {0, 8, 12, 16, 20, 24, 36, 40, 48 + 12 * 4};
  const std::uint32_t bad[] = {0x41414141u, 7u, 9u, 5u, 3u, 0xffffffffu, 0xbf800000u, 0u, 0u};
  for (int t = 0; t < 9; ++t) {
    b = good;
    std::memcpy (b.data () + offs[t], &bad[t], 4);
    if (t == 7) // grid count is 64 bits: make it huge
      std::memset (b.data () + offs[t], 0xff, 8);
    EXPECT_THROW (parseTSDFVolume (b.data (), b.size ()), IOError) << "field " << t;
  }
  EXPECT_THROW (loadTSDFVolume ((dir / "missing.tsdf").string ()), IOError);
  try {
    parseTSDFVolume (good.data (), 20, "x.tsdf");
    FAIL ();
  }
  catch (const IOError& e) {
    EXPECT_EQ (e.file (), "x.tsdf");
  }
  std::filesystem::remove_all (dir);
}

TEST (TSDFVolume, NpyHeaderAndData)
{
  std::mt19937 rng (4);
  const auto dir = pcl::dss::test::tempDir ("tsdf_npy");
  const TSDFVolume v = randomVolume (rng, true);
  const auto p = dir / "v.npy";
  saveTSDFNpy (p.string (), v, 1);
  const std::vector<std::uint8_t> b = readAll (p);
  ASSERT_GT (b.size (), 10u);
  EXPECT_EQ (std::memcmp (b.data (), "\x93NUMPY\x01\x00", 8), 0);
  const std::size_t hl = b[8] | (b[9] << 8);
  EXPECT_EQ ((10 + hl) % 64, 0u);
  const std::string hdr (b.begin () + 10, b.begin () + 10 + hl);
  EXPECT_NE (hdr.find ("'shape': (3, 3, 4, 5)"), std::string::npos) << hdr;
  EXPECT_NE (hdr.find ("'<f4'"), std::string::npos);
  const std::size_t n = 3 * 60;
  ASSERT_EQ (b.size (), 10 + hl + 4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    float f;
    std::memcpy (&f, b.data () + 10 + hl + 4 * i, 4);
    ASSERT_EQ (f, halfToFloat (v.half_data[n + i]));
  }
  EXPECT_THROW (saveTSDFNpy (p.string (), v, 2), IOError);
  EXPECT_THROW (saveTSDFNpy ((dir / "no" / "dir" / "v.npy").string (), v, 0), IOError);
  std::filesystem::remove_all (dir);
}

TEST (TSDFVolume, NearSurfaceVoxelsMatchBruteForce)
{
  std::mt19937 rng (7);
  for (const TSDFEncoding enc : {TSDFEncoding::DIRECTIONAL, TSDFEncoding::SINGLE, TSDFEncoding::DIRECTIONAL_RGB})
    for (const bool half : {false, true}) {
      TSDFVolume v = randomVolume (rng, half, enc);
      v.grids[1].axes = Eigen::AngleAxisf (0.3f, Eigen::Vector3f::UnitZ ()).toRotationMatrix ();
      // a NaN, a value exactly at the threshold and a negative zero: none of them is near by itself
      const float special[] = {std::numeric_limits<float>::quiet_NaN (), 0.75f, -0.75f, -0.f};
      for (std::size_t s = 0; s < 4; ++s) {
        const std::size_t at = (7 * s + 3) % v.size ();
        if (half)
          v.half_data[at] = floatToHalf (special[s]);
        else
          v.data[at] = special[s];
      }
      const float threshold = 0.75f;
      const int nd = enc == TSDFEncoding::SINGLE ? 1 : 3;
      const std::size_t nv = v.voxelsPerGrid ();
      for (std::size_t g = 0; g < v.numGrids (); ++g) {
        const TSDFSurfaceVoxelVector got = nearSurfaceVoxels (v, g, threshold);
        // brute force over the raw storage: voxel n of grid g, channel c at (g * channels + c) * nv + n
        std::size_t next = 0;
        for (std::size_t n = 0; n < nv; ++n) {
          bool near = false, behind = false;
          float m = 0.f;
          for (int c = 0; c < nd; ++c) {
            const std::size_t li = (g * v.channels + c) * nv + n;
            const float x = half ? halfToFloat (v.half_data[li]) : v.data[li];
            if (std::fabs (x) < threshold)
              near = true;
            if (std::fabs (x) > m)
              m = std::fabs (x);
            behind = std::signbit (x);
          }
          if (!near)
            continue;
          ASSERT_LT (next, got.size ()) << "grid " << g << " voxel " << n;
          const int i = static_cast<int> (n / (v.dims.y () * v.dims.z ()));
          const int j = static_cast<int> (n / v.dims.z () % v.dims.y ());
          const int k = static_cast<int> (n % v.dims.z ());
          const TSDFGrid& G = v.grids[g];
          const Eigen::Vector3f c =
              G.origin + G.axes.row (0).transpose () * ((i + 0.5f) * G.voxel_size.x ()) +
              G.axes.row (1).transpose () * ((j + 0.5f) * G.voxel_size.y ()) +
              G.axes.row (2).transpose () * ((k + 0.5f) * G.voxel_size.z ());
          const TSDFSurfaceVoxel& s = got[next++];
          EXPECT_LT ((s.center - c).norm (), 1e-5f) << "grid " << g << " voxel " << n;
          EXPECT_EQ (s.magnitude, m) << "grid " << g << " voxel " << n;
          EXPECT_EQ (s.behind, behind) << "grid " << g << " voxel " << n;
        }
        EXPECT_EQ (next, got.size ()) << "grid " << g;
        EXPECT_GT (got.size (), 0u);
        EXPECT_LT (got.size (), nv);
      }
      EXPECT_THROW (nearSurfaceVoxels (v, v.numGrids (), threshold), InvalidInput);
    }
}
