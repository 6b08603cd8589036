/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tsdf_plan.h"

#include <pcl/dss/common/error.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl {
namespace dss {

namespace {

constexpr float kMaxCoord = 1.0e4f;                       // grids further than 10 km from the origin are rejected
constexpr std::size_t kMaxValues = std::size_t (1) << 34; // 16 Gi values (64 GiB of float)
constexpr std::size_t kMaxCells = std::size_t (1) << 24;

bool
isOrthonormal (const Eigen::Matrix3f& m, float tol = 1e-3f)
{
  return m.allFinite () && (m * m.transpose () - Eigen::Matrix3f::Identity ()).cwiseAbs ().maxCoeff () <= tol;
}

std::string
vecStr (const Eigen::Vector3f& v)
{
  return "(" + std::to_string (v.x ()) + ", " + std::to_string (v.y ()) + ", " + std::to_string (v.z ()) + ")";
}

} // namespace

namespace detail {
void
checkHasValidPoint (const TSDFFrame& frame, const char* where)
{
  if (!frame.points)
    DSS_THROW (InvalidInput, where, "no input points");
  const std::size_t n = frame.numPixels ();
  bool any = false;
  for (std::size_t i = 0; i < n && !any; ++i)
    any = std::isfinite (frame.points[3 * i]) && std::isfinite (frame.points[3 * i + 1])
          && std::isfinite (frame.points[3 * i + 2]);
  if (!any)
    DSS_THROW (InvalidInput, where, "the cloud is empty (no valid point)");
}

void
validateTSDFInputNoScan (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                         const TSDFOptions& opt, const char* where)
{
  if (!frame.camera.isValid ())
    DSS_THROW (InvalidInput, where, "invalid camera model (focal lengths must be positive, image size non-zero)");
  if (!frame.points)
    DSS_THROW (InvalidInput, where, "no input points");
  if (!frame.world_to_camera.allFinite () || !frame.world_to_camera_t.allFinite ()
      || !isOrthonormal (frame.world_to_camera))
    DSS_THROW (InvalidInput, where, "world_to_camera is not a finite rotation");
  if (grids.empty ())
    DSS_THROW (InvalidInput, where, "no grids (set a scene grid or at least one box)");
  if (grids.size () > kMaxTSDFGrids)
    DSS_THROW (InvalidInput, where,
               std::to_string (grids.size ()) + " grids, more than the limit of " + std::to_string (kMaxTSDFGrids));
  if ((dims.array () <= 0).any () || (dims.array () > kMaxTSDFDim).any ())
    DSS_THROW (InvalidInput, where,
               "grid dims " + std::to_string (dims.x ()) + "x" + std::to_string (dims.y ()) + "x"
                   + std::to_string (dims.z ()) + " out of range [1, " + std::to_string (kMaxTSDFDim) + "]");
  if (!(std::isfinite (opt.truncation) && opt.truncation > 0.f && opt.truncation <= 1000.f))
    DSS_THROW (InvalidInput, where, "truncation " + std::to_string (opt.truncation) + " not in (0, 1000] voxels");
  if (!(opt.cell_fraction == 0.f
        || (std::isfinite (opt.cell_fraction) && opt.cell_fraction >= 0.05f && opt.cell_fraction <= 4.f)))
    DSS_THROW (InvalidInput, where,
               "cell_fraction " + std::to_string (opt.cell_fraction) + " not 0 (automatic) or in [0.05, 4]");
  const int ch = numChannels (opt.encoding);
  const std::size_t values = grids.size () * static_cast<std::size_t> (ch) * dims.x () * dims.y () * dims.z ();
  if (values > kMaxValues)
    DSS_THROW (InvalidInput, where, "output of " + std::to_string (values) + " values is too large");
  if (opt.encoding == TSDFEncoding::DIRECTIONAL_RGB && !frame.rgb)
    DSS_THROW (InvalidInput, where, "encoding directional_rgb needs colour (the cloud has none)");
  for (std::size_t g = 0; g < grids.size (); ++g) {
    const TSDFGrid& gr = grids[g];
    const std::string name = "grid " + std::to_string (g);
    if (!gr.voxel_size.allFinite () || (gr.voxel_size.array () <= 0.f).any ())
      DSS_THROW (InvalidInput, where, name + ": voxel size " + vecStr (gr.voxel_size) + " must be positive");
    if (!isOrthonormal (gr.axes))
      DSS_THROW (InvalidInput, where, name + ": axes are not orthonormal");
    const Eigen::Vector3f far = gr.origin + gr.axes.transpose () * (gr.voxel_size.cwiseProduct (dims.cast<float> ()));
    if (!gr.origin.allFinite () || !far.allFinite () || gr.origin.cwiseAbs ().maxCoeff () > kMaxCoord
        || far.cwiseAbs ().maxCoeff () > kMaxCoord)
      DSS_THROW (InvalidInput, where, name + ": extent out of range (origin " + vecStr (gr.origin) + ")");
  }
}
} // namespace detail

void
validateTSDFInput (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims,
                   const TSDFOptions& opt, const char* where)
{
  detail::validateTSDFInputNoScan (frame, grids, dims, opt, where);
  detail::checkHasValidPoint (frame, where);
}

TSDFGridVector
gridsFromBoxes (const OrientedBox3DVector& boxes, float padding, const Eigen::Vector3i& dims)
{
  const char* where = "pcl::dss::gridsFromBoxes";
  if (!(std::isfinite (padding) && padding > 0.f))
    DSS_THROW (InvalidInput, where, "padding " + std::to_string (padding) + " must be positive");
  if ((dims.array () <= 0).any () || (dims.array () > kMaxTSDFDim).any ())
    DSS_THROW (InvalidInput, where, "box grid dims out of range");
  TSDFGridVector out;
  out.reserve (boxes.size ());
  for (std::size_t b = 0; b < boxes.size (); ++b) {
    const OrientedBox3D& box = boxes[b];
    const std::string name = "box " + std::to_string (b);
    if (!box.centroid.allFinite () || !box.half_size.allFinite () || !box.basis.allFinite ())
      DSS_THROW (InvalidInput, where, name + ": non-finite centroid, basis or size");
    if ((box.half_size.array () <= 0.f).any ())
      DSS_THROW (InvalidInput, where, name + ": half size " + vecStr (box.half_size) + " must be positive");
    if (!isOrthonormal (box.basis))
      DSS_THROW (InvalidInput, where, name + ": basis is not orthonormal");
    out.push_back (TSDFGrid::fromBox (box, padding, dims));
  }
  return out;
}

namespace detail {

void
prepareTSDFVolume (const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt, TSDFVolume& out)
{
  out.encoding = opt.encoding;
  out.channels = numChannels (opt.encoding);
  out.dims = dims;
  out.truncation = opt.truncation;
  out.half = opt.half;
  out.grids = grids;
  out.resize (grids.size ());
}

TSDFPlan
makeTSDFPlan (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt,
              const char* where, bool scan_points, bool cuda)
{
  if (scan_points)
    validateTSDFInput (frame, grids, dims, opt, where);
  else
    validateTSDFInputNoScan (frame, grids, dims, opt, where);
  TSDFPlan plan;
  plan.params.encoding = static_cast<int> (opt.encoding);
  plan.params.channels = numChannels (opt.encoding);
  for (int a = 0; a < 3; ++a)
    plan.params.dims[a] = dims[a];
  plan.params.truncation = opt.truncation;
  // a CUDA batch of boxes: the automatic search is z order and the automatic cells are finer
  const bool cuda_batch = cuda && grids.size () >= kAutoCellFractionGrids;
  const bool zorder
      = opt.cuda_search == TSDFCudaSearch::Z_ORDER || (opt.cuda_search == TSDFCudaSearch::AUTO && cuda_batch);
  plan.params.zorder = cuda && zorder ? 1 : 0;
  plan.voxels_per_grid = static_cast<std::size_t> (dims.x ()) * dims.y () * dims.z ();

  const CameraModel& c = frame.camera;
  plan.camera.fx = c.fx;
  plan.camera.fy = c.fy;
  plan.camera.cx = c.cx - c.pixel_offset;
  plan.camera.cy = c.cy - c.pixel_offset;
  plan.camera.width = c.width;
  plan.camera.height = c.height;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k)
      plan.camera.R[3 * r + k] = frame.world_to_camera (r, k);
    plan.camera.t[r] = frame.world_to_camera_t[r];
  }

