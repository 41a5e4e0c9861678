// Camera scripts (JSON timelines of input events), their replay, and the poses file.
// Sections: JSON helpers · parameters from JSON · script parsing · replay · poses JSON.

#include "skelnav/camera/camera_script.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelnav/core/error.hpp"
#include "skelnav/core/json_document.hpp"
#include "skelnav/core/number_text.hpp"

namespace skelnav {

namespace {

using nlohmann::json;

// ---------------------------------------------------------------- JSON helpers

double number_at(const json& j, const std::string& where) {
  if (!j.is_number()) throw InputError(where + ": must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InputError(where + ": must be finite");
  return v;
}

Vec3 vec3_at(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw InputError(where + ": must be an array of 3 numbers [x, y, z]");
  return {number_at(j[0], where + "[0]"), number_at(j[1], where + "[1]"), number_at(j[2], where + "[2]")};
}

struct NamedEvent {
  const char* name;
  CameraEventType type;
};
constexpr NamedEvent kEvents[] = {
    {"forward_down", CameraEventType::forward_down},   {"forward_up", CameraEventType::forward_up},
    {"backward_down", CameraEventType::backward_down}, {"backward_up", CameraEventType::backward_up},
    {"stop_down", CameraEventType::stop_down},         {"stop_up", CameraEventType::stop_up},
    {"cursor", CameraEventType::cursor},               {"toggle_automatic", CameraEventType::toggle_automatic},
    {"reverse_direction", CameraEventType::reverse_direction},
};

std::string event_names() {
  std::string out;
  for (const auto& e : kEvents) out += (out.empty() ? "" : ", ") + std::string(e.name);
  return out;
}

// ---------------------------------------------------------------- parameters from JSON

struct NamedParam {
  const char* name;
  double CameraParams::*field;
};
constexpr NamedParam kParams[] = {
    {"user_force_mm_s2", &CameraParams::user_force_mm_s2},
    {"viscosity_per_s", &CameraParams::viscosity_per_s},
    {"stop_brake_per_s", &CameraParams::stop_brake_per_s},
    {"repulsion_cs_mm2_s2", &CameraParams::repulsion_cs_mm2_s2},
    {"rho_voxels", &CameraParams::rho_voxels},
    {"safety_margin_mm", &CameraParams::safety_margin_mm},
    {"bounce_restitution", &CameraParams::bounce_restitution},
    {"yaw_torque_rad_s2", &CameraParams::yaw_torque_rad_s2},
    {"pitch_torque_rad_s2", &CameraParams::pitch_torque_rad_s2},
    {"yaw_damping_per_s", &CameraParams::yaw_damping_per_s},
    {"pitch_damping_per_s", &CameraParams::pitch_damping_per_s},
    {"cursor_dead_zone", &CameraParams::cursor_dead_zone},
    {"rebase_pitch_deg", &CameraParams::rebase_pitch_deg},
    {"level_time_s", &CameraParams::level_time_s},
    {"time_step_s", &CameraParams::time_step_s},
    {"fly_speed_mm_s", &CameraParams::fly_speed_mm_s},
    {"speed_time_s", &CameraParams::speed_time_s},
    {"look_ahead_mm", &CameraParams::look_ahead_mm},
    {"max_look_mm", &CameraParams::max_look_mm},
    {"view_smoothing_s", &CameraParams::view_smoothing_s},
    {"max_turn_deg_s", &CameraParams::max_turn_deg_s},
    {"look_update_s", &CameraParams::look_update_s},
    {"visibility_dfb_mm", &CameraParams::visibility_dfb_mm},
    {"fov_deg", &CameraParams::fov_deg},
};

void apply_params_object(const json& obj, CameraParams& params, const std::string& where) {
  if (!obj.is_object()) throw InputError(where + ": must be an object of camera parameters");
  for (const auto& [key, value] : obj.items()) {
    const std::string at = where + "." + key;
    if (key == "look_mode") {
      if (value == "ahead")
        params.look_mode = LookMode::ahead;
      else if (value == "first_disappear")
        params.look_mode = LookMode::first_disappear;
      else
        throw InputError(at + ": must be \"ahead\" or \"first_disappear\"");
      continue;
    }
    if (key == "vertical") {
      params.vertical = vec3_at(value, at);
      continue;
    }
    bool found = false;
    for (const auto& p : kParams) {
      if (key == p.name) {
        params.*(p.field) = number_at(value, at);
        found = true;
        break;
      }
    }
    if (!found) {
      std::string names = "look_mode, vertical";
      for (const auto& p : kParams) names += std::string(", ") + p.name;
      throw InputError(at + ": unknown camera parameter; known: " + names);
    }
  }
  validate_camera_params(params);
}

json parse_json(std::string_view text, const std::string& what) { return parse_json_document(text, what); }

// A script's times are bounded, so a typo (an event at 1e6 s) cannot make a replay run for
// days: a reading session is minutes; an hour at 30 fps is 108,000 poses.
constexpr double kMaxScriptSeconds = 3600;

double script_seconds_at(const json& j, const std::string& where) {
  const double t = number_at(j, where);
  if (!(t <= kMaxScriptSeconds))
    throw InputError(where + ": " + number_text(t) + " s is beyond the longest script skelnav replays (" +
                     number_text(kMaxScriptSeconds) + " s); split the recording");
  return t;
}

// ---------------------------------------------------------------- replay helpers

CameraFrame record(const CameraState& s, const CameraWorld& world, const CameraParams& params, double t_s) {
  CameraFrame f;
  f.t_s = t_s;
  f.pose = camera_pose(s, params);
  f.mode = s.mode;
  f.dfb_mm = camera_dfb_mm(s, world);
  f.dfs_mm = camera_dfs_mm(s, world);
  if (!world.path.points_mm.empty())
    f.arc_mm = (s.mode == CameraMode::automatic && s.phase == AutoPhase::on_path)
                   ? s.arc_mm
                   : world.path.nearest_arc_mm(s.position_mm);
  f.speed_mm_s = norm(s.momentum_mm_s);
  return f;
}

int64_t step_of_time(double t_s, double dt, bool round_up) {
  const double q = t_s / dt;
  return static_cast<int64_t>(round_up ? std::ceil(q - 1e-9) : std::floor(q + 1e-9));
}

void apply_event(const CameraEvent& e, CameraInput& held, CameraState& s, const CameraWorld& world,
                 const CameraParams& params) {
  switch (e.type) {
    case CameraEventType::forward_down: held.forward = true; break;
    case CameraEventType::forward_up: held.forward = false; break;
    case CameraEventType::backward_down: held.backward = true; break;
    case CameraEventType::backward_up: held.backward = false; break;
    case CameraEventType::stop_down: held.stop = true; break;
    case CameraEventType::stop_up: held.stop = false; break;
    case CameraEventType::cursor:
      held.cursor_x = e.x;
      held.cursor_y = e.y;
      break;
    case CameraEventType::toggle_automatic:
    case CameraEventType::reverse_direction: {
      CameraInput press = held;
      press.toggle_automatic = e.type == CameraEventType::toggle_automatic;
      press.reverse_direction = e.type == CameraEventType::reverse_direction;
      advance_camera_steps(s, press, 0, world, params);   // acts on the press, no time passes
      break;
    }
  }
}

double frame_time(int64_t n, double fps) { return static_cast<double>(n) / fps; }

}  // namespace

// ---------------------------------------------------------------- public: parameters

void apply_camera_params_json(std::string_view json_text, CameraParams& params) {
  apply_params_object(parse_json(json_text, "camera parameters"), params, "params");
}

void apply_script_params(const CameraScript& script, CameraParams& params) {
  if (!script.params_json.empty()) apply_camera_params_json(script.params_json, params);
}

// ---------------------------------------------------------------- public: scripts

CameraScript parse_camera_script(std::string_view json_text) {
  const json doc = parse_json(json_text, "camera script");
  if (!doc.is_object()) throw InputError("camera script: must be a JSON object with an \"events\" array");
  CameraScript script;
  for (const auto& [key, value] : doc.items()) {
    if (key == "format") {
      if (value != "skelnav-camera-script")
        throw InputError("camera script: format must be \"skelnav-camera-script\"");
    } else if (key == "version") {
      if (value != 1) throw InputError("camera script: version must be 1");
    } else if (key == "duration_s") {
      const double d = script_seconds_at(value, "duration_s");
      if (!(d > 0)) throw InputError("duration_s: must be > 0");
      script.duration_s = d;
    } else if (key == "start") {
      if (!value.is_object()) throw InputError("start: must be {\"position_mm\": [x,y,z], \"view\": [x,y,z]}");
      for (const auto& [k, v] : value.items()) {
        if (k == "position_mm")
          script.start_position_mm = vec3_at(v, "start.position_mm");
        else if (k == "view")
          script.start_view = vec3_at(v, "start.view");
        else
          throw InputError("start." + k + ": unknown key (expected position_mm, view)");
      }
      if (!script.start_position_mm) throw InputError("start: needs position_mm");
      if (script.start_view && norm(*script.start_view) == 0) throw InputError("start.view: must be nonzero");
    } else if (key == "params") {
      CameraParams probe;
      apply_params_object(value, probe, "params");   // validates names and values now
      script.params_json = value.dump();
    } else if (key == "events") {
      if (!value.is_array()) throw InputError("events: must be an array");
      for (size_t i = 0; i < value.size(); ++i) {
        const json& ev = value[i];
        const std::string at = "events[" + std::to_string(i) + "]";
        if (!ev.is_object()) throw InputError(at + ": must be an object {\"t_s\": .., \"event\": ..}");
        CameraEvent e;
        bool has_t = false, has_type = false, has_x = false, has_y = false;
        for (const auto& [k, v] : ev.items()) {
          if (k == "t_s") {
            e.t_s = script_seconds_at(v, at + ".t_s");
            if (e.t_s < 0) throw InputError(at + ".t_s: must be >= 0");
            has_t = true;
          } else if (k == "event") {
            if (!v.is_string()) throw InputError(at + ".event: must be a string (" + event_names() + ")");
            const std::string name = v.get<std::string>();
            for (const auto& ne : kEvents)
              if (name == ne.name) e.type = ne.type, has_type = true;
            if (!has_type) throw InputError(at + ".event: unknown event \"" + name + "\"; known: " + event_names());
          } else if (k == "x") {
            e.x = number_at(v, at + ".x");
            has_x = true;
          } else if (k == "y") {
            e.y = number_at(v, at + ".y");
            has_y = true;
          } else {
            throw InputError(at + "." + k + ": unknown key (expected t_s, event, and x, y for a cursor event)");
          }
        }
        if (!has_t) throw InputError(at + ": needs t_s (seconds)");
        if (!has_type) throw InputError(at + ": needs event (" + event_names() + ")");
        if (e.type == CameraEventType::cursor) {
          if (!has_x || !has_y) throw InputError(at + ": a cursor event needs x and y in [-1, 1]");
          if (std::fabs(e.x) > 1 || std::fabs(e.y) > 1)
            throw InputError(at + ": cursor offset (" + number_text(e.x) + ", " + number_text(e.y) +
                             ") must lie in [-1, 1]^2");
        } else if (has_x || has_y) {
          throw InputError(at + ": x and y belong to cursor events only");
        }
        script.events.push_back(e);
      }
    } else {
      throw InputError("camera script: unknown key \"" + key +
                       "\" (expected format, version, duration_s, start, params, events)");
    }
  }
  std::stable_sort(script.events.begin(), script.events.end(),
                   [](const CameraEvent& a, const CameraEvent& b) { return a.t_s < b.t_s; });
  return script;
}

CameraScript read_camera_script(const std::filesystem::path& path) {
  const std::string text = read_text_file(path, "camera script");
  try {
    return parse_camera_script(text);
  } catch (const InputError& e) {
    throw InputError(path.string() + ": " + e.what());
  }
}

// ---------------------------------------------------------------- public: replay

CameraState start_of_flight(const CameraWorld& world, const CameraParams& params, PathDirection direction) {
  CameraState state = initial_camera_state(world, params);
  if (direction == PathDirection::toward_source || world.path.points_mm.empty()) return state;
  // Start at the other end, looking the other way.
  const double far_arc = state.arc_mm > 0 ? 0.0 : world.path.length_mm();
  const Vec3 view = view_along_path(world.path, far_arc, far_arc > 0 ? -1.0 : 1.0, params);
  state = camera_state_at(world, params, world.path.point_at(far_arc), view);
  state.arc_mm = far_arc;
  state.direction = direction;
  return state;
}

std::vector<CameraFrame> replay_camera_script(const CameraScript& script, const CameraWorld& world,
                                              const CameraParams& params, const ReplayOptions& options) {
  validate_camera_params(params);
  if (!(options.fps > 0) || !std::isfinite(options.fps)) throw InputError("fps must be > 0");
  double duration = 2.0;
  if (!script.events.empty()) duration = script.events.back().t_s + 2.0;
  if (script.duration_s) duration = *script.duration_s;
  if (options.duration_s) duration = *options.duration_s;
  if (!(duration >= 0) || !std::isfinite(duration)) throw InputError("duration must be >= 0 seconds");

  CameraState state = start_of_flight(world, params, options.direction);
  if (script.start_position_mm) {
    state = camera_state_at(world, params, *script.start_position_mm, script.start_view.value_or(state.view));
    state.direction = options.direction;
  }
  const double dt = params.time_step_s;
  const int64_t frames = static_cast<int64_t>(std::floor(duration * options.fps + 1e-9)) + 1;
  std::vector<CameraFrame> out;
  out.reserve(static_cast<size_t>(frames));
  CameraInput held;
  size_t next = 0;
  for (int64_t n = 0; n < frames; ++n) {
    const double t = frame_time(n, options.fps);
    const int64_t frame_step = step_of_time(t, dt, false);
    while (true) {
      const int64_t event_step = next < script.events.size()
                                     ? step_of_time(script.events[next].t_s, dt, true)
                                     : std::numeric_limits<int64_t>::max();
      if (event_step <= state.steps && event_step <= frame_step) {
        apply_event(script.events[next++], held, state, world, params);
        continue;
      }
      if (state.steps >= frame_step) break;
      advance_camera_steps(state, held, std::min(frame_step, event_step) - state.steps, world, params);
    }
    out.push_back(record(state, world, params, t));
  }
  return out;
}

std::string unfinished_flight_note(const FlightPath& path, const std::vector<CameraFrame>& frames,
                                   PathDirection direction) {
  if (path.dfs_mm.empty() || frames.empty()) return "";
  const auto [lo, hi] = std::minmax_element(path.dfs_mm.begin(), path.dfs_mm.end());
  const bool toward = direction == PathDirection::toward_source;
  const double goal = toward ? *lo : *hi, start = toward ? *hi : *lo;
  const double reached = frames.back().dfs_mm;
  const double short_mm = std::fabs(goal - reached);
  if (short_mm <= std::max(1.0, 0.01 * (*hi - *lo))) return "";
  return "note: the camera stopped at DFS " + number_text(reached, 4) + " mm, " + number_text(short_mm, 4) +
         " mm short of the path's end at DFS " + number_text(goal, 4) + " mm (it flew from DFS " +
         number_text(start, 4) + "); the rest of the path was not flown: the lumen there is narrower than the "
         "camera can pass, or the flight ran out of time";
}

std::vector<CameraFrame> replay_fly_through(const CameraWorld& world, const CameraParams& params,
                                            PathDirection direction, const ReplayOptions& options) {
  validate_camera_params(params);
  if (world.path.points_mm.empty()) throw InputError("the flight path is empty; nothing to fly along");
  if (!(options.fps > 0) || !std::isfinite(options.fps)) throw InputError("fps must be > 0");
  CameraState state = start_of_flight(world, params, direction);
  CameraInput press;
  press.toggle_automatic = true;
  advance_camera_steps(state, press, 0, world, params);
  const CameraInput idle;
  const double dt = params.time_step_s;
  const double cap_s = options.duration_s ? *options.duration_s
                                          : 3.0 * world.path.length_mm() / params.fly_speed_mm_s + 10.0;
  std::vector<CameraFrame> out;
  for (int64_t n = 0;; ++n) {
    const double t = frame_time(n, options.fps);
    if (t > cap_s + 1e-9) break;
    const int64_t frame_step = step_of_time(t, dt, false);
    if (frame_step > state.steps) advance_camera_steps(state, idle, frame_step - state.steps, world, params);
    out.push_back(record(state, world, params, t));
    if (!options.duration_s && state.phase == AutoPhase::on_path && state.arc_speed_mm_s == 0 && n > 0) break;
  }
  return out;
}

// ---------------------------------------------------------------- public: poses

double max_view_change_deg(const std::vector<CameraFrame>& frames) {
  double worst = 0;
  for (size_t i = 1; i < frames.size(); ++i) {
    const double c = std::clamp(dot(frames[i - 1].pose.view, frames[i].pose.view), -1.0, 1.0);
    worst = std::max(worst, std::acos(c) * 180.0 / 3.14159265358979323846);
  }
  return worst;
}

std::string camera_frames_to_json(const std::vector<CameraFrame>& frames, const CameraWorld& world,
                                  const CameraParams& params, double fps) {
  using ojson = nlohmann::ordered_json;   // keys in the documented order
  const ResolvedCameraParams r = resolve_camera_params(world, params);
  ojson doc;
  doc["format"] = "skelnav-camera-poses";
  doc["version"] = 1;
  doc["fps"] = fps;
  doc["fov_deg"] = params.fov_deg;
  doc["time_step_s"] = params.time_step_s;
  doc["resolved"] = {{"rho_mm", r.rho_mm},
                     {"repulsion_cs_mm2_s2", r.cs_mm2_s2},
                     {"safety_margin_mm", r.margin_mm},
                     {"visibility_dfb_mm", r.visibility_mm}};
  double min_dfb = frames.empty() ? 0.0 : frames.front().dfb_mm;
  for (const auto& f : frames) min_dfb = std::min(min_dfb, f.dfb_mm);
  doc["summary"] = {{"frames", frames.size()},
                    {"duration_s", frames.empty() ? 0.0 : frames.back().t_s},
                    {"min_dfb_mm", min_dfb},
                    {"max_view_change_deg", max_view_change_deg(frames)},
                    {"path_length_mm", world.path.length_mm()}};
  auto v3 = [](const Vec3& v) { return ojson::array({v.x, v.y, v.z}); };
  ojson list = ojson::array();
  for (const auto& f : frames) {
    list.push_back({{"t_s", f.t_s},
                    {"position_mm", v3(f.pose.position_mm)},
                    {"view", v3(f.pose.view)},
                    {"up", v3(f.pose.up)},
                    {"mode", f.mode == CameraMode::automatic ? "automatic" : "manual"},
                    {"dfb_mm", f.dfb_mm},
                    {"dfs_mm", f.dfs_mm},
                    {"arc_mm", f.arc_mm},
                    {"speed_mm_s", f.speed_mm_s}});
  }
  doc["frames"] = std::move(list);
  return doc.dump(1) + "\n";
}

}  // namespace skelnav
