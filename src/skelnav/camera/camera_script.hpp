#pragma once
// Recorded input and its replay: a JSON timeline of user events replayed through the
// camera model at a frame rate, giving one pose per frame (docs/camera.md).
//
// Script (format "skelnav-camera-script", version 1):
//   {"format": "skelnav-camera-script", "version": 1,
//    "duration_s": 12.0,                       // optional; default: last event + 2 s
//    "start": {"position_mm": [x,y,z], "view": [x,y,z]},   // optional; default: path start
//    "params": {"fly_speed_mm_s": 30, "look_mode": "first_disappear", ...},  // optional
//    "events": [
//      {"t_s": 0.0, "event": "forward_down"},  // forward_down/_up, backward_down/_up, stop_down/_up
//      {"t_s": 1.5, "event": "cursor", "x": 0.3, "y": -0.1},   // cursor offset in [-1, 1]^2
//      {"t_s": 4.0, "event": "toggle_automatic"},
//      {"t_s": 6.0, "event": "reverse_direction"}]}
// Events may come in any order (stably sorted by time). An event at time t acts from the
// first internal step starting at or after t. Unknown keys are errors (typos must not pass).
//
// Poses (format "skelnav-camera-poses", version 1): one record per frame n at t = n / fps,
// n = 0 .. floor(duration * fps): t_s, position_mm, view, up, mode ("manual"/"automatic"),
// dfb_mm (trilinear DFB at the camera), dfs_mm (distance from source, see camera_dfs_mm),
// arc_mm (nearest/current flight-path arc), speed_mm_s; plus fps, fov_deg, the resolved
// parameters and a summary (min DFB, largest view change per frame).
// Doubles are written in shortest round-trip form: same script => byte-identical file.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "skelnav/camera/camera_model.hpp"

namespace skelnav {

enum class CameraEventType {
  forward_down, forward_up, backward_down, backward_up, stop_down, stop_up, cursor, toggle_automatic,
  reverse_direction
};

struct CameraEvent {
  double t_s = 0;
  CameraEventType type = CameraEventType::forward_down;
  double x = 0, y = 0;   // cursor only
};

struct CameraScript {
  std::vector<CameraEvent> events;      // sorted by t_s (stable)
  std::optional<double> duration_s;
  std::optional<Vec3> start_position_mm;
  std::optional<Vec3> start_view;
  std::string params_json;              // the "params" object as JSON text; "" when absent
};

/// Parses a script; InputError with the JSON path of the problem (e.g. "events[3].t_s: must be >= 0").
CameraScript parse_camera_script(std::string_view json_text);
/// Reads and parses a script file; InputError when it cannot be read.
CameraScript read_camera_script(const std::filesystem::path& path);

/// Applies a script's "params" overrides to params (InputError for unknown names / bad values).
void apply_script_params(const CameraScript& script, CameraParams& params);

/// Sets or clears CameraParams fields from JSON text {"name": value, ...} (as in a script).
void apply_camera_params_json(std::string_view json_text, CameraParams& params);

/// One frame of a replay.
struct CameraFrame {
  double t_s = 0;
  CameraPose pose;
  CameraMode mode = CameraMode::manual;
  double dfb_mm = 0;
  double dfs_mm = -1;
  double arc_mm = 0;
  double speed_mm_s = 0;
};

struct ReplayOptions {
  double fps = 30;
  std::optional<double> duration_s;       // overrides the script's
  /// Initial flight direction; away_from_source also starts at the source end of the path
  /// (facing away from it) unless the script gives a start.
  PathDirection direction = PathDirection::toward_source;
};

/// Replays events from the script's start (else the path end given by options.direction).
/// Cost: duration / time_step internal steps. Deterministic.
std::vector<CameraFrame> replay_camera_script(const CameraScript& script, const CameraWorld& world,
                                              const CameraParams& params, const ReplayOptions& options);

/// A pure fly-through: toggles automatic at t = 0 and flies until the end of the path is
/// reached and the camera has stopped (or duration_s, when given).
std::vector<CameraFrame> replay_fly_through(const CameraWorld& world, const CameraParams& params,
                                            PathDirection direction, const ReplayOptions& options);

/// Empty when the fly-through `frames` (one direction) ended at the path's end it flew
/// toward (within max(1 mm, 1% of the path's DFS range)); otherwise a "note: ..." line saying
/// where the camera stopped, short of it, and how much of the path it left unflown.
std::string unfinished_flight_note(const FlightPath& path, const std::vector<CameraFrame>& frames,
                                   PathDirection direction);

/// Manual state at rest at the path end a flight in `direction` starts from, facing along it
/// (initial_camera_state for toward_source).
CameraState start_of_flight(const CameraWorld& world, const CameraParams& params, PathDirection direction);

/// The poses file text (see above).
std::string camera_frames_to_json(const std::vector<CameraFrame>& frames, const CameraWorld& world,
                                  const CameraParams& params, double fps);

/// Largest angle (deg) between consecutive frames' view vectors.
double max_view_change_deg(const std::vector<CameraFrame>& frames);

}  // namespace skelnav
