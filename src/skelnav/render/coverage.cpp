// Surface coverage of a fly-through (see coverage.hpp).
//   1. Wall faces
//   2. Depth map of a frame: DFB sphere tracing + voxel traversal through the region
//   3. Seen faces (shadow-map test)
//   4. Missed patches (union-find over unseen faces)

#include "skelnav/render/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "skelnav/core/error.hpp"
#include "skelnav/core/parallel.hpp"
#include "skelnav/core/region_field.hpp"
#include "skelnav/core/union_find.hpp"
#include "skelnav/render/render_internal.hpp"

namespace skelnav {
namespace {

constexpr int kSideAxis[6] = {0, 0, 1, 1, 2, 2};
constexpr int kSideSign[6] = {-1, 1, -1, 1, -1, 1};

}  // namespace

// ---- 1. Wall faces --------------------------------------------------------------------------

namespace {

// 1 / (|n.e_x| + |n.e_y| + |n.e_z|) for the wall's unit normal n near region voxel r, e_a the grid's
// axes: a plane with normal n crosses |n.e_a| of its area as faces of axis a, so its faces add
// up to (|n.e_x| + |n.e_y| + |n.e_z|) times its area (4/pi on a cylinder, up to sqrt 3). The
// normal is the DFB gradient 1.5 (largest) voxels inside the wall, where the exact distance is
// smooth, by differences 0.75 voxel either side; 1 where it is not known (a structure too thin).
double staircase_weight(const Region& region, std::span<const float> dfb_mm, int64_t r, const Vec3& inward,
                        const Vec3 (&axis)[3], double step_mm) {
  const Geometry& g = region.box_geometry();
  const Vec3 p = g.index_to_mm(to_vec3(region.box_ijk_of(r))) + inward * (1.5 * step_mm);
  const Vec3 gradient = region_field_gradient_mm(region, dfb_mm, p, 0.75 * step_mm);
  const double length = norm(gradient);
  if (!(length > 1e-6)) return 1.0;
  const Vec3 n = gradient / length;
  return 1.0 / (std::abs(dot(n, axis[0])) + std::abs(dot(n, axis[1])) + std::abs(dot(n, axis[2])));
}

}  // namespace

WallSurface extract_wall_surface(const Region& region, std::span<const float> dfb_mm) {
  if (!dfb_mm.empty() && static_cast<int64_t>(dfb_mm.size()) != region.size())
    throw InputError("the DFB given for the wall surface has " + std::to_string(dfb_mm.size()) +
                     " values for a region of " + std::to_string(region.size()) + " voxels");
  WallSurface s;
  const Geometry& g = region.box_geometry();
  const double area_axis[3] = {g.spacing_mm.y * g.spacing_mm.z, g.spacing_mm.x * g.spacing_mm.z,
                               g.spacing_mm.x * g.spacing_mm.y};
  const Vec3 axis[3] = {normalized(g.index_vector_to_mm({1, 0, 0})), normalized(g.index_vector_to_mm({0, 1, 0})),
                        normalized(g.index_vector_to_mm({0, 0, 1}))};
  const double step_mm = std::max({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 ijk = region.box_ijk_of(r);
    const size_t first = s.voxel.size();
    Vec3 inward;
    for (int side = 0; side < 6; ++side) {
      Index3 n = ijk;
      n[kSideAxis[side]] += kSideSign[side];
      if (region.region_index_box_ijk(n[0], n[1], n[2]) >= 0) continue;
      Vec3 offset;
      offset[kSideAxis[side]] = 0.5 * kSideSign[side];
      s.voxel.push_back(r);
      s.side.push_back(static_cast<uint8_t>(side));
      s.centre_mm.push_back(g.index_to_mm(to_vec3(ijk) + offset));
      s.normal.push_back(normalized(-g.index_vector_to_mm(offset)));
      s.area_mm2.push_back(static_cast<float>(area_axis[kSideAxis[side]]));
      inward += s.normal.back();
    }
    if (s.voxel.size() == first) continue;
    if (!dfb_mm.empty() && norm(inward) > 0) {
      const double w = staircase_weight(region, dfb_mm, r, normalized(inward), axis, step_mm);
      for (size_t f = first; f < s.voxel.size(); ++f) s.area_mm2[f] = static_cast<float>(s.area_mm2[f] * w);
    }
    for (size_t f = first; f < s.voxel.size(); ++f) s.total_area_mm2 += s.area_mm2[f];
  }
  return s;
}

// ---- 2. Depth map ---------------------------------------------------------------------------------

namespace {

struct RegionTracer {
  const Region& region;
  std::span<const float> dfb;
  detail::IndexTransform xf;  // mm -> box index
  double diag_mm = 1;
  double max_t = 0;

  int64_t index_at(const Vec3& q) const {
    return region.region_index_box_ijk(static_cast<int64_t>(std::floor(q.x + 0.5)),
                                       static_cast<int64_t>(std::floor(q.y + 0.5)),
                                       static_cast<int64_t>(std::floor(q.z + 0.5)));
  }

  // Distance (mm) along the unit ray from eye_box (box index) to the first point whose nearest
  // voxel is outside the region; 0 when the eye itself is outside; max_t when nothing is hit.
  double trace(const Vec3& eye, const Vec3& dir_mm) const {
    const Vec3 d = xf.vector(dir_mm);
    int64_t r = index_at(eye);
    if (r < 0) return 0;
    double t = 0;
    Index3 cell{static_cast<int64_t>(std::floor(eye.x + 0.5)), static_cast<int64_t>(std::floor(eye.y + 0.5)),
                static_cast<int64_t>(std::floor(eye.z + 0.5))};
    while (t < max_t) {
      const double safe = dfb[static_cast<size_t>(r)] - diag_mm;
      if (safe > 2 * diag_mm) {
        // Sphere tracing: no non-region cell lies within `safe` of the current point.
        t += safe;
        const Vec3 p = eye + d * t;
        cell = {static_cast<int64_t>(std::floor(p.x + 0.5)), static_cast<int64_t>(std::floor(p.y + 0.5)),
                static_cast<int64_t>(std::floor(p.z + 0.5))};
        r = region.region_index_box_ijk(cell[0], cell[1], cell[2]);
        if (r < 0) return t;  // only possible if dfb is not a true DFB; stop conservatively
        continue;
      }
      // Voxel traversal (Amanatides-Woo) from the current cell to the next one along the ray.
      const Vec3 p = eye + d * t;
      double best = std::numeric_limits<double>::infinity();
      int axis = 0;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) continue;
        const double boundary = d[a] > 0 ? cell[a] + 0.5 : cell[a] - 0.5;
        const double ta = (boundary - p[a]) / d[a];
        if (ta < best) {
          best = ta;
          axis = a;
        }
      }
      if (!std::isfinite(best)) return max_t;
      t += std::max(best, 0.0);
      cell[axis] += d[axis] > 0 ? 1 : -1;
      r = region.region_index_box_ijk(cell[0], cell[1], cell[2]);
      if (r < 0) return t;
    }
    return max_t;
  }
};

}  // namespace

