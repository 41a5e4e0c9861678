#pragma once
// Internals of the ray caster shared by render_frame.cpp, overview.cpp and coverage.cpp.
// Not part of the public interface.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <optional>
#include <vector>

#include "skelnav/render/empty_space.hpp"
#include "skelnav/render/render_frame.hpp"

namespace skelnav::detail {

/// Orthonormal camera frame; screen x to the right, y down; rays through pixel coordinates.
struct CameraBasis {
  Vec3 eye_mm, view, right, down;
  double tan_half_v = 1, tan_half_h = 1;
  int width = 1, height = 1;
  Vec3 ray(double x_px, double y_px) const {  // unit, mm (inline: one per traced pixel)
    // (Multiplications by per-frame scales and the norm's reciprocal: a divider's worth of
    // time less per ray than dividing by the size and the norm.)
    const double sx = x_px * x_scale - tan_half_h, sy = y_px * y_scale - tan_half_v;
    const Vec3 d = view + right * sx + down * sy;
    return d * (1.0 / norm(d));
  }
  double x_scale = 2, y_scale = 2;  // 2 tan_half_h / width, 2 tan_half_v / height
  std::optional<ProjectedPoint> project(const Vec3& xyz_mm) const;
};
CameraBasis make_camera_basis(const CameraPose& pose, int width, int height);

/// Affine map physical (mm) -> continuous scan index, and index gradients -> mm gradients.
struct IndexTransform {
  std::array<double, 9> mm_to_ijk{};
  std::array<double, 9> grad_ijk_to_mm{};
  Vec3 origin_mm;
  // (Inline: used per ray and per shaded sample.)
  Vec3 point(const Vec3& x_mm) const { return vector(x_mm - origin_mm); }
  Vec3 vector(const Vec3& d) const {
    return {mm_to_ijk[0] * d.x + mm_to_ijk[1] * d.y + mm_to_ijk[2] * d.z,
            mm_to_ijk[3] * d.x + mm_to_ijk[4] * d.y + mm_to_ijk[5] * d.z,
            mm_to_ijk[6] * d.x + mm_to_ijk[7] * d.y + mm_to_ijk[8] * d.z};
  }
  Vec3 gradient_to_mm(const Vec3& g) const {
    return {grad_ijk_to_mm[0] * g.x + grad_ijk_to_mm[1] * g.y + grad_ijk_to_mm[2] * g.z,
            grad_ijk_to_mm[3] * g.x + grad_ijk_to_mm[4] * g.y + grad_ijk_to_mm[5] * g.z,
            grad_ijk_to_mm[6] * g.x + grad_ijk_to_mm[7] * g.y + grad_ijk_to_mm[8] * g.z};
  }
};
IndexTransform make_index_transform(const Geometry& g);

/// Slab clipping of o + t d to [lo, hi]; narrows [t0, t1]; false when empty. (Inline: every ray
/// is clipped to three boxes.)
inline bool clip_ray_to_box(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi, double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-300) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

/// clip_ray_to_box() given 1 / d (infinite where d is 0): no division, but rounded up to an ulp
/// differently; for boxes whose bounds are not exact anyway.
inline bool clip_ray_to_box_by_reciprocal(const Vec3& o, const Vec3& inverse_d, const Vec3& lo, const Vec3& hi,
                                          double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (std::isinf(inverse_d[a])) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) * inverse_d[a], tb = (hi[a] - o[a]) * inverse_d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

/// Trilinear sampling of a float volume at a continuous index, clamped to the grid.
struct ScanSampler {
  const float* voxels = nullptr;
  int64_t nx = 0, ny = 0, nz = 0, nxy = 0;
  float max_x = 0, max_y = 0, max_z = 0;
  float sample(float x, float y, float z) const;
  float sample_clamped(float x, float y, float z) const;  // any position; sample() calls it at the border
  /// sample() where 0 <= x < max_x (and y, z) is known: no test, no clamping, the same value.
  float sample_inside(float x, float y, float z) const;
  /// (sample(x + 1) - sample(x - 1), ... y, ... z): the central-difference gradient in index units, x2.
  Vec3 central_gradient(float x, float y, float z) const;
  /// central_gradient() where 1 <= x < max_x - 1 (and y, z) is known.
  Vec3 central_gradient_inside(float x, float y, float z) const;
};
ScanSampler make_sampler(const ScalarVolume& scan);

struct RayResult {
  double r = 0, g = 0, b = 0, a = 0;  // premultiplied colour and opacity
  float depth_mm = 0;                 // hit distance, +inf for none
  float first_contribution_mm = 0;    // distance of the first sample with any opacity, +inf for none
};

/// One ray between two of its sample positions (ray_caster.cpp).
struct RayMarch {
  float ex = 0, ey = 0, ez = 0;              // eye (scan index)
  float dx = 0, dy = 0, dz = 0;              // direction (index units per mm)
  float view_x = 0, view_y = 0, view_z = 0;  // direction (unit, mm): the headlight
  float t0 = 0, end_t = 0;                   // ray segment inside the scan (mm)
  double t1 = 0;
  // Where the sampler needs no index test (mm along the ray; empty when lo > hi): positions
  // inside the scan at least a voxel from its border (sampler and gradient).
  float inside_lo = 1, inside_hi = 0;
  int64_t k = 0, k_end = 0, next_leap_check = 0, next_cell_check = 0;  // sample index: t = k * step + phase
  float phase = 0;
  float shade_t = -std::numeric_limits<float>::infinity(), lit = 1, spec = 0;  // last shading computed
  float prev_hu = 0;
  bool prev_transparent = true;  // the sample at k - 1 was empty (or skipped as empty)
  bool prev_known = false;       // prev_hu holds the value at k - 1
  bool done = false, terminated = false;
  float r = 0, g = 0, b = 0, a = 0;  // premultiplied colour and opacity so far
  float depth_mm = std::numeric_limits<float>::infinity();
  float first_contribution_mm = std::numeric_limits<float>::infinity();
  int64_t samples = 0, leaps = 0, skipped = 0;
};

/// Casts the rays of one frame (ray_caster.cpp). empty_space: what may be skipped (nullptr or
/// options.space_leaping off: nothing; its transparent cells are used only when they were
/// built for options.transfer's first opaque HU). Thread safe: cast() is const.
class RayCaster {
 public:
  RayCaster(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options, int width, int height,
            double step_factor, const EmptySpaceMap* empty_space);
  /// The ray from the eye along dir_mm (unit, mm), starting at sample k_start (the samples
  /// before it known to be transparent, e.g. from bundle_start).
  RayResult cast(const Vec3& dir_mm, RenderStats& stats, int64_t k_start = 0) const;
  /// cast() for every direction (out[i] for dirs_mm[i], from k_starts[i]), several rays in flight at a time.
  void cast_many(std::span<const Vec3> dirs_mm, std::span<const int64_t> k_starts, std::span<RayResult> out,
                 RenderStats& stats) const;
  /// A sample index every ray within `spread` (|dir - axis_dir_mm|, unit vectors) of the axis
  /// may start from: DFB leaps along the axis from sample k_from (already safe for all of
  /// them, e.g. a larger bundle's start), shrunk so that they are safe for all of them.
  /// 0 without leaping or with the camera outside the scan.
  int64_t bundle_start(const Vec3& axis_dir_mm, double spread, int64_t k_from, RenderStats& stats) const;
  /// A sample index for a ray between traced neighbours whose first contributions lie at
  /// `nearest_first_mm` or beyond: that distance less a margin (adaptive refinement only; it
  /// assumes, as filling does, that nothing lies nearer between neighbouring rays).
  int64_t start_near(float nearest_first_mm) const;
  const CameraBasis& basis() const { return basis_; }
  double step_mm() const { return step_mm_; }