  Eigen::Vector3f lo = Eigen::Vector3f::Constant (std::numeric_limits<float>::max ());
  Eigen::Vector3f hi = -lo;
  std::vector<float> mus;
  mus.reserve (grids.size ());
  plan.grids.resize (grids.size ());
  for (std::size_t g = 0; g < grids.size (); ++g) {
    const TSDFGrid& gr = grids[g];
    TSDFGridPOD& p = plan.grids[g];
    for (int a = 0; a < 3; ++a) {
      p.origin[a] = gr.origin[a];
      p.voxel[a] = gr.voxel_size[a];
      for (int k = 0; k < 3; ++k)
        p.axes[3 * a + k] = gr.axes (a, k);
    }
    const float mu = opt.truncation * maxVoxel (p);
    mus.push_back (mu);
    const Eigen::Vector3f ext = gr.voxel_size.cwiseProduct (dims.cast<float> ());
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3f l ((corner & 1) ? ext.x () : 0.f, (corner & 2) ? ext.y () : 0.f,
                               (corner & 4) ? ext.z () : 0.f);
      const Eigen::Vector3f w = gr.origin + gr.axes.transpose () * l;
      lo = lo.cwiseMin (w - Eigen::Vector3f::Constant (mu));
      hi = hi.cwiseMax (w + Eigen::Vector3f::Constant (mu));
    }
  }
  std::nth_element (mus.begin (), mus.begin () + mus.size () / 2, mus.end ());
  const float fraction = opt.cell_fraction != 0.f ? opt.cell_fraction
                         : cuda_batch             ? kAutoCellFractionCudaBoxes
                                                  : kAutoCellFraction;
  float cell = fraction * mus[mus.size () / 2];
  const Eigen::Vector3f ext = hi - lo;
  const double vol = static_cast<double> (ext.x ()) * ext.y () * ext.z ();
  cell = std::max (cell, static_cast<float> (std::cbrt (vol / static_cast<double> (kMaxCells))) * 1.01f);
  // grow until the count fits (rounding up per axis can exceed the estimate)
  for (;;) {
    std::size_t total = 1;
    for (int a = 0; a < 3; ++a) {
      plan.cells.n[a] = std::max (1, static_cast<int> (std::ceil (ext[a] / cell)));
      total *= static_cast<std::size_t> (plan.cells.n[a]);
    }
    if (total <= kMaxCells) {
      plan.num_cells = total;
      break;
    }
    cell *= 1.1f;
  }
  plan.cells.cell = cell;
  plan.cells.inv = 1.f / cell;
  for (int a = 0; a < 3; ++a)
    plan.cells.lo[a] = lo[a];
  return plan;
}