// ---- 3. Seen faces -----------------------------------------------------------------------------------

std::vector<uint8_t> seen_faces(const WallSurface& surface, const Region& region, std::span<const float> dfb_mm,
                                std::span<const CameraPose> frames, const CoverageOptions& options,
                                const RunContext& ctx) {
  if (static_cast<int64_t>(dfb_mm.size()) != region.size()) {
    throw InputError("coverage needs the DFB of every region voxel (" + std::to_string(region.size()) + " values, got " +
                     std::to_string(dfb_mm.size()) + ")");
  }
  if (options.depth_width < 1 || options.depth_height < 1 || options.width < 1 || options.height < 1) {
    throw InputError("coverage depth map and frustum sizes must be positive");
  }
  std::vector<uint8_t> seen(static_cast<size_t>(surface.size()), 0);
  if (region.empty() || surface.size() == 0) return seen;
  const Geometry& g = region.box_geometry();
  const double diag = norm(g.spacing_mm);
  const double tol = options.depth_tolerance_mm > 0 ? options.depth_tolerance_mm : diag;
  RegionTracer tracer{region, dfb_mm, detail::make_index_transform(g), diag, 0};
  const Vec3 box_extent = g.index_vector_to_mm(to_vec3(g.dims));
  tracer.max_t = options.max_distance_mm > 0 ? options.max_distance_mm : norm(box_extent) * 2 + 1;
  const int W = options.depth_width, H = options.depth_height;
  std::vector<float> depth(static_cast<size_t>(W) * H);
  const int64_t chunk = 4096;
  const int64_t chunks = (surface.size() + chunk - 1) / chunk;
  for (size_t f = 0; f < frames.size(); ++f) {
    ctx.report("coverage", static_cast<double>(f) / frames.size());
    const CameraPose& pose = frames[f];
    if (!is_finite(pose.position_mm) || !is_finite(pose.view) || !is_finite(pose.up) || norm(pose.view) == 0 ||
        norm(cross(pose.view, pose.up)) < 1e-9 || !(pose.fov_deg > 0 && pose.fov_deg < 180)) {
      continue;
    }
    // The frustum has the aspect of options.width x options.height; the depth map samples it.
    CameraPose p = pose;
    const detail::CameraBasis basis = detail::make_camera_basis(p, W, H);
    detail::CameraBasis frustum = basis;
    frustum.tan_half_h = basis.tan_half_v * options.width / options.height;
    const Vec3 eye = tracer.xf.point(pose.position_mm);
    if (tracer.index_at(eye) < 0) continue;
    parallel_for(ctx, 0, H, [&](int64_t y) {
      for (int x = 0; x < W; ++x) depth[static_cast<size_t>(x + W * y)] =
          static_cast<float>(tracer.trace(eye, frustum.ray(x + 0.5, y + 0.5)));
    });
    parallel_for(ctx, 0, chunks, [&](int64_t c) {
      const int64_t end = std::min(surface.size(), (c + 1) * chunk);
      for (int64_t i = c * chunk; i < end; ++i) {
        if (seen[static_cast<size_t>(i)]) continue;
        const Vec3 v = surface.centre_mm[static_cast<size_t>(i)] - pose.position_mm;
        if (dot(surface.normal[static_cast<size_t>(i)], v) >= 0) continue;  // faces away from the camera
        const auto pp = frustum.project(surface.centre_mm[static_cast<size_t>(i)]);
        if (!pp || pp->x_px < 0 || pp->y_px < 0 || pp->x_px >= W || pp->y_px >= H) continue;
        if (options.max_distance_mm > 0 && pp->distance_mm > options.max_distance_mm) continue;
        const int px = static_cast<int>(pp->x_px), py = static_cast<int>(pp->y_px);
        float deepest = 0;
        for (int yy = std::max(0, py - 1); yy <= std::min(H - 1, py + 1); ++yy)
          for (int xx = std::max(0, px - 1); xx <= std::min(W - 1, px + 1); ++xx)
            deepest = std::max(deepest, depth[static_cast<size_t>(xx + W * yy)]);
        if (pp->distance_mm <= deepest + tol) seen[static_cast<size_t>(i)] = 1;
      }
    });
  }
  ctx.report("coverage", 1.0);
  return seen;
}

