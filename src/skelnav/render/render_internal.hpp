#pragma once
// Internals of the ray caster shared by render_frame.cpp, overview.cpp and coverage.cpp.
// Not part of the public interface.

#include <array>
#include <optional>
#include <vector>

#include "skelnav/render/render_frame.hpp"

namespace skelnav::detail {

/// Orthonormal camera frame; screen x to the right, y down; rays through pixel coordinates.
struct CameraBasis {
  Vec3 eye_mm, view, right, down;
  double tan_half_v = 1, tan_half_h = 1;
  int width = 1, height = 1;
  Vec3 ray(double x_px, double y_px) const;
  std::optional<ProjectedPoint> project(const Vec3& xyz_mm) const;
};
CameraBasis make_camera_basis(const CameraPose& pose, int width, int height);

/// Affine map physical (mm) -> continuous scan index, and index gradients -> mm gradients.
struct IndexTransform {
  std::array<double, 9> mm_to_ijk{};
  std::array<double, 9> grad_ijk_to_mm{};
  Vec3 origin_mm;
  Vec3 point(const Vec3& x_mm) const;
  Vec3 vector(const Vec3& d_mm) const;
  Vec3 gradient_to_mm(const Vec3& g_ijk) const;
};
IndexTransform make_index_transform(const Geometry& g);

/// Slab clipping of o + t d to [lo, hi]; narrows [t0, t1]; false when empty.
bool clip_ray_to_box(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi, double& t0, double& t1);

/// Trilinear sampling of a float volume at a continuous index, clamped to the grid.
struct ScanSampler {
  const float* voxels = nullptr;
  int64_t nx = 0, ny = 0, nz = 0, nxy = 0;
  double max_x = 0, max_y = 0, max_z = 0;
  float sample(double x, double y, double z) const;
};
ScanSampler make_sampler(const ScalarVolume& scan);

struct RayResult {
  double r = 0, g = 0, b = 0, a = 0;  // premultiplied colour and opacity
  float depth_mm = 0;                 // hit distance, +inf for none
};

class RayCaster {
 public:
  RayCaster(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options, int width, int height,
            double step_factor);
  RayResult cast(const Vec3& dir_mm, RenderStats& stats) const;
  const CameraBasis& basis() const { return basis_; }
  double step_mm() const { return step_mm_; }

 private:
  const RenderScene& scene_;
  const RenderOptions& options_;
  CameraBasis basis_;
  IndexTransform xf_;
  ScanSampler sampler_;
  double step_mm_ = 1, margin_mm_ = 1, max_t_ = 0, shade_reuse_mm_ = 1;
  bool leaping_ = false;
  Vec3 box_min_, eye_ijk_, lo_, hi_;
  std::vector<std::array<float, 4>> table_;
  float first_opaque_hu_ = 0;
  PhongMaterial material_;
  static constexpr int kSpecularTable = 1024;
  std::vector<double> specular_table_;
};

/// Draws a 3-D polyline as splatted disks, depth tested against fb.depth_mm; where hidden, it is
/// blended into the pixel with weight hidden_blend (0: not drawn).
void draw_polyline_depth_tested(FrameBuffers& fb, const CameraBasis& basis, const std::vector<Vec3>& points,
                                double width_px, Rgba8 colour, double hidden_blend);

}  // namespace skelnav::detail