/** Summed-area table of the cell counts (satIndex layout) from the CSR offsets into \a sat (resized): three
 * running sums, along z, y, x. */
void
cellCountTable (const TSDFCellGridPOD& cg, const std::vector<int>& cell_start, int threads, std::vector<int>& sat)
{
  const int n0 = cg.n[0], n1 = cg.n[1], n2 = cg.n[2];
  sat.assign (static_cast<std::size_t> (n0 + 1) * (n1 + 1) * (n2 + 1), 0);
#ifdef _OPENMP
  const int nt = threads > 0 ? threads : omp_get_max_threads ();
#else
  (void)threads;
#endif
#ifdef _OPENMP
#pragma omp parallel for num_threads(nt)
#endif
  for (int x = 0; x < n0; ++x)
    for (int y = 0; y < n1; ++y) {
      int run = 0;
      const int base = (x * n1 + y) * n2;
      for (int z = 0; z < n2; ++z) {
        run += cell_start[base + z + 1] - cell_start[base + z];
        sat[satIndex (cg, x + 1, y + 1, z + 1)] = run;
      }
    }
#ifdef _OPENMP
#pragma omp parallel for num_threads(nt)
#endif
  for (int x = 1; x <= n0; ++x)
    for (int y = 2; y <= n1; ++y)
      for (int z = 1; z <= n2; ++z)
        sat[satIndex (cg, x, y, z)] += sat[satIndex (cg, x, y - 1, z)];
#ifdef _OPENMP
#pragma omp parallel for num_threads(nt)
#endif
  for (int y = 1; y <= n1; ++y)
    for (int x = 2; x <= n0; ++x)
      for (int z = 1; z <= n2; ++z)
        sat[satIndex (cg, x, y, z)] += sat[satIndex (cg, x - 1, y, z)];
}