 private:
  bool begin(RayMarch& m, const Vec3& dir_mm, int64_t k_start) const;  // false: nothing to march
  struct SamplePosition {
    float t, x, y, z;  // mm along the ray; scan index
    float hu;          // the scan's value there (NaN: not sampled yet)
  };
  template <bool kLeapingAndSkipping>
  bool next_opaque_sample(RayMarch& m, SamplePosition& p) const;
  bool take_sample(RayMarch& m, const SamplePosition& p) const;
  void step(RayMarch& m) const;
  void finish(const RayMarch& m, RayResult& out, RenderStats& stats) const;
  float sample_at(const RayMarch& m, float t) const;

  const RenderOptions& options_;
  CameraBasis basis_;
  IndexTransform xf_;
  ScanSampler sampler_;
  double step_mm_ = 1, max_t_ = 0, leap_margin_mm_ = 0, neighbour_margin_mm_ = 0;
  float shade_reuse_mm_ = 1;
  Vec3 eye_ijk_, lo_, hi_;
  Vec3 inside_lo_, inside_hi_;  // the box of RayMarch::inside_lo.. (scan index)
  std::vector<std::array<float, 4>> table_;
  float table_hu_min_ = 0, table_scale_ = 1, first_opaque_hu_ = 0, hit_alpha_ = 0.5f, stop_alpha_ = 0.98f;
  bool refine_ = false;
  const EmptySpaceMap* space_ = nullptr;
  Index3 box_min_{0, 0, 0}, box_dims_{0, 0, 0};
  bool leaping_ = false, skipping_cells_ = false;
  double max_index_per_mm_ = 0;  // the largest change of a scan index per mm of movement
  std::array<int32_t, 256> leap_steps_{};  // whole steps a leap may take, per leap_quanta value
  PhongMaterial material_;
  float inverse_surface_gradient_ = 0;  // 1 / material_.surface_gradient_hu_mm
  static constexpr int kSpecularTable = TransferFunction::kSpecularTableSize;
  const float* specular_table_ = nullptr;  // options_.transfer's
};

/// Draws a 3-D polyline as splatted disks, depth tested against fb.depth_mm; where hidden, it is
/// blended into the pixel with weight hidden_blend (0: not drawn). Parts nearer than near_mm
/// (along the view) are clipped off.
void draw_polyline_depth_tested(FrameBuffers& fb, const CameraBasis& basis, const std::vector<Vec3>& points,
                                double width_px, Rgba8 colour, double hidden_blend, double near_mm = 0.5);

}  // namespace skelnav::detail
