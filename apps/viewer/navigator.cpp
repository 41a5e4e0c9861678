#include "navigator.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"

namespace skelnav::viewer {

namespace {

RenderOptions frame_options(const Navigator& nav, bool full) {
  RenderOptions o;
  o.width = nav.settings.view_width;
  o.height = nav.settings.view_height;
  o.quality = full ? RenderQuality::full : RenderQuality::interactive;
  o.interactive_downscale = nav.settings.interactive_downscale;
  o.transfer = nav.transfer;
  o.max_distance_mm = nav.settings.ray_length_mm;
  o.draw_overlays = nav.settings.overlays;
  return o;
}

bool same_pose(const CameraPose& a, const CameraPose& b) {
  return a.position_mm == b.position_mm && a.view == b.view && a.up == b.up && a.fov_deg == b.fov_deg;
}

double dfs_of_point(const Scene& scene, const Vec3& p) {
  if (scene.path.points_mm.empty()) return -1;
  return scene.path.dfs_at(scene.path.nearest_arc_mm(p));
}

// Where a picked point lies against the region's wall: inside, its depth (the DFB of its voxel,
// mm); outside, -1 when a region voxel lies within two voxels of it (beside the wall), else
// -2 (far beyond the wall: a structure behind it seen through a translucent preset).
double wall_depth_mm(const Scene& scene, const Vec3& p_mm) {
  const Vec3 ijk = scene.region.scan_geometry().mm_to_index(p_mm);
  if (!is_finite(ijk)) return -2;
  const Index3 q{std::llround(ijk.x), std::llround(ijk.y), std::llround(ijk.z)};
  const int64_t r = scene.region.region_index_scan_ijk(q);
  if (r >= 0) return scene.dfb_mm[static_cast<size_t>(r)];
  for (int dz = -2; dz <= 2; ++dz)
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        if (scene.region.region_index_scan_ijk({q[0] + dx, q[1] + dy, q[2] + dz}) >= 0) return -1;
  return -2;
}

bool place_camera(Navigator& nav, const Vec3& position_mm, const Vec3& view) {
  try {
    nav.camera = camera_state_at(camera_world(*nav.scene), nav.params, position_mm, view);
  } catch (const InputError& e) {
    nav.message = std::string("cannot move there: ") + e.what();
    return false;
  }
  nav.input = InputState{};
  nav.dirty = true;
  return true;
}

}  // namespace

std::string adopt_findings(Navigator& nav, const Findings& loaded) {
  const Geometry& g = nav.scene->scan.geometry;
  for (size_t i = 0; i < loaded.marks.size(); ++i) {
    const Finding& f = loaded.marks[i];
    const Vec3 ijk = g.mm_to_index(f.xyz_mm);
    for (int a = 0; a < 3; ++a)
      if (!(ijk[a] >= -0.5 && ijk[a] <= static_cast<double>(g.dims[a]) - 0.5))
        throw InputError("finding " + std::to_string(i) + " (\"" + f.name + "\") at " + vec_text(f.xyz_mm) +
                         " mm lies outside this scan" +
                         (loaded.scan.empty() ? std::string() : " (the file names " + loaded.scan + ")") +
                         ": load the findings with the scan they were marked on");
  }
  Findings taken = loaded;
  taken.scan = nav.findings.scan;
  for (Finding& f : taken.marks) f.dfs_mm = dfs_of_point(*nav.scene, f.xyz_mm);  // this skeleton's DFS
  nav.findings = std::move(taken);
  const std::string here = std::filesystem::path(nav.findings.scan).filename().string();
  const std::string there = std::filesystem::path(loaded.scan).filename().string();
  if (!there.empty() && there != here)
    return "the findings were marked on " + loaded.scan + ", not " + nav.findings.scan + "; check they belong here";
  return "";
}

Navigator make_navigator(const Scene& scene, const NavigatorSettings& settings, const RunContext& ctx) {
  Navigator nav;
  nav.scene = &scene;
  nav.settings = settings;
  nav.params.fov_deg = settings.fov_deg;
  validate_camera_params(nav.params);
  nav.camera = initial_camera_state(camera_world(scene), nav.params);
  const FlightPath& path = scene.path;
  if (settings.start_at_source && !path.points_mm.empty()) {
    // The path runs from E to S: start at its last sample, looking back along it.
    const Vec3 view = view_along_path(path, path.length_mm(), -1.0, nav.params);
    nav.camera = camera_state_at(camera_world(scene), nav.params, path.points_mm.back(), view);
    nav.camera.direction = PathDirection::away_from_source;
  }
  nav.transfer_from_file = settings.file_transfer.has_value();
  nav.transfer = nav.transfer_from_file ? *settings.file_transfer : preset_transfer_function(settings.preset);
  nav.empty_space = build_empty_space_map(scene.scan, scene.region, scene.dfb_mm, nav.transfer, ctx);
  nav.findings.scan = scene.input;
  nav.overview = make_overview_panel(render_scene(nav), settings.overview_size, settings.overview_size, ctx);
  return nav;
}

bool move_camera_to_skeleton_point(Navigator& nav, int path, int64_t index) {
  const auto& paths = nav.scene->skeleton.paths;
  if (path < 0 || path >= static_cast<int>(paths.size())) return false;
  const auto& pts = paths[static_cast<size_t>(path)].xyz_mm;
  if (index < 0 || index >= static_cast<int64_t>(pts.size())) return false;
  const size_t i = static_cast<size_t>(index);
  Vec3 view = i + 1 < pts.size() ? pts[i + 1] - pts[i] : (i > 0 ? pts[i] - pts[i - 1] : nav.camera.view);
  if (norm(view) == 0) view = nav.camera.view;
  if (!place_camera(nav, pts[i], view)) return false;
  char text[96];
  std::snprintf(text, sizeof text, "moved to path %d point %lld", path, static_cast<long long>(index));
  nav.message = text;
  return true;
}

void handle_event(Navigator& nav, const ViewerEvent& e) {
  const Scene& scene = *nav.scene;
  switch (e.type) {
    case EventType::kMark: {
      const CameraPose pose = camera_pose(nav.camera, nav.params);
      const RenderOptions o = frame_options(nav, true);
      const double x_px = (e.x + 1) / 2 * o.width, y_px = (1 - e.y) / 2 * o.height;
      const auto hit = pick_point_mm(render_scene(nav), pose, o, x_px, y_px);
      if (!hit) {
        nav.message = "no wall under the cursor (the ray left the scan); nothing marked";
        break;
      }
      // A wall point lies at the region's edge: an opaque sample deep inside the lumen (at the
      // camera itself when the inside is stool or fluid), or far beyond its wall, is no wall
      // point, and is never saved.
      const double diag = norm(scene.scan.geometry.spacing_mm);
      const double depth = wall_depth_mm(scene, *hit);
      const double from_camera = distance(*hit, pose.position_mm);
      if (depth > 1.5 * diag || depth < -1.5 || from_camera < 0.5 * diag) {
        char text[260];
        if (depth < -1.5) {
          std::snprintf(text, sizeof text,
                        "no wall under the cursor: the ray's first opaque point, %.1f mm away, lies beyond the "
                        "region's wall; nothing marked",
                        from_camera);
        } else {
          std::snprintf(text, sizeof text,
                        "no wall under the cursor: the ray stops %.1f mm from the camera, %.1f mm inside the region "
                        "(its inside is not air?); nothing marked",
                        from_camera, std::max(0.0, depth));
        }
        nav.message = text;
        break;
      }
      Finding f;
      f.name = e.text.empty() ? next_finding_name(nav.findings) : e.text;
      f.xyz_mm = *hit;
      f.dfs_mm = dfs_of_point(scene, *hit);
      nav.findings.marks.push_back(f);
      nav.measure_b = nav.measure_a;
      nav.measure_a = static_cast<int>(nav.findings.marks.size()) - 1;
      char text[160];
      std::snprintf(text, sizeof text, "marked %s at (%.1f, %.1f, %.1f) mm, DFS %.1f mm", f.name.c_str(), f.xyz_mm.x,
                    f.xyz_mm.y, f.xyz_mm.z, f.dfs_mm);
      nav.message = text;
      break;
    }
    case EventType::kPreset:
      if (e.text == "file") {
        if (!nav.settings.file_transfer)
          throw InputError("preset \"file\" needs a transfer function file; start skelnav-view with --transfer FILE.json");
        nav.transfer = *nav.settings.file_transfer;
        nav.transfer_from_file = true;
      } else {
        nav.transfer = preset_transfer_function(parse_transfer_preset(e.text));
        nav.settings.preset = parse_transfer_preset(e.text);
        nav.transfer_from_file = false;
      }
      // The cells follow the function; so must the leaps when it shows voxels of the region.
      if (nav.empty_space.has_leaps() && !nav.empty_space.leaps_exact_for(nav.transfer)) {
        nav.empty_space = build_empty_space_map(nav.scene->scan, nav.scene->region, nav.scene->dfb_mm, nav.transfer);
      } else {
        update_transparent_cells(nav.empty_space, nav.scene->scan, nav.transfer);
      }
      nav.dirty = true;
      break;
    case EventType::kJumpToFinding: {
      if (e.index < 0 || e.index >= static_cast<int>(nav.findings.marks.size())) {
        nav.message = "no finding " + std::to_string(e.index);
        break;
      }
      const Finding& f = nav.findings.marks[static_cast<size_t>(e.index)];
      if (scene.path.points_mm.empty()) break;
      const Vec3 at = scene.path.point_at(scene.path.nearest_arc_mm(f.xyz_mm));
      Vec3 view = f.xyz_mm - at;
      if (norm(view) < 1e-6) view = nav.camera.view;
      if (place_camera(nav, at, view)) nav.message = "jumped to " + f.name;
      break;
    }
    case EventType::kOverviewPick: {
      const double w = nav.overview.base.width, h = nav.overview.base.height;
      const auto p = pick_skeleton_point(nav.overview, scene.skeleton, (e.x + 1) / 2 * w, (1 - e.y) / 2 * h,
                                         std::max(6.0, w / 40));
      if (!p) {
        nav.message = "no skeleton point there";
        break;
      }
      move_camera_to_skeleton_point(nav, p->path, p->index);
      break;
    }
    case EventType::kWindowLevel:
      nav.settings.window_level = {e.x, e.y};
      break;
    case EventType::kRayLength:
      if (!(e.x >= 0)) throw InputError("ray length " + number_text(e.x) + " mm: give 0 (unlimited) or more");
      nav.settings.ray_length_mm = e.x;
      nav.dirty = true;
      break;
    default:
      apply_input_event(nav.input, e, nav.camera.mode == CameraMode::automatic);
      break;
  }
}

void advance_navigator(Navigator& nav, double dt_s) {
  const ControlDemand d = take_control_demand(nav.input);
  CameraInput in;
  in.forward = d.forward;
  in.backward = d.backward;
  in.stop = d.stop;
  in.cursor_x = d.yaw;
  in.cursor_y = d.pitch;
  in.toggle_automatic = d.toggle_automatic;
  in.reverse_direction = d.reverse_direction;
  advance_camera(nav.camera, in, dt_s, camera_world(*nav.scene), nav.params);
  ++nav.frame_index;
}

bool camera_moving(const Navigator& nav) {
  const CameraState& c = nav.camera;
  if (controls_active(nav.input)) return true;
  if (norm(c.momentum_mm_s) > 0.2) return true;
  if (std::abs(c.yaw_momentum_rad_s) > 0.01 || std::abs(c.pitch_momentum_rad_s) > 0.01) return true;
  return c.mode == CameraMode::automatic && std::abs(c.arc_speed_mm_s) > 0.2;
}

void render_views(Navigator& nav, bool force_full, const RunContext& ctx) {
  const Scene& scene = *nav.scene;
  const CameraPose pose = camera_pose(nav.camera, nav.params);
  const bool full = force_full || !camera_moving(nav);
  const bool unchanged = nav.frame_pose && same_pose(*nav.frame_pose, pose) && !nav.dirty;
  if (!(unchanged && (nav.times.full_quality || !full))) {
    const auto t0 = std::chrono::steady_clock::now();
    render_frame_buffers_into(nav.frame, render_scene(nav), pose, frame_options(nav, full), ctx);
    nav.times.render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    nav.times.full_quality = full;
    nav.frame_pose = pose;
    nav.dirty = false;
  }
  const SlicePlane planes[3] = {SlicePlane::kAxial, SlicePlane::kCoronal, SlicePlane::kSagittal};
  for (int i = 0; i < 3; ++i)
    nav.slices[i] = make_slice(scene.scan, planes[i], pose.position_mm, pose.view, nav.settings.window_level);
  std::vector<Vec3> marks;
  for (const Finding& f : nav.findings.marks) marks.push_back(f.xyz_mm);
  nav.overview_image = draw_overview(nav.overview, marks, pose);
}

std::string mode_name(const Navigator& nav) {
  return nav.camera.mode == CameraMode::automatic ? "automatic" : "manual";
}

std::string direction_name(const Navigator& nav) {
  return nav.camera.direction == PathDirection::toward_source ? "toward source" : "away from source";
}

double camera_speed_mm_s(const Navigator& nav) {
  if (nav.camera.mode == CameraMode::automatic) return std::abs(nav.camera.arc_speed_mm_s);
  return dot(nav.camera.momentum_mm_s, nav.camera.view);
}

std::string status_line(const Navigator& nav) {
  const double dfs = camera_dfs_mm(nav.camera, camera_world(*nav.scene));
  char text[256];
  std::snprintf(text, sizeof text, "%s | %s | %5.1f mm/s | DFS %6.1f mm | frame %5.1f ms (render %5.1f ms, %s)",
                mode_name(nav).c_str(), direction_name(nav).c_str(), camera_speed_mm_s(nav), dfs,
                nav.times.frame_ms, nav.times.render_ms, nav.times.full_quality ? "full" : "interactive");
  return text;
}

std::string navigator_state_json(const Navigator& nav) {
  const CameraWorld world = camera_world(*nav.scene);
  const CameraPose pose = camera_pose(nav.camera, nav.params);
  auto vec = [](const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  nlohmann::json j;
  j["format"] = "skelnav-viewer-state";
  j["version"] = 1;
  j["frame"] = nav.frame_index;
  j["time_s"] = camera_time_s(nav.camera, nav.params);
  j["position_mm"] = vec(pose.position_mm);
  j["view"] = vec(pose.view);
  j["up"] = vec(pose.up);
  j["fov_deg"] = pose.fov_deg;
  j["mode"] = mode_name(nav);
  j["direction"] = direction_name(nav);
  j["dfb_mm"] = camera_dfb_mm(nav.camera, world);
  j["dfs_mm"] = camera_dfs_mm(nav.camera, world);
  j["speed_mm_s"] = camera_speed_mm_s(nav);
  j["preset"] = nav.transfer_from_file ? std::string("file") : std::string(transfer_preset_name(nav.settings.preset));
  j["findings"] = nav.findings.marks.size();
  return j.dump(2) + "\n";
}

}  // namespace skelnav::viewer