/** Voxels along k checked together for an empty search box (CPU). */
constexpr int kSkipRun = 8;

/** True if no voxel (i, j, k0 .. k1) of \a gr has a point in its search box (so nearestPoint returns -1 for each).
 * A voxel's centre is monotonic in k along every world axis (voxelCenter adds the k term last, and float rounding
 * keeps the order), so the cells of the run's two end voxels, grown by mu, cover every cell the run's searches
 * would count. */
bool
emptyRun (const TSDFGridPOD& gr, int i, int j, int k0, int k1, float mu, const TSDFCellGridPOD& cg, const int* sat)
{
  float a[3], b[3], mn[3], mx[3];
  voxelCenter (gr, i, j, k0, a);
  voxelCenter (gr, i, j, k1, b);
  for (int d = 0; d < 3; ++d) {
    mn[d] = std::min (a[d], b[d]);
    mx[d] = std::max (a[d], b[d]);
  }
  int lo[3], hi[3];
  return !searchBox (mn, mx, mu, cg, lo, hi) || pointsInCells (cg, sat, lo, hi) == 0;
}

} // namespace detail

struct TSDFWorkspace::Buffers
{
  std::vector<float> depth;           ///< camera z of each pixel's point, 0 where missing
  std::vector<int> cell;              ///< cell of each pixel's point, -1 outside the cell grid or missing
  std::vector<int> rank;              ///< rank of each pixel's point in its cell (pixel order)
  std::vector<int> cell_start;        ///< CSR offsets of the cells (num_cells + 1)
  std::vector<detail::TSDFPoint> pts; ///< the points bucketed by cell
  std::vector<int> sat;               ///< summed-area table of the cell counts
};

TSDFWorkspace::TSDFWorkspace () : buf_ (new Buffers) {}
TSDFWorkspace::~TSDFWorkspace () = default;
TSDFWorkspace::TSDFWorkspace (const TSDFWorkspace&) : buf_ (new Buffers) {}
TSDFWorkspace&
TSDFWorkspace::operator= (const TSDFWorkspace&)
{
  return *this; // scratch, not state: the buffers are kept
}
TSDFWorkspace::TSDFWorkspace (TSDFWorkspace&& o) noexcept : buf_ (std::move (o.buf_)), device_ (std::move (o.device_))
{}
TSDFWorkspace&
TSDFWorkspace::operator= (TSDFWorkspace&& o) noexcept
{
  buf_ = std::move (o.buf_);
  device_ = std::move (o.device_);
  return *this;
}

TSDFWorkspace::Buffers&
TSDFWorkspace::buffers ()
{
  if (!buf_) // moved from
    buf_.reset (new Buffers);
  return *buf_;
}

std::size_t
TSDFWorkspace::capacityBytes () const
{
  if (!buf_)
    return 0;
  const Buffers& b = *buf_;
  return b.depth.capacity () * sizeof (float)
         + (b.cell.capacity () + b.rank.capacity () + b.cell_start.capacity () + b.sat.capacity ()) * sizeof (int)
         + b.pts.capacity () * sizeof (detail::TSDFPoint);
}

