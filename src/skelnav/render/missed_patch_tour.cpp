// A tour of the missed patches (see missed_patch_tour.hpp).
//   1. Patches of unseen faces (union-find)
//   2. Region tests: a point's voxel, a segment's clearance
//   3. A patch's viewpoint (candidates, each tested on the patch's faces)
//   4. Detour frames
//   5. Rounds and the order of the stops

#include "skelnav/render/missed_patch_tour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "skelnav/core/error.hpp"

namespace skelnav {

// ---- 1. Patches -------------------------------------------------------------------------------

// ---- 2. Region tests --------------------------------------------------------------------------------

namespace {

int64_t region_voxel_at(const Region& region, const Vec3& p_mm) {
  const Vec3 ijk = region.scan_geometry().mm_to_index(p_mm);
  if (!is_finite(ijk)) return -1;
  return region.region_index_scan_ijk({static_cast<int64_t>(std::llround(ijk.x)), static_cast<int64_t>(std::llround(ijk.y)),
                                       static_cast<int64_t>(std::llround(ijk.z))});
}

double clearance_at(const Region& region, std::span<const float> dfb_mm, const Vec3& p_mm) {
  const int64_t r = region_voxel_at(region, p_mm);
  return r < 0 ? -1.0 : dfb_mm[static_cast<size_t>(r)];
}

}  // namespace

bool segment_in_region(const Region& region, std::span<const float> dfb_mm, const Vec3& a, const Vec3& b,
                       double clearance_mm) {
  const Vec3 s = region.scan_geometry().spacing_mm;
  const double step = 0.5 * std::min({s.x, s.y, s.z});
  const double length = distance(a, b);
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int i = 0; i <= n; ++i)
    if (clearance_at(region, dfb_mm, a + (b - a) * (static_cast<double>(i) / n)) < clearance_mm) return false;
  return true;
}

// ---- 3. A patch's viewpoint ---------------------------------------------------------------------------

