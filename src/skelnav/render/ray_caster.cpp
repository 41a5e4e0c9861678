// One endoluminal ray (see render_frame.hpp for the contract, empty_space.hpp for what may be
// skipped). The inner loop works in float: index coordinates stay below 2^15, where float
// keeps 1e-3 voxel, and positions are computed from the same formula with or without
// skipping, so skipping never moves a sample.
//   1. Trilinear sampler
//   2. Per-frame set-up: opacity-corrected table, leap table, light
//   3. A bundle of rays: a common start for neighbouring rays
//   4. The ray: leap, skip transparent cells, sample, refine the surface, shade, composite

#include <algorithm>
#include <cmath>
#include <limits>

#include "skelnav/render/render_internal.hpp"

namespace skelnav::detail {

// ---- 1. Trilinear sampler ------------------------------------------------------------------

float ScanSampler::sample(float x, float y, float z) const {
  if (!(x >= 0 && y >= 0 && z >= 0 && x < max_x && y < max_y && z < max_z)) return sample_clamped(x, y, z);
  // Inside the grid (the usual case): the cell's 8 corners exist, no clamping.
  const int64_t i = static_cast<int32_t>(x), j = static_cast<int32_t>(y), k = static_cast<int32_t>(z);
  const float fx = x - static_cast<float>(i), fy = y - static_cast<float>(j), fz = z - static_cast<float>(k);
  const float* p = voxels + i + nx * j + nxy * k;
  const float c00 = p[0] + fx * (p[1] - p[0]);
  const float c10 = p[nx] + fx * (p[nx + 1] - p[nx]);
  const float c01 = p[nxy] + fx * (p[nxy + 1] - p[nxy]);
  const float c11 = p[nxy + nx] + fx * (p[nxy + nx + 1] - p[nxy + nx]);
  const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

float ScanSampler::sample_clamped(float x, float y, float z) const {
  x = std::min(std::max(x, 0.0f), max_x);
  y = std::min(std::max(y, 0.0f), max_y);
  z = std::min(std::max(z, 0.0f), max_z);
  const int64_t i = static_cast<int64_t>(x), j = static_cast<int64_t>(y), k = static_cast<int64_t>(z);
  const float fx = x - static_cast<float>(i), fy = y - static_cast<float>(j), fz = z - static_cast<float>(k);
  const int64_t di = i + 1 < nx ? 1 : 0, dj = j + 1 < ny ? nx : 0, dk = k + 1 < nz ? nxy : 0;
  const float* p = voxels + i + nx * j + nxy * k;
  const float c00 = p[0] + fx * (p[di] - p[0]);
  const float c10 = p[dj] + fx * (p[dj + di] - p[dj]);
  const float c01 = p[dk] + fx * (p[dk + di] - p[dk]);
  const float c11 = p[dk + dj] + fx * (p[dk + dj + di] - p[dk + dj]);
  const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

Vec3 ScanSampler::central_gradient(float x, float y, float z) const {
  if (!(x >= 1 && y >= 1 && z >= 1 && x < max_x - 1 && y < max_y - 1 && z < max_z - 1)) {
    return {sample(x + 1, y, z) - sample(x - 1, y, z), sample(x, y + 1, z) - sample(x, y - 1, z),
            sample(x, y, z + 1) - sample(x, y, z - 1)};
  }
  // Away from the border the six samples share their cell offsets and weights.
  const int64_t i = static_cast<int64_t>(x), j = static_cast<int64_t>(y), k = static_cast<int64_t>(z);
  const float fx = x - static_cast<float>(i), fy = y - static_cast<float>(j), fz = z - static_cast<float>(k);
  const float* base = voxels + i + nx * j + nxy * k;
  auto at = [&](const float* p) {
    const float c00 = p[0] + fx * (p[1] - p[0]);
    const float c10 = p[nx] + fx * (p[nx + 1] - p[nx]);
    const float c01 = p[nxy] + fx * (p[nxy + 1] - p[nxy]);
    const float c11 = p[nxy + nx] + fx * (p[nxy + nx + 1] - p[nxy + nx]);
    const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
  };
  return {at(base + 1) - at(base - 1), at(base + nx) - at(base - nx), at(base + nxy) - at(base - nxy)};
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
  eye_ijk_ = xf_.point(basis_.eye_mm);
  // Opacity corrected for the step: alpha = 1 - (1 - opacity)^(step / unit distance).
  const TransferFunction& tf = options.transfer;
  table_.resize(tf.table.size());
  const double exponent = step_mm_ / tf.unit_distance_mm;
  for (size_t i = 0; i < tf.table.size(); ++i) {
    const auto& e = tf.table[i];
    const double a = e[3] >= 1 ? 1.0 : 1.0 - std::pow(1.0 - e[3], exponent);
    table_[i] = {e[0], e[1], e[2], static_cast<float>(a)};
  }
  table_hu_min_ = tf.hu_min;
  table_scale_ = tf.table_scale;
  first_opaque_hu_ = tf.first_opaque_hu;
  max_t_ = options.max_distance_mm > 0 ? options.max_distance_mm : std::numeric_limits<double>::infinity();
  lo_ = {-0.5, -0.5, -0.5};
  hi_ = {g.dims[0] - 0.5, g.dims[1] - 0.5, g.dims[2] - 0.5};
  // What may be skipped. A leap from a sample whose nearest voxel has DFB d may go d minus
  // 1.5 voxel diagonals (half a diagonal to that voxel, one for the trilinear cell at the
  // far end), plus a hair for float rounding, rounded down to whole steps.
  if (empty_space && options.space_leaping) {
    space_ = empty_space;
    box_min_ = space_->box_min_ijk;
    box_dims_ = space_->box_dims;
    if (space_->has_leaps()) {
      leap_margin_mm_ = (options.leap_margin_mm > 0 ? options.leap_margin_mm : 1.5 * norm(g.spacing_mm)) +
                        1e-3 * min_spacing;
      for (int q = 0; q < 256; ++q) {
        const double leap_mm = q * space_->quantum_mm - leap_margin_mm_;
        leap_steps_[static_cast<size_t>(q)] = leap_mm >= step_mm_ ? static_cast<int32_t>(leap_mm / step_mm_) : 0;
      }
      leaping_ = leap_steps_[255] > 0;
    }
    skipping_cells_ = space_->has_transparent_cells() && space_->first_opaque_hu == tf.first_opaque_hu;
  }
  // Light and material; specular * (n.l)^shininess tabulated over n.l in [0, 1].
  material_ = tf.material;
  specular_table_.resize(kSpecularTable);
  for (int i = 0; i < kSpecularTable; ++i)
    specular_table_[static_cast<size_t>(i)] = static_cast<float>(
        material_.specular * std::pow(static_cast<double>(i) / (kSpecularTable - 1), static_cast<double>(material_.shininess)));
}

// ---- 3. A bundle of rays ------------------------------------------------------------------

// Leaps along the bundle's axis ray a from sample k on. Every ray r of the bundle is within
// spread * t of a at distance t (|r - a| <= spread for unit directions), so from an axis point
// p(t) whose nearest voxel v has DFB at least D, a leap of L keeps every r(t') for t' in
// [t, t + L] within (t + L) * spread + L + 0.5 diagonal of v, and its trilinear cell within
// one diagonal more: all region voxels when (t + L) * spread + L <= D - margin.
int64_t RayCaster::bundle_start(const Vec3& axis_dir_mm, double spread, RenderStats& stats) const {
  if (!leaping_) return 0;
  const Vec3 d = xf_.vector(axis_dir_mm);
  double t0 = 0, t1 = max_t_;
  if (!clip_ray_to_box(eye_ijk_, d, lo_, hi_, t0, t1) || t0 > 0) return 0;  // only from a camera inside the scan
  int64_t k = 0, leaps = 0;
  while (true) {
    const double t = static_cast<double>(k) * step_mm_;
    const Vec3 q = eye_ijk_ + d * t - to_vec3(box_min_);
    const int64_t i = static_cast<int64_t>(std::floor(q.x + 0.5)), j = static_cast<int64_t>(std::floor(q.y + 0.5)),
                  kk = static_cast<int64_t>(std::floor(q.z + 0.5));
    if (i < 0 || j < 0 || kk < 0 || i >= box_dims_[0] || j >= box_dims_[1] || kk >= box_dims_[2]) break;
    const double dfb_lower_mm = space_->leap_at(i, j, kk) * space_->quantum_mm;
    const double leap_mm = (dfb_lower_mm - leap_margin_mm_ - t * spread) / (1 + spread);
    if (leap_mm < step_mm_) break;
    k += static_cast<int64_t>(leap_mm / step_mm_);
    ++leaps;
  }
  stats.leaps += leaps;
  return k;
}

constexpr int64_t kLeapRecheckSteps = 2;
constexpr int kRefineEvaluations = 2;

// ---- 4. The ray ----------------------------------------------------------------------------

RayResult RayCaster::cast(const Vec3& dir_mm, RenderStats& stats, int64_t k_start) const {
  RayResult out;
  out.depth_mm = std::numeric_limits<float>::infinity();
  const Vec3 d = xf_.vector(dir_mm);  // index units per mm along the ray
  double t0 = 0, t1 = max_t_;
  ++stats.rays;
  if (!clip_ray_to_box(eye_ijk_, d, lo_, hi_, t0, t1)) return out;
  const float ex = static_cast<float>(eye_ijk_.x), ey = static_cast<float>(eye_ijk_.y),
              ez = static_cast<float>(eye_ijk_.z);
  const float dx = static_cast<float>(d.x), dy = static_cast<float>(d.y), dz = static_cast<float>(d.z);
  const float view_x = static_cast<float>(dir_mm.x), view_y = static_cast<float>(dir_mm.y),
              view_z = static_cast<float>(dir_mm.z);
  const float step = static_cast<float>(step_mm_);
  const float end_t = static_cast<float>(t1);
  const float hit_alpha = static_cast<float>(options_.hit_alpha);
  const float stop_alpha = static_cast<float>(options_.early_termination_alpha);
  const bool shading = options_.shading;
  const float foh = first_opaque_hu_;
  const bool refine = std::isfinite(foh);
  const int64_t bnx = box_dims_[0], bny = box_dims_[1], bnz = box_dims_[2];
  const float bx0 = static_cast<float>(box_min_[0]), by0 = static_cast<float>(box_min_[1]),
              bz0 = static_cast<float>(box_min_[2]);
  int64_t samples = 0, leaps = 0, skipped = 0;
  float r = 0, g = 0, b = 0, a = 0;
  // Samples at t = k * step + phase (k integer): the same positions with or without skipping.
  // phase starts at 0 and is reset at each transparent -> opaque transition (surface
  // refinement below), so the samples through a thin wall do not depend on where the fixed
  // grid happens to fall (which would draw wood-grain rings on the wall).
  float phase = 0;
  float shade_t = -std::numeric_limits<float>::infinity(), lit = 1, spec = 0;  // last shading computed
  int64_t k = std::max(k_start, static_cast<int64_t>(std::ceil(t0 / step_mm_)));
  int64_t k_end = static_cast<int64_t>(std::floor(t1 / step_mm_));
  bool prev_transparent = true;  // the sample at k - 1 was empty (or skipped as empty)
  bool prev_known = false;       // prev_hu holds the value at k - 1
  float prev_hu = 0;
  int64_t next_leap_check = 0;
  auto at = [&](float t) { return sampler_.sample(ex + dx * t, ey + dy * t, ez + dz * t); };
  while (k <= k_end) {
    const float t = static_cast<float>(k) * step + phase;
    if (t > end_t) break;
    const float px = ex + dx * t, py = ey + dy * t, pz = ez + dz * t;
    if (space_) {
      // Box coordinates shifted by one so that truncation is floor for positions >= -1.
      const float qx = px - bx0 + 1.0f, qy = py - by0 + 1.0f, qz = pz - bz0 + 1.0f;
      if (leaping_ && k >= next_leap_check) {
        // Nearest voxel (truncation rounds for q >= -0.5; below, the index is off the box).
        const int64_t i = static_cast<int64_t>(qx + 0.5f) - 1, j = static_cast<int64_t>(qy + 0.5f) - 1,
                      kk = static_cast<int64_t>(qz + 0.5f) - 1;
        if (static_cast<uint64_t>(i) < static_cast<uint64_t>(bnx) && static_cast<uint64_t>(j) < static_cast<uint64_t>(bny) &&
            static_cast<uint64_t>(kk) < static_cast<uint64_t>(bnz)) {
          const int32_t n = leap_steps_[space_->leap_at(i, j, kk)];
          if (n > 0) {
            k += n;
            ++leaps;
            prev_known = false;
            prev_transparent = true;
            continue;
          }
        }
        // Too near the wall to leap: the DFB grows by at most a step per step, so look again
        // only a few steps on (leaps are optional; this only saves lookups).
        next_leap_check = k + kLeapRecheckSteps;
      }
      if (skipping_cells_) {
        const int64_t i = static_cast<int64_t>(qx) - 1, j = static_cast<int64_t>(qy) - 1, kk = static_cast<int64_t>(qz) - 1;
        if (static_cast<uint64_t>(i) < static_cast<uint64_t>(bnx) && static_cast<uint64_t>(j) < static_cast<uint64_t>(bny) &&
            static_cast<uint64_t>(kk) < static_cast<uint64_t>(bnz) && space_->cell_transparent(i, j, kk)) {
          ++k;
          ++skipped;
          prev_known = false;
          prev_transparent = true;
          continue;
        }
      }
    }
    const float hu = sampler_.sample(px, py, pz);
    ++samples;
    if (refine && hu >= foh && prev_transparent && k > 0) {
      // Entering the opaque range: find the crossing of first_opaque_hu between the previous
      // sample and this one, and restart the sample grid half a step past it. A previous
      // position that was leapt or stepped over is known to lie below first_opaque_hu.
      const float ta = static_cast<float>(k - 1) * step + phase;  // as the sample at k - 1 was placed
      float hu_a = prev_known ? prev_hu : foh - 1;
      if (hu_a < foh && ta >= static_cast<float>(t0)) {
        if (!prev_known) {
          hu_a = at(ta);
          ++samples;
        }
        // Regula falsi with the Illinois correction: two evaluations reach about 1/50 of a
        // step on the smooth trilinear profile (bisection needs six).
        float lo = ta, hi = t, f_lo = hu_a - foh, f_hi = hu - foh;
        int side = 0;
        for (int it = 0; it < kRefineEvaluations; ++it) {
          const float denom = f_hi - f_lo;
          float mid = denom > 0 ? hi - f_hi * (hi - lo) / denom : 0.5f * (lo + hi);
          mid = std::min(std::max(mid, lo), hi);
          const float f_mid = at(mid) - foh;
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
        samples += kRefineEvaluations;
        const float denom = f_hi - f_lo;
        const float crossing = denom > 0 ? hi - f_hi * (hi - lo) / denom : 0.5f * (lo + hi);
        const float t_new = std::min(std::max(crossing, lo), hi) + 0.5f * step;
        phase = t_new - static_cast<float>(k) * step;
        k_end = static_cast<int64_t>(std::floor((t1 - phase) / step_mm_));
        prev_transparent = false;
        continue;  // sample at k with the new phase (t_new)
      }
    }
    prev_hu = hu;
    prev_known = true;
    prev_transparent = true;
    if (hu >= foh) {
      float tt = (hu - table_hu_min_) * table_scale_;
      tt = tt < 0 ? 0 : (tt > TransferFunction::kTableSize - 1 ? TransferFunction::kTableSize - 1 : tt);
      const auto& e = table_[static_cast<size_t>(tt + 0.5f)];
      const float alpha = e[3];
      if (alpha > 0) {
        prev_transparent = false;
        float cr = e[0], cg = e[1], cb = e[2];
        const bool shaded_before = shade_t > -std::numeric_limits<float>::infinity();
        if (shading && !(shaded_before && (t - shade_t < shade_reuse_mm_ || (1 - a) * alpha < 0.02f))) {
          // (Otherwise reuse the shading computed less than a voxel back along this ray, or
          // skip it for a sample contributing under 2%: the wall's normal hardly turns within
          // a voxel.)
          shade_t = t;
          const Vec3 grad = xf_.gradient_to_mm(sampler_.central_gradient(px, py, pz));
          const float gx = static_cast<float>(grad.x), gy = static_cast<float>(grad.y), gz = static_cast<float>(grad.z);
          const float gn = std::sqrt(gx * gx + gy * gy + gz * gz);
          lit = material_.ambient + material_.diffuse;
          spec = 0;
          if (gn > 1e-6f) {
            // Headlight: the light comes along the view ray.
            const float ndotl = std::min(1.0f, std::abs(gx * view_x + gy * view_y + gz * view_z) / gn);
            lit = material_.ambient + material_.diffuse * ndotl;
            spec = specular_table_[static_cast<size_t>(ndotl * (kSpecularTable - 1) + 0.5f)];
          }
        }
        if (shading) {
          cr = cr * lit + spec;
          cg = cg * lit + spec;
          cb = cb * lit + spec;
        }
        const float w = (1 - a) * alpha;
        r += w * cr;
        g += w * cg;
        b += w * cb;
        a += w;
        if (a >= hit_alpha && !std::isfinite(out.depth_mm)) out.depth_mm = t;
        if (a >= stop_alpha) {
          ++stats.terminated;
          break;
        }
      }
    }
    ++k;
  }
  stats.samples += samples;
  stats.leaps += leaps;
  stats.skipped += skipped;
  out.r = r;
  out.g = g;
  out.b = b;
  out.a = a;
  return out;
}

}  // namespace skelnav::detail