void
TSDFWorkspace::release ()
{
  buf_.reset (new Buffers);
  device_.reset ();
}

void
computeTSDF (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt,
             TSDFVolume& out)
{
  TSDFWorkspace ws;
  computeTSDF (frame, grids, dims, opt, out, ws);
}

void
computeTSDF (const TSDFFrame& frame, const TSDFGridVector& grids, const Eigen::Vector3i& dims, const TSDFOptions& opt,
             TSDFVolume& out, TSDFWorkspace& workspace)
{
  using namespace detail;
  const TSDFPlan plan = makeTSDFPlan (frame, grids, dims, opt, "pcl::dss::computeTSDF");
  const std::size_t npix = frame.numPixels ();
  TSDFWorkspace::Buffers& ws = workspace.buffers ();

  // observed depth per pixel: camera z of its point
  std::vector<float>& depth = ws.depth;
  depth.resize (npix);
  const TSDFCameraPOD& cam = plan.camera;
  for (std::size_t i = 0; i < npix; ++i) {
    const float* p = frame.points + 3 * i;
    depth[i] = std::isfinite (p[0]) && std::isfinite (p[1]) && std::isfinite (p[2])
                   ? cam.R[6] * p[0] + cam.R[7] * p[1] + cam.R[8] * p[2] + cam.t[2]
                   : 0.f;
  }

  // bucket the points (not needed by the projective encoding): counting sort by cell, stable in pixel index (each
  // point's rank in its cell is taken while counting, so the scatter needs no second copy of the offsets)
  const bool projective = opt.encoding == TSDFEncoding::PROJECTIVE_DIRECTIONAL;
  std::vector<int>& cell_start = ws.cell_start;
  std::vector<TSDFPoint>& pts = ws.pts;
  if (!projective) {
    std::vector<int>& cell = ws.cell;
    std::vector<int>& rank = ws.rank;
    cell.resize (npix);
    rank.resize (npix);
    cell_start.assign (plan.num_cells + 1, 0);
    for (std::size_t i = 0; i < npix; ++i) {
      const long long c = pointCell (frame.points + 3 * i, plan.cells); // < 2^24 cells: fits an int
      cell[i] = static_cast<int> (c);
      if (c >= 0)
        rank[i] = cell_start[static_cast<std::size_t> (c) + 1]++;
    }
    for (std::size_t c = 0; c < plan.num_cells; ++c)
      cell_start[c + 1] += cell_start[c];
    pts.resize (static_cast<std::size_t> (cell_start[plan.num_cells]));
    for (std::size_t i = 0; i < npix; ++i)
      if (cell[i] >= 0) {
        const float* p = frame.points + 3 * i;
        pts[static_cast<std::size_t> (cell_start[static_cast<std::size_t> (cell[i])] + rank[i])]
            = {p[0], p[1], p[2], static_cast<int> (i)};
      }
    cellCountTable (plan.cells, cell_start, opt.threads, ws.sat);
  }
  const int* sat = projective ? nullptr : ws.sat.data ();

  prepareTSDFVolume (grids, dims, opt, out);
  const int nx = dims.x (), ny = dims.y (), nz = dims.z ();
  const int ch = plan.params.channels;
  const std::size_t vpg = plan.voxels_per_grid;
  const long long rows = static_cast<long long> (grids.size ()) * nx;
  const bool half = opt.half;
  float* outf = half ? nullptr : out.data.data ();
  std::uint16_t* outh = half ? out.half_data.data () : nullptr;
  const float* P = frame.points;
  const std::uint8_t* rgb = frame.rgb;

#ifdef _OPENMP
  const int nthreads = opt.threads > 0 ? opt.threads : omp_get_max_threads ();
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
#endif
  for (long long row = 0; row < rows; ++row) {
    const std::size_t g = static_cast<std::size_t> (row / nx);
    const int i = static_cast<int> (row % nx);
    const TSDFGridPOD& gr = plan.grids[g];
    const float mu = plan.params.truncation * maxVoxel (gr);
    int skip_to = 0; // voxels k < skip_to of the current run have no point in their search boxes
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        if (sat && k % kSkipRun == 0)
          skip_to = emptyRun (gr, i, j, k, std::min (k + kSkipRun, nz) - 1, mu, plan.cells, sat) ? k + kSkipRun : k;
        float v[3];
        voxelCenter (gr, i, j, k, v);
        int pixel;
        const float sign = voxelSign (v, cam, depth.data (), pixel);
        bool found = false;
        float q[3] = {0.f, 0.f, 0.f};
        const std::uint8_t* col = nullptr;
        if (projective) {
          if (pixel >= 0 && depth[pixel] > 0.f) {
            const float* p = P + 3 * static_cast<std::size_t> (pixel);
            if (dist2 (p[0] - v[0], p[1] - v[1], p[2] - v[2]) <= mu * mu) {
              found = true;
              q[0] = p[0], q[1] = p[1], q[2] = p[2];
            }
          }
        } else if (k >= skip_to) {
          float d2;
          const int b = nearestPoint (v, mu, plan.cells, cell_start.data (), pts.data (), sat, d2);
          if (b >= 0) {
            found = true;
            q[0] = pts[b].x, q[1] = pts[b].y, q[2] = pts[b].z;
            if (rgb)
              col = rgb + 3 * static_cast<std::size_t> (pts[b].idx);
          }
        }
        const std::size_t base
            = (g * ch * nx + i) * static_cast<std::size_t> (ny) * nz + static_cast<std::size_t> (j) * nz + k;
        if (half)
          writeVoxel (gr, plan.params, v, sign, found, q, col,
                      [&] (int c, float val) { outh[base + c * vpg] = floatToHalf (val); });
        else
          writeVoxel (gr, plan.params, v, sign, found, q, col, [&] (int c, float val) { outf[base + c * vpg] = val; });
      }
  }
}