namespace {

struct PatchFaces {
  std::vector<int64_t> faces;
  double area = 0;
  Vec3 weighted, normal_sum;
};

struct Viewpoint {
  bool found = false;
  Vec3 position, look_at;
  double leave_arc = 0;
  double seen_area = 0;
  double detour_mm = 0;
};

Vec3 up_for(const Vec3& view, const Vec3& vertical) {
  Vec3 up = vertical - view * dot(vertical, view);
  if (norm(up) < 1e-6) {
    const Vec3 other = std::abs(view.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
    up = other - view * dot(other, view);
  }
  return normalized(up);
}

CameraPose pose_looking(const Vec3& from, const Vec3& at, const Vec3& fallback_view, const PatchTourOptions& o) {
  CameraPose p;
  p.position_mm = from;
  Vec3 v = at - from;
  p.view = norm(v) > 1e-9 ? normalized(v) : normalized(fallback_view);
  p.up = up_for(p.view, o.vertical);
  p.fov_deg = o.fov_deg;
  return p;
}

WallSurface sub_surface(const WallSurface& s, const std::vector<int64_t>& faces) {
  WallSurface out;
  for (int64_t f : faces) {
    const size_t i = static_cast<size_t>(f);
    out.voxel.push_back(s.voxel[i]);
    out.side.push_back(s.side[i]);
    out.centre_mm.push_back(s.centre_mm[i]);
    out.normal.push_back(s.normal[i]);
    out.area_mm2.push_back(s.area_mm2[i]);
    out.total_area_mm2 += s.area_mm2[i];
  }
  return out;
}

Viewpoint find_viewpoint(const WallSurface& surface, const Region& region, std::span<const float> dfb_mm,
                         const FlightPath& path, const PatchFaces& patch, const Vec3& wall_point,
                         const PatchTourOptions& o, double clearance, const RunContext& ctx) {
  Viewpoint best;
  const double a0 = path.nearest_arc_mm(wall_point);
  const Vec3 p0 = path.point_at(a0);
  const double d = std::max(distance(p0, wall_point), clearance);
  Vec3 n = patch.normal_sum;
  n = norm(n) > 1e-9 ? normalized(n) : normalized(p0 - wall_point);
  std::vector<Vec3> candidates;
  for (double f : {0.25, 0.5, 0.75, 1.0}) candidates.push_back(wall_point + n * (f * d));
  const double arcs[5] = {a0, a0 - d, a0 + d, a0 - 2 * d, a0 + 2 * d};
  for (double arc : arcs) {
    const Vec3 q = path.point_at(std::clamp(arc, 0.0, path.length_mm()));
    for (double f : {0.4, 0.7, 1.0}) candidates.push_back(wall_point + (q - wall_point) * f);
  }
  const WallSurface faces = sub_surface(surface, patch.faces);
  CoverageOptions co = o.coverage;
  co.depth_width = co.depth_height = o.candidate_depth_size;
  RunContext serial = ctx;
  serial.progress = nullptr;
  for (const Vec3& c : candidates) {
    if (clearance_at(region, dfb_mm, c) < clearance) continue;
    // Reached by a straight segment from one of the path samples, the nearest first.
    double leave = -1, detour = std::numeric_limits<double>::infinity();
    for (double arc : arcs) {
      const double s = std::clamp(arc, 0.0, path.length_mm());
      const Vec3 q = path.point_at(s);
      const double len = distance(q, c);
      if (len < detour && segment_in_region(region, dfb_mm, q, c, clearance)) {
        detour = len;
        leave = s;
      }
    }
    if (leave < 0) continue;
    const CameraPose pose = pose_looking(c, wall_point, path.tangent_at(leave), o);
    const std::vector<uint8_t> seen = seen_faces(faces, region, dfb_mm, std::span<const CameraPose>(&pose, 1), co, serial);
    double area = 0;
    for (size_t i = 0; i < seen.size(); ++i)
      if (seen[i]) area += faces.area_mm2[i];
    if (area > best.seen_area + 1e-9 || (best.found && area >= best.seen_area - 1e-9 && area > 0 && detour < best.detour_mm)) {
      best = {true, c, wall_point, leave, area, detour};
    }
  }
  if (best.seen_area <= 0) best.found = false;
  return best;
}

// ---- 4. Detour frames ---------------------------------------------------------------------------------

std::vector<CameraPose> detour_frames(const FlightPath& path, const Viewpoint& v, const PatchTourOptions& o) {
  std::vector<CameraPose> frames;
  const Vec3 start = path.point_at(v.leave_arc);
  const Vec3 tangent = path.tangent_at(v.leave_arc);
  const Vec3 to_patch = normalized(v.look_at - v.position);
  const int n = std::max(1, static_cast<int>(std::ceil(distance(start, v.position) / o.step_mm)));
  for (int i = 0; i < n; ++i) {  // out: the view turns from the path to the patch
    const double t = static_cast<double>(i) / n;
    const Vec3 p = start + (v.position - start) * t;
    Vec3 view = tangent * (1 - t) + to_patch * t;
    if (norm(view) < 1e-6) view = to_patch;
    frames.push_back(pose_looking(p, p + normalized(view), tangent, o));
  }
  for (int i = 0; i < std::max(1, o.look_frames); ++i) frames.push_back(pose_looking(v.position, v.look_at, tangent, o));
  for (int i = n - 1; i >= 0; --i) {  // back, looking along the path
    const double t = static_cast<double>(i) / n;
    const Vec3 p = start + (v.position - start) * t;
    frames.push_back(pose_looking(p, p + tangent, tangent, o));
  }
  return frames;
}

double percent_of(const WallSurface& s, const std::vector<uint8_t>& seen) {
  double a = 0;
  for (size_t i = 0; i < seen.size(); ++i)
    if (seen[i]) a += s.area_mm2[i];
  return s.total_area_mm2 > 0 ? 100.0 * a / s.total_area_mm2 : 0.0;
}

}  // namespace

// ---- 5. Rounds ------------------------------------------------------------------------------------------

PatchTourPlan plan_patch_tour(const WallSurface& surface, const Region& region, std::span<const float> dfb_mm,
                              std::span<const uint8_t> seen_by_flights, const FlightPath& path,
                              const PatchTourOptions& o, const RunContext& ctx) {
  if (static_cast<int64_t>(seen_by_flights.size()) != surface.size())
    throw InputError("the flights' seen flags (" + std::to_string(seen_by_flights.size()) +
                     ") do not match the wall faces (" + std::to_string(surface.size()) + ")");
  if (static_cast<int64_t>(dfb_mm.size()) != region.size())
    throw InputError("the tour needs the DFB of every region voxel");
  if (!(o.step_mm > 0)) throw InputError("the tour's step must be > 0 mm");
  PatchTourPlan plan;
  plan.seen.assign(seen_by_flights.begin(), seen_by_flights.end());
  plan.percent_before = percent_of(surface, plan.seen);
  plan.percent_after = plan.percent_before;
  if (surface.size() == 0 || path.points_mm.empty()) return plan;
  const Vec3 s = region.scan_geometry().spacing_mm;
  const double clearance = o.min_clearance_mm > 0 ? o.min_clearance_mm : norm(s);
  std::vector<std::vector<CameraPose>> detours;
  std::vector<int64_t> unreached_last;
  for (int round = 0; round < o.rounds; ++round) {
    ctx.report("tour", static_cast<double>(round) / o.rounds);
    int32_t count = 0;
    const std::vector<int32_t> label = label_unseen_patches(surface, region, plan.seen, &count);
    std::vector<PatchFaces> patches(static_cast<size_t>(count));
    for (int64_t f = 0; f < surface.size(); ++f) {
      const int32_t l = label[static_cast<size_t>(f)];
      if (l < 0) continue;
      PatchFaces& p = patches[static_cast<size_t>(l)];
      const double a = surface.area_mm2[static_cast<size_t>(f)];
      p.faces.push_back(f);
      p.area += a;
      p.weighted += surface.centre_mm[static_cast<size_t>(f)] * a;
      p.normal_sum += surface.normal[static_cast<size_t>(f)] * a;
    }
    std::vector<CameraPose> round_frames;
    int64_t unreached = 0;
    const size_t stops_before = plan.stops.size();
    for (const PatchFaces& p : patches) {
      if (p.area < o.min_patch_mm2 || p.area <= 0) continue;
      const Vec3 centroid = p.weighted / p.area;
      int64_t nearest = p.faces.front();
      double best = std::numeric_limits<double>::infinity();
      for (int64_t f : p.faces) {
        const double dd = distance(surface.centre_mm[static_cast<size_t>(f)], centroid);
        if (dd < best) {
          best = dd;
          nearest = f;
        }
      }
      const Vec3 wall_point = surface.centre_mm[static_cast<size_t>(nearest)];
      const Viewpoint v = find_viewpoint(surface, region, dfb_mm, path, p, wall_point, o, clearance, ctx);
      if (!v.found) {
        ++unreached;
        continue;
      }
      PatchTourStop stop;
      stop.patch.area_mm2 = p.area;
      stop.patch.faces = static_cast<int64_t>(p.faces.size());
      stop.patch.centroid_mm = centroid;
      stop.patch.on_wall_mm = wall_point;
      stop.patch.dfs_mm = path.dfs_at(path.nearest_arc_mm(wall_point));
      stop.leave_arc_mm = v.leave_arc;
      stop.viewpoint_mm = v.position;
      stop.look_at_mm = v.look_at;
      stop.seen_area_mm2 = v.seen_area;
      stop.round = round;
      std::vector<CameraPose> frames = detour_frames(path, v, o);
      round_frames.insert(round_frames.end(), frames.begin(), frames.end());
      detours.push_back(std::move(frames));
      plan.stops.push_back(stop);
    }
    plan.rounds_run = round + 1;
    plan.patches_unreached = unreached;
    if (plan.stops.size() == stops_before) break;
    RunContext inner = ctx;
    inner.progress = nullptr;
    const std::vector<uint8_t> seen = seen_faces(surface, region, dfb_mm, round_frames, o.coverage, inner);
    for (size_t i = 0; i < seen.size(); ++i) plan.seen[i] |= seen[i];
  }
  // Nearest first along the path from its start (ties: the larger patch first).
  std::vector<size_t> order(plan.stops.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (plan.stops[a].leave_arc_mm != plan.stops[b].leave_arc_mm)
      return plan.stops[a].leave_arc_mm < plan.stops[b].leave_arc_mm;
    return plan.stops[a].patch.area_mm2 > plan.stops[b].patch.area_mm2;
  });
  std::vector<PatchTourStop> stops;
  for (size_t i : order) {
    PatchTourStop st = plan.stops[i];
    st.first_frame = static_cast<int64_t>(plan.frames.size());
    st.frame_count = static_cast<int64_t>(detours[i].size());
    plan.frames.insert(plan.frames.end(), detours[i].begin(), detours[i].end());
    stops.push_back(st);
  }
  plan.stops = std::move(stops);
  plan.percent_after = percent_of(surface, plan.seen);
  ctx.report("tour", 1.0);
  return plan;
}

std::vector<CameraFrame> patch_tour_camera_frames(const PatchTourPlan& plan, const CameraWorld& world,
                                                  const CameraParams& params, double step_mm) {
  if (!(step_mm > 0) || !(params.fly_speed_mm_s > 0)) throw InputError("the tour's step and speed must be > 0");
  std::vector<CameraFrame> out;
  out.reserve(plan.frames.size());
  const double dt = step_mm / params.fly_speed_mm_s;
  for (size_t n = 0; n < plan.frames.size(); ++n) {
    const CameraPose& p = plan.frames[n];
    const CameraState state = camera_state_at(world, params, p.position_mm, p.view);
    CameraFrame f;
    f.t_s = static_cast<double>(n) * dt;
    f.pose = p;
    f.mode = CameraMode::manual;
    f.dfb_mm = camera_dfb_mm(state, world);
    f.dfs_mm = camera_dfs_mm(state, world);
    f.arc_mm = world.path.points_mm.empty() ? 0.0 : world.path.nearest_arc_mm(p.position_mm);
    f.speed_mm_s = n > 0 ? distance(p.position_mm, plan.frames[n - 1].position_mm) / dt : 0.0;
    out.push_back(f);
  }
  return out;
}

}  // namespace skelnav