// ---- 4. Missed patches ---------------------------------------------------------------------------------

namespace {

using detail::find_root;  // (core/union_find.hpp)
void unite(std::vector<int64_t>& parent, int64_t a, int64_t b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a == b) return;
  if (a < b) std::swap(a, b);
  parent[static_cast<size_t>(a)] = b;  // the smaller index is the root: deterministic
}

}  // namespace

std::vector<int32_t> label_unseen_patches(const WallSurface& surface, const Region& region,
                                          std::span<const uint8_t> seen, int32_t* patches) {
  if (static_cast<int64_t>(seen.size()) != surface.size())
    throw InputError("seen flags (" + std::to_string(seen.size()) + ") do not match the wall faces (" +
                     std::to_string(surface.size()) + ")");
  const int64_t n = surface.size();
  // First face of each region voxel (faces are sorted by voxel).
  std::vector<int64_t> first(static_cast<size_t>(region.size()), -1);
  for (int64_t i = n - 1; i >= 0; --i) first[static_cast<size_t>(surface.voxel[static_cast<size_t>(i)])] = i;
  std::vector<int64_t> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  for (int64_t i = 0; i < n; ++i) {
    if (seen[static_cast<size_t>(i)]) continue;
    const int64_t r = surface.voxel[static_cast<size_t>(i)];
    const Index3 ijk = region.box_ijk_of(r);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int64_t q = region.region_index_box_ijk(ijk[0] + dx, ijk[1] + dy, ijk[2] + dz);
          if (q < r || first[static_cast<size_t>(q)] < 0) continue;
          for (int64_t f = first[static_cast<size_t>(q)]; f < n && surface.voxel[static_cast<size_t>(f)] == q; ++f) {
            if (f != i && !seen[static_cast<size_t>(f)]) unite(parent, i, f);
          }
        }
  }
  std::vector<int32_t> label(static_cast<size_t>(n), -1);
  std::vector<int32_t> of_root(static_cast<size_t>(n), -1);
  int32_t count = 0;
  for (int64_t i = 0; i < n; ++i) {
    if (seen[static_cast<size_t>(i)]) continue;
    const size_t root = static_cast<size_t>(find_root(parent, i));
    if (of_root[root] < 0) of_root[root] = count++;
    label[static_cast<size_t>(i)] = of_root[root];
  }
  if (patches) *patches = count;
  return label;
}