CameraModel
estimateCameraFromOrganized (const float* xyz, int width, int height)
{
  const char* where = "pcl::dss::estimateCameraFromOrganized";
  if (!xyz || width <= 0 || height <= 0)
    DSS_THROW (InvalidInput, where, "empty organised cloud");
  // u = fx * (x/z) + cx, v = fy * (y/z) + cy: two independent 2-parameter least squares problems (float64)
  Eigen::Matrix2d Au = Eigen::Matrix2d::Zero (), Av = Eigen::Matrix2d::Zero ();
  Eigen::Vector2d bu = Eigen::Vector2d::Zero (), bv = Eigen::Vector2d::Zero ();
  std::size_t n = 0;
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      const float* p = xyz + 3 * (static_cast<std::size_t> (r) * width + c);
      if (!(std::isfinite (p[0]) && std::isfinite (p[1]) && std::isfinite (p[2]) && p[2] > 1e-6f))
        continue;
      const double a = p[0] / static_cast<double> (p[2]), b = p[1] / static_cast<double> (p[2]);
      Au += Eigen::Vector2d (a, 1.0) * Eigen::RowVector2d (a, 1.0);
      bu += Eigen::Vector2d (a, 1.0) * c;
      Av += Eigen::Vector2d (b, 1.0) * Eigen::RowVector2d (b, 1.0);
      bv += Eigen::Vector2d (b, 1.0) * r;
      ++n;
    }
  if (n < 16)
    DSS_THROW (InvalidInput, where, "fewer than 16 valid points with positive depth");
  const Eigen::Vector2d su = Au.ldlt ().solve (bu), sv = Av.ldlt ().solve (bv);
  CameraModel cam (static_cast<float> (su[0]), static_cast<float> (sv[0]), static_cast<float> (su[1]),
                   static_cast<float> (sv[1]), width, height, 0.f);
  if (!cam.isValid ())
    DSS_THROW (InvalidInput, where, "degenerate fit (the cloud is not a pinhole projection)");
  return cam;
}

} // namespace dss
} // namespace pcl
