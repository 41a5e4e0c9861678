#include "skelnav/render/flythrough.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"

namespace skelnav {

FlyDirection parse_fly_direction(std::string_view name) {
  if (name == "antegrade") return FlyDirection::antegrade;
  if (name == "retrograde") return FlyDirection::retrograde;
  if (name == "both") return FlyDirection::both;
  throw InputError("unknown direction '" + std::string(name) + "'; choose antegrade, retrograde or both");
}

std::string_view fly_direction_name(FlyDirection d) {
  switch (d) {
    case FlyDirection::antegrade: return "antegrade";
    case FlyDirection::retrograde: return "retrograde";
    case FlyDirection::both: return "both";
  }
  return "?";
}

PathDirection path_direction_of(FlyDirection d) {
  return d == FlyDirection::retrograde ? PathDirection::toward_source : PathDirection::away_from_source;
}

FlightPath centerline_flight_path(const Skeleton& skeleton, const Region& region, std::span<const float> dfb_mm) {
  if (skeleton.paths.empty() || skeleton.paths[0].ijk.empty()) {
    throw InputError("the skeleton has no centerline (paths[0] is missing or empty); recompute it with `skelnav skeleton`");
  }
  if (!same_grid(skeleton.volume, region.scan_geometry())) {
    throw InputError("the skeleton was computed on a different grid than the scan; pass the scan it came from");
  }
  int64_t outside = 0;
  for (const Index3& ijk : skeleton.paths[0].ijk) outside += region.region_index_scan_ijk(ijk) < 0;
  if (outside > 0) {
    throw InputError(std::to_string(outside) + " of " + std::to_string(skeleton.paths[0].ijk.size()) +
                     " centerline points lie outside the navigable region; pass the region options the skeleton "
                     "was made with");
  }
  return make_flight_path(skeleton.paths[0], region, dfb_mm);
}

std::vector<CameraFrame> fly_through_frames(const Region& region, std::span<const float> dfb_mm,
                                            const FlightPath& path, FlyDirection direction, double fps,
                                            const CameraParams& params, std::vector<std::string>* notes) {
  if (!(fps > 0 && fps <= 1000)) throw InputError("frames per second must lie in (0, 1000]");
  if (path.points_mm.empty()) throw InputError("the flight path is empty; nothing to fly along");
  if (!(params.fly_speed_mm_s > 0 && std::isfinite(params.fly_speed_mm_s)))
    throw InputError("fly speed " + number_text(params.fly_speed_mm_s) + " mm/s is not a positive number");
  // The frames are held in memory: refuse a flight whose frame count is out of proportion
  // before simulating it (about the path's length at the flying speed, plus its ramps).
  constexpr double kMaxFrames = 1e6;
  const double frames_estimate =
      (direction == FlyDirection::both ? 2 : 1) * fps * (path.length_mm() / params.fly_speed_mm_s + 10.0);
  if (frames_estimate > kMaxFrames)
    throw InputError("a fly-through at " + number_text(params.fly_speed_mm_s) + " mm/s and " + number_text(fps) +
                     " frames/s along " + number_text(path.length_mm(), 4) + " mm would take about " +
                     number_text(frames_estimate, 3) + " frames, more than 1,000,000; raise --speed or lower --fps");
  const CameraWorld world{region, dfb_mm, path};
  ReplayOptions replay;
  replay.fps = fps;
  std::vector<CameraFrame> frames;
  for (FlyDirection d : {FlyDirection::antegrade, FlyDirection::retrograde}) {
    if (direction != FlyDirection::both && direction != d) continue;
    replay.direction = path_direction_of(d);
    std::vector<CameraFrame> part = replay_fly_through(world, params, replay.direction, replay);
    if (notes) {
      const std::string note = unfinished_flight_note(path, part, replay.direction);
      if (!note.empty()) notes->push_back(std::string(fly_direction_name(d)) + " " + note);
    }
    const double t0 = frames.empty() ? 0.0 : frames.back().t_s + 1.0 / fps;
    for (CameraFrame& f : part) {
      f.t_s += t0;
      frames.push_back(f);
    }
  }
  return frames;
}

void check_dfs_in_range(double dfs_mm, double lo_mm, double hi_mm) {
  if (!std::isfinite(dfs_mm)) throw InputError("--at-dfs must be a finite distance in mm");
  if (dfs_mm < lo_mm - 1.0 || dfs_mm > hi_mm + 1.0) {
    throw InputError("--at-dfs " + number_text(dfs_mm) + " mm lies outside the centerline, whose DFS runs from " +
                     number_text(lo_mm, 4) + " to " + number_text(hi_mm, 4) +
                     " mm; give a value in that range (up to 1 mm beyond an end is taken as the end)");
  }
}

CameraPose pose_at_dfs(const FlightPath& path, double dfs_mm, FlyDirection direction, double fov_deg,
                       double look_ahead_mm, const Vec3& vertical) {
  if (path.points_mm.empty()) throw InputError("the flight path is empty; no pose at a DFS");
  const auto [lo, hi] = std::minmax_element(path.dfs_mm.begin(), path.dfs_mm.end());
  check_dfs_in_range(dfs_mm, *lo, *hi);
  size_t best = 0;
  for (size_t i = 1; i < path.dfs_mm.size(); ++i)
    if (std::abs(path.dfs_mm[i] - dfs_mm) < std::abs(path.dfs_mm[best] - dfs_mm)) best = i;
  const double s = path.arc_mm[best];
  // Arc increases from the path's first point (E for a centerline) toward the source: DFS decreases.
  const bool toward_increasing_arc =
      path.dfs_mm.size() < 2 || (path.dfs_mm.back() < path.dfs_mm.front()) == (direction == FlyDirection::retrograde);
  const double s_target = toward_increasing_arc ? s + look_ahead_mm : s - look_ahead_mm;
  CameraPose pose;
  pose.position_mm = path.points_mm[best];
  Vec3 view = path.point_at(s_target) - pose.position_mm;
  if (norm(view) < 1e-6) view = path.tangent_at(s) * (toward_increasing_arc ? 1.0 : -1.0);
  if (norm(view) < 1e-9) view = {1, 0, 0};
  pose.view = normalized(view);
  Vec3 up = vertical - pose.view * dot(vertical, pose.view);
  if (norm(up) < 1e-6) up = cross(pose.view, std::abs(pose.view.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0});
  pose.up = normalized(up);
  pose.fov_deg = fov_deg;
  return pose;
}

}  // namespace skelnav
