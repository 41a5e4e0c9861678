#pragma once
// Input scripts for the headless mode (--script events.json --frames N): a timeline of
// viewer events replayed at fixed frames, so a run is reproducible (docs/viewer.md):
//   {"format": "skelnav-viewer-script", "version": 1, "fps": 30,
//    "events": [{"frame": 0, "type": "mouse_down", "button": "left", "x": 0.2, "y": 0},
//               {"frame": 45, "type": "mouse_up", "button": "left"}, ...]}
// (a bare array of events is accepted too). Types: mouse_move, mouse_down, mouse_up,
// double_click, key_down, key_up, mark, preset, jump, overview_pick, window_level,
// ray_length; fields as input.hpp's ViewerEvent ("button": left|middle|right, "key", "name",
// "index", "x"/"y", "inside", "window"/"level" for window_level, "mm" for ray_length). Events of frame f are applied,
// in file order, before the camera advances in frame f (frames count from 0).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "input.hpp"

namespace skelnav::viewer {

/// The last frame a script may name (and --frames may ask for): as the fly-through's limit,
/// an hour at 30 frames/s, as camera scripts (3600 s), so a typo cannot start a run of hours.
constexpr int kMaxScriptFrame = 108'000;

struct ScriptEvent {
  int frame = 0;
  ViewerEvent event;
};

struct InputScript {
  std::optional<double> fps;          // frames per second of the timeline (the frame step)
  std::vector<ScriptEvent> events;    // sorted by frame, stable (file order within a frame)
};

/// Parses script text; `where` names the source in messages. Throws InputError saying which
/// event is wrong and why (unknown type, button, key or field; a frame (default 0) that is not
/// whole, negative or past kMaxScriptFrame; a missing field; a version other than 1).
InputScript parse_input_script(const std::string& text, const std::string& where = "script");
InputScript read_input_script(const std::filesystem::path& path);

/// The events of one frame, in order.
std::vector<ViewerEvent> events_of_frame(const InputScript& script, int frame);

}  // namespace skelnav::viewer
