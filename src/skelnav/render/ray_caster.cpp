// One endoluminal ray (see render_frame.hpp for the contract, empty_space.hpp for what may be
// skipped). The inner loop works in float: scan indices stay far below 2^24 (a 1024-voxel
// axis keeps 1e-4 voxel), and positions are computed from the same formula with or without
// skipping, so skipping never moves a sample.
//   1. Trilinear sampler
//   2. Per-frame set-up: opacity-corrected table, leap table, light
//   3. A bundle of rays: a common start for neighbouring rays
//   4. The ray: leap, skip transparent cells, sample, refine the surface, shade, composite;
//      several rays marched in turn
// The functions marked SKELNAV_FMA_CLONE are compiled for FMA too (fma_clone.hpp); what they
// call per sample is always_inline, so that each clone has its own copy (an inline function
// called from both clones is otherwise emitted once, for the baseline).

#include <algorithm>
#include <cmath>
#include <limits>

#include "skelnav/render/fma_clone.hpp"
#include "skelnav/render/render_internal.hpp"

namespace skelnav::detail {

// ---- 1. Trilinear sampler ------------------------------------------------------------------

namespace {

// Trilinear interpolation in the cell whose first corner is p; di, dj, dk: the offsets to the
// next voxel along x, y, z (0 on the border, where the grid is clamped).
[[gnu::always_inline]] inline float trilinear(const float* p, int64_t di, int64_t dj, int64_t dk, float fx, float fy,
                                              float fz) {
  const float c00 = p[0] + fx * (p[di] - p[0]);
  const float c10 = p[dj] + fx * (p[dj + di] - p[dj]);
  const float c01 = p[dk] + fx * (p[dk + di] - p[dk]);
  const float c11 = p[dk + dj] + fx * (p[dk + dj + di] - p[dk + dj]);
  const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

}  // namespace

[[gnu::always_inline]] inline float ScanSampler::sample_inside(float x, float y, float z) const {
  const int64_t i = static_cast<int64_t>(x), j = static_cast<int64_t>(y), k = static_cast<int64_t>(z);
  return trilinear(voxels + i + nx * j + nxy * k, 1, nx, nxy, x - static_cast<float>(i), y - static_cast<float>(j),
                   z - static_cast<float>(k));
}

SKELNAV_FMA_CLONE
float ScanSampler::sample(float x, float y, float z) const {
  if (!(x >= 0 && y >= 0 && z >= 0 && x < max_x && y < max_y && z < max_z)) return sample_clamped(x, y, z);
  // Inside the grid (the usual case): the cell's 8 corners exist, no clamping.
  return sample_inside(x, y, z);
}

SKELNAV_FMA_CLONE
float ScanSampler::sample_clamped(float x, float y, float z) const {
  x = std::min(std::max(x, 0.0f), max_x);
  y = std::min(std::max(y, 0.0f), max_y);
  z = std::min(std::max(z, 0.0f), max_z);
  const int64_t i = static_cast<int64_t>(x), j = static_cast<int64_t>(y), k = static_cast<int64_t>(z);
  const int64_t di = i + 1 < nx ? 1 : 0, dj = j + 1 < ny ? nx : 0, dk = k + 1 < nz ? nxy : 0;
  return trilinear(voxels + i + nx * j + nxy * k, di, dj, dk, x - static_cast<float>(i), y - static_cast<float>(j),
                   z - static_cast<float>(k));
}

[[gnu::always_inline]] inline Vec3 ScanSampler::central_gradient_inside(float x, float y, float z) const {
  // The six samples share their cell and weights, so each difference of two of them is one
  // trilinear interpolation of the corners' differences: 32 voxels read instead of 48.
  const int64_t i = static_cast<int64_t>(x), j = static_cast<int64_t>(y), k = static_cast<int64_t>(z);
  const float fx = x - static_cast<float>(i), fy = y - static_cast<float>(j), fz = z - static_cast<float>(k);
  const float* base = voxels + i + nx * j + nxy * k;
  auto difference = [&](int64_t along) {
    auto d = [&](int64_t corner) { return base[corner + along] - base[corner - along]; };
    const float c00 = d(0) + fx * (d(1) - d(0)), c10 = d(nx) + fx * (d(nx + 1) - d(nx));
    const float c01 = d(nxy) + fx * (d(nxy + 1) - d(nxy)), c11 = d(nxy + nx) + fx * (d(nxy + nx + 1) - d(nxy + nx));
    const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
  };
  return {difference(1), difference(nx), difference(nxy)};
}

SKELNAV_FMA_CLONE
Vec3 ScanSampler::central_gradient(float x, float y, float z) const {
  if (!(x >= 1 && y >= 1 && z >= 1 && x < max_x - 1 && y < max_y - 1 && z < max_z - 1)) {
    return {sample(x + 1, y, z) - sample(x - 1, y, z), sample(x, y + 1, z) - sample(x, y - 1, z),
            sample(x, y, z + 1) - sample(x, y, z - 1)};
  }
  return central_gradient_inside(x, y, z);
}

ScanSampler make_sampler(const ScalarVolume& scan) {
  ScanSampler s;
  s.voxels = scan.voxels.data();
  s.nx = scan.geometry.dims[0];
  s.ny = scan.geometry.dims[1];
  s.nz = scan.geometry.dims[2];
  s.nxy = s.nx * s.ny;
  s.max_x = static_cast<float>(s.nx - 1);
  s.max_y = static_cast<float>(s.ny - 1);
  s.max_z = static_cast<float>(s.nz - 1);
  return s;
}

// ---- 2. Per-frame set-up -------------------------------------------------------------------

RayCaster::RayCaster(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options, int width,
                     int height, double step_factor, const EmptySpaceMap* empty_space)
    : options_(options), basis_(make_camera_basis(pose, width, height)), xf_(make_index_transform(scene.scan.geometry)),
      sampler_(make_sampler(scene.scan)) {
  const Geometry& g = scene.scan.geometry;
  const double min_spacing = std::min({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
  step_mm_ = (options.sample_step_mm > 0 ? options.sample_step_mm : 0.5 * min_spacing) * step_factor;
  shade_reuse_mm_ = static_cast<float>(min_spacing);
  // A voxel diagonal: a neighbour's first contribution may be a trilinear cell deeper. (Two
  // diagonals, and none at all, gave the same benchmark frames, colon and chest, at 256x256 and
  // 512x512; one diagonal is 3.5 steps or more, 3% less wall time than two.)
  neighbour_margin_mm_ = norm(g.spacing_mm);
  eye_ijk_ = xf_.point(basis_.eye_mm);
  // Opacity corrected for the step: alpha = 1 - (1 - opacity)^(step / unit distance).
  const TransferFunction& tf = options.transfer;
  // (Copied, then only the entries strictly between empty and opaque corrected, most of a
  // table being either: 1 - 1^x is 0 and 1 - 0^x is 1 exactly.)
  table_ = tf.table;
  const double exponent = step_mm_ / tf.unit_distance_mm;
  for (auto& e : table_)
    if (e[3] > 0 && e[3] < 1) e[3] = static_cast<float>(1.0 - std::pow(1.0 - e[3], exponent));
  table_hu_min_ = tf.hu_min;
  table_scale_ = tf.table_scale;
  first_opaque_hu_ = tf.first_opaque_hu;
  refine_ = std::isfinite(first_opaque_hu_);
  hit_alpha_ = static_cast<float>(options.hit_alpha);
  stop_alpha_ = static_cast<float>(options.early_termination_alpha);
  max_t_ = options.max_distance_mm > 0 ? options.max_distance_mm : std::numeric_limits<double>::infinity();
  lo_ = {-0.5, -0.5, -0.5};
  hi_ = {g.dims[0] - 0.5, g.dims[1] - 0.5, g.dims[2] - 0.5};
  // The box where the sampler needs no index test, shrunk by a hundredth of a voxel: far more
  // than the float rounding of a position, so a position computed inside it is inside for sure.
  // (The empty-space lookups need none: a position of the ray, within [lo_, hi_] but for that
  // rounding, has its cell and nearest voxel within EmptySpaceMap::scan_brick_address.)
  constexpr double kSafety = 0.01;
  inside_lo_ = {1 + kSafety, 1 + kSafety, 1 + kSafety};
  inside_hi_ = {g.dims[0] - 2 - kSafety, g.dims[1] - 2 - kSafety, g.dims[2] - 2 - kSafety};
  // What may be skipped. A leap from a sample whose nearest voxel has DFB d may go d minus
  // 1.5 voxel diagonals (half a diagonal to that voxel, one for the trilinear cell at the
  // far end), plus a hair for float rounding, rounded down to whole steps.
  if (empty_space && options.space_leaping) {
    space_ = empty_space;
    box_min_ = space_->box_min_ijk;
    box_dims_ = space_->box_dims;
    if (space_->leaps_exact_for(tf)) {
      leap_margin_mm_ = (options.leap_margin_mm > 0 ? options.leap_margin_mm : 1.5 * norm(g.spacing_mm)) +
                        1e-3 * min_spacing;
      for (int q = 0; q < 256; ++q) {
        const double leap_mm = q * space_->quantum_mm - leap_margin_mm_;
        leap_steps_[static_cast<size_t>(q)] = leap_mm >= step_mm_ ? static_cast<int32_t>(leap_mm / step_mm_) : 0;
      }
      leaping_ = leap_steps_[255] > 0;
    }
    // (Rays, alone and in bundles, step over positions by the neighbourhood bits: see
    // next_opaque_sample and bundle_start.)
    skipping_cells_ = space_->has_transparent_cells() && !space_->transparent_neighbourhoods.empty() &&
                      space_->first_opaque_hu == tf.first_opaque_hu;
    for (int a = 0; a < 3; ++a) {
      const double* row = &xf_.mm_to_ijk[static_cast<size_t>(3 * a)];
      max_index_per_mm_ = std::max(max_index_per_mm_, std::sqrt(row[0] * row[0] + row[1] * row[1] + row[2] * row[2]));
    }
  }
  // Light and material (specular * (n.l)^shininess tabulated over n.l in [0, 1]: the transfer
  // function's table).
  material_ = tf.material;
  specular_table_ = tf.specular_table.data();
  // (0: every sample with a gradient is a full surface.)
  inverse_surface_gradient_ = material_.surface_gradient_hu_mm > 0 ? 1.0f / material_.surface_gradient_hu_mm : 1e30f;
}

// ---- 3. A bundle of rays ------------------------------------------------------------------

// Near the wall no leap is possible; the DFB grows by at most a step per step, so it is looked
// up again only every few steps (leaps are optional; this only saves lookups). A ray looks less
// often than a bundle: it starts where its bundle could neither leap nor step on, near the wall,
// where a leap is rarely found (every 16 instead of 4: 2.7% and 1.5% fewer instructions for the
// benchmark's airway and colon frames, the same frames).
constexpr int64_t kLeapRecheckSteps = 4;
constexpr int64_t kRayLeapRecheckSteps = 16;
// Likewise a ray that found its cell's neighbourhood not transparent (the shell of cells along
// the wall, where it samples every position) looks the neighbourhood up again only 16 steps
// on; the positions between are sampled, transparent or not (the same frames; 2% less time on
// both benchmark scenes than a lookup at every position; looking again after 4 or 8 steps gains
// less, after 32 no more).
constexpr int64_t kRayCellRecheckSteps = 16;

// Leaps along the bundle's axis ray a from sample k_from on. Every ray r of the bundle is within
// spread * t of a at distance t (|r - a| <= spread for unit directions), so from an axis point
// p(t) whose nearest voxel v has DFB at least D, a leap of L keeps every r(t') for t' in
// [t, t + L] within (t + L) * spread + L + 0.5 diagonal of v, and its trilinear cell within
// one diagonal more: all region voxels when (t + L) * spread + L <= D - margin.
//
// Between leaps, and past the last, the bundle steps on over positions where all its rays lie
// in transparent cells: each ray is within spread * t mm of the axis point, so while that is
// under a cell (kBundleReach, in index units along every axis) its cell is the axis's or one of
// its 26 neighbours, which EmptySpaceMap::transparent_neighbourhoods tells at once. Each ray
// would have stepped over those positions itself; the bundle does it once for all of them.
constexpr double kBundleReach = 0.99;  // of a cell: room for the float rounding of the rays' positions

SKELNAV_FMA_CLONE
int64_t RayCaster::bundle_start(const Vec3& axis_dir_mm, double spread, int64_t k_from, RenderStats& stats) const {
  if (!leaping_ && !skipping_cells_) return 0;
  const Vec3 d = xf_.vector(axis_dir_mm);
  double t0 = 0, t1 = max_t_;
  if (!clip_ray_to_box(eye_ijk_, d, lo_, hi_, t0, t1) || t0 > 0) return 0;  // only from a camera inside the scan
  const double reach_t = !skipping_cells_ ? 0
                         : spread > 0     ? kBundleReach / (spread * max_index_per_mm_)
                                          : std::numeric_limits<double>::infinity();
  const Vec3 e = eye_ijk_ - to_vec3(box_min_);  // box coordinates
  int64_t k = k_from, leaps = 0, steps = 0, next_leap_check = leaping_ ? k_from : std::numeric_limits<int64_t>::max();
  while (true) {
    const double t = static_cast<double>(k) * step_mm_;
    const Vec3 p = e + d * t;
    if (!(p.x >= -0.5 && p.y >= -0.5 && p.z >= -0.5)) break;
    if (k >= next_leap_check) {
      // The nearest voxel; rounding by truncation, as it is known not to be below the box.
      const int64_t i = static_cast<int64_t>(p.x + 0.5), j = static_cast<int64_t>(p.y + 0.5),
                    kk = static_cast<int64_t>(p.z + 0.5);
      if (i >= box_dims_[0] || j >= box_dims_[1] || kk >= box_dims_[2]) break;
      const double dfb_lower_mm = space_->leap_at(i, j, kk) * space_->quantum_mm;
      const double leap_mm = (dfb_lower_mm - leap_margin_mm_ - t * spread) / (1 + spread);
      if (leap_mm >= step_mm_) {
        k += static_cast<int64_t>(leap_mm / step_mm_);
        ++leaps;
        continue;
      }
      next_leap_check = k + kLeapRecheckSteps;
    }
    if (!(t < reach_t && p.x >= 0 && p.y >= 0 && p.z >= 0)) break;
    const int64_t i = static_cast<int64_t>(p.x), j = static_cast<int64_t>(p.y), kk = static_cast<int64_t>(p.z);
    if (i >= box_dims_[0] || j >= box_dims_[1] || kk >= box_dims_[2]) break;
    if (!space_->neighbourhood_transparent(i, j, kk)) break;
    ++k;
    ++steps;
  }
  stats.leaps += leaps;
  stats.bundle_steps += steps;
  return k;
}

int64_t RayCaster::start_near(float nearest_first_mm) const {
  const double t = static_cast<double>(nearest_first_mm) - neighbour_margin_mm_;
  if (!(t > 0)) return 0;
  return static_cast<int64_t>(t / step_mm_);
}

// One Illinois step places the crossing within 2% of a step at the 99th percentile (two: 1%;
// none, the secant through the two samples: 11%), measured by bench/render/refinement_error.py.
constexpr int kRefineEvaluations = 1;

// ---- 4. The ray ----------------------------------------------------------------------------
// A ray is a small state (RayMarch) advanced by step() to its next sample that composites, so
// that cast_many() can advance several rays in turn: one ray mostly waits on the memory and
// float latencies of its own previous step, and the processor overlaps the independent steps
// of the others. Each ray's arithmetic is the same whichever rays it is marched with.
// Transparent samples do not end a step: switching rays after each of them cost more than
// the overlap gained (about 6% of a frame). Positions where the sampler's cell cannot leave
// the scan (RayMarch::inside_lo..) are not tested; the empty-space map's lookups never are
// (EmptySpaceMap::scan_address()).

SKELNAV_FMA_CLONE
bool RayCaster::begin(RayMarch& m, const Vec3& dir_mm, int64_t k_start) const {
  m = RayMarch{};
  const Vec3 d = xf_.vector(dir_mm);  // index units per mm along the ray
  double t0 = 0, t1 = max_t_;
  if (!clip_ray_to_box(eye_ijk_, d, lo_, hi_, t0, t1)) return false;
  m.ex = static_cast<float>(eye_ijk_.x);
  m.ey = static_cast<float>(eye_ijk_.y);
  m.ez = static_cast<float>(eye_ijk_.z);
  m.dx = static_cast<float>(d.x);
  m.dy = static_cast<float>(d.y);
  m.dz = static_cast<float>(d.z);
  m.view_x = static_cast<float>(dir_mm.x);
  m.view_y = static_cast<float>(dir_mm.y);
  m.view_z = static_cast<float>(dir_mm.z);
  m.t0 = static_cast<float>(t0);
  m.t1 = t1;
  m.end_t = static_cast<float>(t1);
  m.k = std::max(k_start, static_cast<int64_t>(std::ceil(t0 / step_mm_)));
  m.k_end = static_cast<int64_t>(std::floor(t1 / step_mm_));
  // The range without index tests. Its box is shrunk by far more than the rounding of a
  // multiplication by the reciprocal, so it is clipped without dividing.
  const Vec3 inverse_d{1 / d.x, 1 / d.y, 1 / d.z};
  double a0 = t0, a1 = t1;
  if (clip_ray_to_box_by_reciprocal(eye_ijk_, inverse_d, inside_lo_, inside_hi_, a0, a1)) {
    m.inside_lo = static_cast<float>(a0);
    m.inside_hi = static_cast<float>(a1);
  }
  return m.k <= m.k_end;
}

SKELNAV_FMA_CLONE
float RayCaster::sample_at(const RayMarch& m, float t) const {
  const float x = m.ex + m.dx * t, y = m.ey + m.dy * t, z = m.ez + m.dz * t;
  return t >= m.inside_lo && t <= m.inside_hi ? sampler_.sample_inside(x, y, z) : sampler_.sample(x, y, z);
}

// Samples at t = k * step + phase (k integer): the same positions with or without skipping.
// phase starts at 0 and is reset at each transparent -> opaque transition (surface
// refinement), so the samples through a thin wall do not depend on where the fixed grid
// happens to fall (which would draw wood-grain rings on the wall).

// Leaps and steps over transparent cells from m.k, and samples the positions between them,
// up to the first sample at or above first_opaque_hu (m.k, at p, with its value), or, near the
// scan's border, up to the next position to sample (p.hu NaN). A sample below it is
// transparent (the table is not looked up for it, so it is never composited) and is only
// remembered for the surface refinement. False at the ray's end (m.done set).
// kLeapingAndSkipping: leaping_ and skipping_cells_ are known to be on (the usual frame), so
// the loop does not test them at every position.
template <bool kLeapingAndSkipping>
[[gnu::always_inline]] inline bool RayCaster::next_opaque_sample(RayMarch& m, SamplePosition& p) const {
  const bool leaping = kLeapingAndSkipping || leaping_, skipping = kLeapingAndSkipping || skipping_cells_;
  // The loop keeps its state in locals (registers): most positions of a ray end here, and
  // most of its samples too (about 60% of them lie in air, in the cells along the wall).
  const float step = static_cast<float>(step_mm_);
  int64_t k = m.k, next_leap_check = m.next_leap_check, next_cell_check = m.next_cell_check;
  const int64_t k_end = m.k_end;
  const float ex = m.ex, ey = m.ey, ez = m.ez, dx = m.dx, dy = m.dy, dz = m.dz, phase = m.phase, end_t = m.end_t;
  const float inside_lo = m.inside_lo, inside_hi = m.inside_hi;
  const float foh = first_opaque_hu_;
  // EmptySpaceMap::scan_address(), its parts in locals.
  const int64_t *address_x = nullptr, *address_y = nullptr, *address_z = nullptr;
  int64_t outside_address = 0;
  const uint8_t* leap_quanta = nullptr;
  const uint64_t* neighbourhood_bits = nullptr;
  if (space_) {
    address_x = space_->scan_brick_address[0].data();
    address_y = space_->scan_brick_address[1].data();
    address_z = space_->scan_brick_address[2].data();
    outside_address = space_->outside_address;
    leap_quanta = space_->leap_quanta.data();
    neighbourhood_bits = space_->transparent_neighbourhoods.data();
  }
  float t = 0, px = 0, py = 0, pz = 0, hu = std::numeric_limits<float>::quiet_NaN();
  // What take_sample() needs of the sample at k - 1 (RayMarch::prev_hu ..).
  float prev_hu = m.prev_hu;
  bool prev_known = m.prev_known, prev_transparent = m.prev_transparent;
  int64_t leaps = 0, skipped = 0, samples = 0;
  bool sample_here = false;
  while (k <= k_end) {
    t = static_cast<float>(k) * step + phase;
    if (t > end_t) break;
    px = ex + dx * t;
    py = ey + dy * t;
    pz = ez + dz * t;
    if (leaping || skipping) {
      if (leaping && k >= next_leap_check) {
        // Nearest voxel (positions are >= -0.5, so truncation rounds).
        const int64_t address = std::min(address_x[static_cast<int64_t>(px + 0.5f)] +
                                             address_y[static_cast<int64_t>(py + 0.5f)] +
                                             address_z[static_cast<int64_t>(pz + 0.5f)],
                                         outside_address);
        const int32_t n = leap_steps_[leap_quanta[address]];
        if (n > 0) {
          k += n;
          ++leaps;
          prev_known = false;
          prev_transparent = true;
          continue;
        }
        // Too near the wall to leap: look again a few steps on (kRayLeapRecheckSteps).
        next_leap_check = k + kRayLeapRecheckSteps;
      }
      if (skipping && k >= next_cell_check) {
        // The cell the sampler will interpolate in: it truncates the same floats. (A position
        // less than half a voxel before the first voxel is in cell 0 too: the clamping sampler
        // takes it on the cell's face.) It is stepped over only when its 26 neighbours are
        // transparent too: in the shell of cells along the wall, transparent and not in short
        // runs, the outcome of a test at each position is mispredicted at the end of every run
        // and costs more than the sample it saves (3% of the benchmark frames, both scenes).
        const int64_t i = static_cast<int64_t>(px), j = static_cast<int64_t>(py), kk = static_cast<int64_t>(pz);
        const int64_t address = std::min(address_x[i] + address_y[j] + address_z[kk], outside_address);
        const uint64_t word = neighbourhood_bits[address >> 6];
        if (word == ~uint64_t{0}) {
          // The whole 4 x 4 x 4 brick is transparent, and its neighbours (e.g. lung air outside
          // an airway): the ray stays in it (a box) until it first crosses a face, so every
          // position at least a step short of that crossing is skipped (a step is thousands of
          // times the rounding of t).
          const int64_t bx = box_min_[0], by = box_min_[1], bz = box_min_[2];
          const float face_x = static_cast<float>(bx + ((i - bx) & ~int64_t{3})) + (dx > 0 ? 4.0f : 0.0f);
          const float face_y = static_cast<float>(by + ((j - by) & ~int64_t{3})) + (dy > 0 ? 4.0f : 0.0f);
          const float face_z = static_cast<float>(bz + ((kk - bz) & ~int64_t{3})) + (dz > 0 ? 4.0f : 0.0f);
          float exit_t = end_t;
          if (dx != 0) exit_t = std::min(exit_t, t + (face_x - px) / dx);
          if (dy != 0) exit_t = std::min(exit_t, t + (face_y - py) / dy);
          if (dz != 0) exit_t = std::min(exit_t, t + (face_z - pz) / dz);
          const int64_t k_exit = static_cast<int64_t>((exit_t - phase) / step) - 1;
          const int64_t n = std::max<int64_t>(1, k_exit - k + 1);
          k += n;
          skipped += n;
          prev_known = false;
          prev_transparent = true;
          continue;
        }
        if ((word >> (address & 63)) & 1u) {
          ++k;
          ++skipped;
          prev_known = false;
          prev_transparent = true;
          continue;
        }
        // In the shell: sample on, and look again a few steps on (kRayCellRecheckSteps).
        next_cell_check = k + kRayCellRecheckSteps;
      }
    }
    // Near the scan's border the sample is left to take_sample(): the clamping sampler is a
    // call, around which this loop would have to keep its state in memory.
    if (!(t >= inside_lo && t <= inside_hi)) {
      sample_here = true;
      break;
    }
    hu = sampler_.sample_inside(px, py, pz);
    ++samples;
    if (hu >= foh) {
      sample_here = true;
      break;
    }
    prev_hu = hu;
    prev_known = true;
    prev_transparent = true;
    ++k;
  }
  m.k = k;
  m.next_leap_check = next_leap_check;
  m.next_cell_check = next_cell_check;
  m.prev_hu = prev_hu;
  m.prev_known = prev_known;
  m.prev_transparent = prev_transparent;
  m.leaps += leaps;
  m.skipped += skipped;
  m.samples += samples;
  if (!sample_here) {
    m.done = true;
    return false;
  }
  p = {t, px, py, pz, hu};
  return true;
}

// The sample at m.k (position p, at or above first_opaque_hu), with the surface refinement,
// shading and compositing it may need. True when it ends the step: it refined the surface,
// composited, or ended the ray.
[[gnu::always_inline]] inline bool RayCaster::take_sample(RayMarch& m, const SamplePosition& p) const {
  const float step = static_cast<float>(step_mm_);
  const float t = p.t, px = p.x, py = p.y, pz = p.z;
  const float foh = first_opaque_hu_;
  const bool inside = t >= m.inside_lo && t <= m.inside_hi;
  float hu = p.hu;
  if (std::isnan(hu)) {  // near the scan's border: not sampled yet
    hu = sampler_.sample(px, py, pz);
    ++m.samples;
    if (!(hu >= foh)) {  // transparent (as in next_opaque_sample, NaN is)
      m.prev_hu = hu;
      m.prev_known = true;
      m.prev_transparent = true;
      ++m.k;
      return false;
    }
  }
  if (refine_ && m.prev_transparent && m.k > 0) {
    // Entering the opaque range: find the crossing of first_opaque_hu between the previous
    // sample and this one, and restart the sample grid half a step past it.
    const float ta = static_cast<float>(m.k - 1) * step + m.phase;  // as the sample at k - 1 was placed
    // A previous position that was leapt or stepped over lies below first_opaque_hu.
    float hu_a = m.prev_known ? m.prev_hu : foh - 1;
    if (hu_a < foh && ta >= m.t0) {
      if (!m.prev_known) {
        hu_a = sample_at(m, ta);
        ++m.samples;
      }
      // Regula falsi with the Illinois correction (kRefineEvaluations above).
      float lo = ta, hi = t, f_lo = hu_a - foh, f_hi = hu - foh;
      int side = 0;
      for (int it = 0; it < kRefineEvaluations; ++it) {
        const float denom = f_hi - f_lo;
        float mid = denom > 0 ? hi - f_hi * (hi - lo) / denom : 0.5f * (lo + hi);
        mid = std::min(std::max(mid, lo), hi);
        const float f_mid = sample_at(m, mid) - foh;
        if (f_mid >= 0) {
          hi = mid;
          f_hi = f_mid;
          if (side == -1) f_lo *= 0.5f;
          side = -1;
        } else {
          lo = mid;
          f_lo = f_mid;
          if (side == 1) f_hi *= 0.5f;
          side = 1;
        }
      }
      m.samples += kRefineEvaluations;
      const float denom = f_hi - f_lo;
      const float crossing = denom > 0 ? hi - f_hi * (hi - lo) / denom : 0.5f * (lo + hi);
      const float t_new = std::min(std::max(crossing, lo), hi) + 0.5f * step;
      m.phase = t_new - static_cast<float>(m.k) * step;
      m.k_end = static_cast<int64_t>(std::floor((m.t1 - m.phase) / step_mm_));
      m.prev_transparent = false;
      return true;  // sample at k with the new phase (t_new)
    }
  }
  m.prev_hu = hu;
  m.prev_known = true;
  m.prev_transparent = true;
  float tt = (hu - table_hu_min_) * table_scale_;
  tt = tt < 0 ? 0 : (tt > TransferFunction::kTableSize - 1 ? TransferFunction::kTableSize - 1 : tt);
  // (Through a signed integer: float to unsigned 64-bit is a sequence of instructions.)
  const auto& e = table_[static_cast<size_t>(static_cast<int64_t>(tt + 0.5f))];
  const float alpha = e[3];
  if (alpha > 0) {
    m.prev_transparent = false;
    float cr = e[0], cg = e[1], cb = e[2];
    if (options_.shading) {
      const bool shaded_before = m.shade_t > -std::numeric_limits<float>::infinity();
      if (!(shaded_before && t - m.shade_t < shade_reuse_mm_)) {
        // (Otherwise reuse the shading computed less than a voxel back along this ray: the
        // wall's normal hardly turns within a voxel.)
        m.shade_t = t;
        const Vec3 grad_ijk =
            inside ? sampler_.central_gradient_inside(px, py, pz) : sampler_.central_gradient(px, py, pz);
        const Vec3 grad = xf_.gradient_to_mm(grad_ijk);  // 2x HU/mm
        const float gx = static_cast<float>(grad.x), gy = static_cast<float>(grad.y), gz = static_cast<float>(grad.z);
        const float gn = std::sqrt(gx * gx + gy * gy + gz * gz);
        // Shaded in proportion to how much of a surface the sample is on: fully at an
        // interface, hardly in homogeneous tissue, whose gradient is noise and whose random
        // normals would otherwise speckle a translucent view.
        const float surface = std::min(1.0f, 0.5f * gn * inverse_surface_gradient_);
        const float unshaded = material_.ambient + material_.diffuse;
        m.lit = unshaded;
        m.spec = 0;
        if (surface > 0) {
          // Headlight: the light comes along the view ray.
          const float ndotl = std::min(1.0f, std::abs(gx * m.view_x + gy * m.view_y + gz * m.view_z) / gn);
          m.lit = unshaded + surface * (material_.ambient + material_.diffuse * ndotl - unshaded);
          m.spec = surface * specular_table_[static_cast<int64_t>(ndotl * (kSpecularTable - 1) + 0.5f)];
        }
      }
      cr = cr * m.lit + m.spec;
      cg = cg * m.lit + m.spec;
      cb = cb * m.lit + m.spec;
    }
    const float w = (1 - m.a) * alpha;
    m.r += w * cr;
    m.g += w * cg;
    m.b += w * cb;
    m.a += w;
    if (!std::isfinite(m.first_contribution_mm)) m.first_contribution_mm = t;
    if (m.a >= hit_alpha_ && !std::isfinite(m.depth_mm)) m.depth_mm = t;
    if (m.a >= stop_alpha_) {
      m.terminated = true;
      m.done = true;
      return true;
    }
    ++m.k;
    return true;
  }
  ++m.k;
  return false;
}

// One step of the ray: up to its next sample that refines the surface or composites (the
// transparent samples before it do not end the step), or to its end (m.done set).
[[gnu::always_inline]] inline void RayCaster::step(RayMarch& m) const {
  SamplePosition p;
  if (leaping_ && skipping_cells_) {
    while (next_opaque_sample<true>(m, p) && !take_sample(m, p)) {
    }
  } else {
    while (next_opaque_sample<false>(m, p) && !take_sample(m, p)) {
    }
  }
}

void RayCaster::finish(const RayMarch& m, RayResult& out, RenderStats& stats) const {
  out.r = m.r;
  out.g = m.g;
  out.b = m.b;
  out.a = m.a;
  out.depth_mm = m.depth_mm;
  out.first_contribution_mm = m.first_contribution_mm;
  stats.samples += m.samples;
  stats.leaps += m.leaps;
  stats.skipped += m.skipped;
  stats.terminated += m.terminated ? 1 : 0;
}

SKELNAV_FMA_CLONE
void RayCaster::cast_many(std::span<const Vec3> dirs_mm, std::span<const int64_t> k_starts, std::span<RayResult> out,
                          RenderStats& stats) const {
  constexpr int kLanes = 2;
  RayMarch lane[kLanes];
  int ray_of[kLanes];
  size_t next = 0;
  int active = 0;
  // Fills lane l with the next ray that has anything to march (rays that miss the scan are done at once).
  auto fill = [&](int l) {
    while (next < dirs_mm.size()) {
      const size_t r = next++;
      ++stats.rays;
      if (begin(lane[l], dirs_mm[r], k_starts[r])) {
        ray_of[l] = static_cast<int>(r);
        return true;
      }
      finish(lane[l], out[r], stats);
    }
    return false;
  };
  for (int l = 0; l < kLanes; ++l) {
    if (fill(l)) {
      ++active;
    } else {
      ray_of[l] = -1;
    }
  }
  while (active > 0) {
    for (int l = 0; l < kLanes; ++l) {
      if (ray_of[l] < 0) continue;
      step(lane[l]);
      if (!lane[l].done) continue;
      finish(lane[l], out[static_cast<size_t>(ray_of[l])], stats);
      if (!fill(l)) {
        ray_of[l] = -1;
        --active;
      }
    }
  }
}

RayResult RayCaster::cast(const Vec3& dir_mm, RenderStats& stats, int64_t k_start) const {
  RayResult out;
  cast_many({&dir_mm, 1}, {&k_start, 1}, {&out, 1}, stats);
  return out;
}

}  // namespace skelnav::detail