CoverageSummary summarize_coverage(const WallSurface& surface, const Region& region, std::span<const uint8_t> seen,
                                   double min_patch_mm2, std::span<const Vec3> path_points_mm,
                                   std::span<const double> path_dfs_mm) {
  if (static_cast<int64_t>(seen.size()) != surface.size()) {
    throw InputError("coverage flags (" + std::to_string(seen.size()) + ") do not match the wall faces (" +
                     std::to_string(surface.size()) + ")");
  }
  CoverageSummary out;
  out.faces = surface.size();
  out.total_area_mm2 = surface.total_area_mm2;
  for (int64_t i = 0; i < surface.size(); ++i)
    if (seen[static_cast<size_t>(i)]) out.seen_area_mm2 += surface.area_mm2[static_cast<size_t>(i)];
  out.percent_seen = out.total_area_mm2 > 0 ? 100.0 * out.seen_area_mm2 / out.total_area_mm2 : 0.0;

  // The unseen faces grouped into patches (label_unseen_patches), summed per patch.
  int32_t patches = 0;
  const std::vector<int32_t> label = label_unseen_patches(surface, region, seen, &patches);
  struct Acc {
    double area = 0;
    int64_t faces = 0;
    Vec3 weighted;
    Vec3 centroid() const { return weighted / area; }
  };
  std::vector<Acc> acc(static_cast<size_t>(patches));
  for (int64_t i = 0; i < surface.size(); ++i) {
    if (seen[static_cast<size_t>(i)]) continue;
    Acc& a = acc[static_cast<size_t>(label[static_cast<size_t>(i)])];
    const double w = surface.area_mm2[static_cast<size_t>(i)];
    a.area += w;
    ++a.faces;
    a.weighted += surface.centre_mm[static_cast<size_t>(i)] * w;
  }
  // A point of each patch itself: its face nearest the centroid (the centroid of a curved patch,
  // a ring around a fold or a bronchus's side, may lie off the wall, in the lumen or beyond it).
  std::vector<int64_t> on_wall(static_cast<size_t>(patches), -1);
  std::vector<double> on_wall_distance(static_cast<size_t>(patches), std::numeric_limits<double>::infinity());
  for (int64_t i = 0; i < surface.size(); ++i) {
    if (seen[static_cast<size_t>(i)]) continue;
    const size_t root = static_cast<size_t>(label[static_cast<size_t>(i)]);
    const double d = distance(surface.centre_mm[static_cast<size_t>(i)], acc[root].centroid());
    if (d < on_wall_distance[root]) {
      on_wall_distance[root] = d;
      on_wall[root] = i;
    }
  }
  for (int32_t i = 0; i < patches; ++i) {
    const Acc& a = acc[static_cast<size_t>(i)];
    if (a.area < min_patch_mm2) continue;
    MissedPatch p;
    p.area_mm2 = a.area;
    p.faces = a.faces;
    p.centroid_mm = a.centroid();
    p.on_wall_mm = surface.centre_mm[static_cast<size_t>(on_wall[static_cast<size_t>(i)])];
    if (!path_points_mm.empty() && path_points_mm.size() == path_dfs_mm.size()) {
      double best = std::numeric_limits<double>::infinity();
      for (size_t k = 0; k < path_points_mm.size(); ++k) {
        const double d = distance(path_points_mm[k], p.on_wall_mm);
        if (d < best) {
          best = d;
          p.dfs_mm = path_dfs_mm[k];
        }
      }
    }
    out.missed.push_back(p);
  }
  std::sort(out.missed.begin(), out.missed.end(), [](const MissedPatch& a, const MissedPatch& b) {
    if (a.area_mm2 != b.area_mm2) return a.area_mm2 > b.area_mm2;
    if (a.centroid_mm.x != b.centroid_mm.x) return a.centroid_mm.x < b.centroid_mm.x;
    if (a.centroid_mm.y != b.centroid_mm.y) return a.centroid_mm.y < b.centroid_mm.y;
    return a.centroid_mm.z < b.centroid_mm.z;
  });
  return out;
}

}  // namespace skelnav
