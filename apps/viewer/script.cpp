#include "script.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "skelnav/core/error.hpp"
#include "skelnav/core/json_document.hpp"
#include "skelnav/render/transfer_function.hpp"  // preset names
#include "slices.hpp"                             // plane names

namespace skelnav::viewer {

namespace {

const std::set<std::string>& known_keys() {
  static const std::set<std::string> keys{"w", "a", "s", "d", "q", "e", "x", "up", "down", "left", "right",
                                          "pageup", "pagedown", "space", "r", "n"};
  return keys;
}

EventType parse_type(const std::string& t, const std::string& where) {
  if (t == "mouse_move") return EventType::kMouseMove;
  if (t == "mouse_down") return EventType::kMouseDown;
  if (t == "mouse_up") return EventType::kMouseUp;
  if (t == "double_click") return EventType::kDoubleClick;
  if (t == "key_down") return EventType::kKeyDown;
  if (t == "key_up") return EventType::kKeyUp;
  if (t == "mark") return EventType::kMark;
  if (t == "preset") return EventType::kPreset;
  if (t == "jump") return EventType::kJumpToFinding;
  if (t == "overview_pick") return EventType::kOverviewPick;
  if (t == "window_level") return EventType::kWindowLevel;
  if (t == "ray_length") return EventType::kRayLength;
  if (t == "slice_click") return EventType::kSliceClick;
  if (t == "slice_scroll") return EventType::kSliceScroll;
  if (t == "seed") return EventType::kSeed;
  if (t == "auto_lumen") return EventType::kAutoLumen;
  if (t == "region_mask") return EventType::kRegionMask;
  if (t == "next_patch") return EventType::kNextPatch;
  throw InputError(where + ": unknown event type \"" + t +
                   "\" (known: mouse_move, mouse_down, mouse_up, double_click, key_down, key_up, mark, preset, "
                   "jump, overview_pick, window_level, ray_length, slice_click, slice_scroll, seed, auto_lumen, "
                   "region_mask, next_patch)");
}

MouseButton parse_button(const std::string& b, const std::string& where) {
  if (b == "left") return MouseButton::kLeft;
  if (b == "middle") return MouseButton::kMiddle;
  if (b == "right") return MouseButton::kRight;
  throw InputError(where + ": unknown button \"" + b + "\" (use left, middle or right)");
}

const std::set<std::string> kScriptFields{"format", "version", "fps", "events"};
const std::set<std::string> kEventFields{"frame", "type", "x",     "y",      "inside", "button",
                                         "key",   "name", "index", "window", "level",  "mm",
                                         "plane", "steps", "ijk", "file"};

// A field not in `known`: an error naming it and the known ones.
void require_known_fields(const nlohmann::json& object, const std::set<std::string>& known, const std::string& at) {
  for (const auto& [key, value] : object.items()) {
    if (known.count(key)) continue;
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw InputError(at + ": unknown field \"" + key + "\" (known: " + list + ")");
  }
}

}  // namespace

InputScript parse_input_script(const std::string& text, const std::string& where) {
  // (Depth-limited, numbers within double's range: core/json_document.hpp.)
  const nlohmann::json j = parse_json_document(text, where);
  InputScript script;
  const nlohmann::json* events = &j;
  if (j.is_object()) {
    require_known_fields(j, kScriptFields, where);
    if (j.contains("format") && j["format"] != "skelnav-viewer-script")
      throw InputError(where + ": \"format\" must be \"skelnav-viewer-script\"");
    if (j.contains("version") && j["version"] != 1)
      throw InputError(where + ": \"version\" " + j["version"].dump() + " is not one this viewer reads (1)");
    if (j.contains("fps")) {
      if (!j["fps"].is_number() || j["fps"].get<double>() <= 0) throw InputError(where + ": \"fps\" must be > 0");
      script.fps = j["fps"].get<double>();
    }
    if (!j.contains("events")) throw InputError(where + " has no \"events\" array");
    events = &j["events"];
  }
  if (!events->is_array()) throw InputError(where + ": the events must be a JSON array");
  int n = 0;
  for (const auto& e : *events) {
    const std::string at = where + ", event " + std::to_string(n++);
    if (!e.is_object() || !e.contains("type") || !e["type"].is_string())
      throw InputError(at + " needs a \"type\" string");
    // A misspelt field ("butt" for "button") would otherwise be dropped without a word.
    require_known_fields(e, kEventFields, at);
    try {
      ScriptEvent se;
      if (e.contains("frame") && !e["frame"].is_number_integer())
        throw InputError(at + ": \"frame\" must be a whole number (the frame it happens at, from 0)");
      const int64_t frame = e.value("frame", int64_t{0});
      if (frame < 0 || frame > kMaxScriptFrame)
        throw InputError(at + ": \"frame\" " + std::to_string(frame) + " is not in 0.." + std::to_string(kMaxScriptFrame) +
                         " (an hour at 30 frames/s)");
      se.frame = static_cast<int>(frame);
      ViewerEvent& ev = se.event;
      ev.type = parse_type(e["type"].get<std::string>(), at);
      ev.x = e.value("x", 0.0);
      ev.y = e.value("y", 0.0);
      ev.inside = e.value("inside", true);
      // A position over the view (or the overview) is normalised: beyond [-1, 1] it would
      // be off the view, and a mark there would land on some other wall point.
      if (ev.inside && ev.type != EventType::kWindowLevel && ev.type != EventType::kRayLength &&
          !(std::abs(ev.x) <= 1 && std::abs(ev.y) <= 1))
        throw InputError(at + ": \"x\" and \"y\" are positions over the view, from -1 to 1 (give \"inside\": false "
                         "for a cursor off the view)");
      if (e.contains("button")) ev.button = parse_button(e["button"].get<std::string>(), at);
      if (ev.type == EventType::kKeyDown || ev.type == EventType::kKeyUp) {
        ev.key = e.value("key", "");
        std::transform(ev.key.begin(), ev.key.end(), ev.key.begin(), [](unsigned char c) { return std::tolower(c); });
        if (!known_keys().count(ev.key))
          throw InputError(at + ": unknown key \"" + ev.key + "\" (known: w a s d q e x up down left right pageup " +
                           "pagedown space r)");
      }
      ev.text = e.value("name", "");
      if (ev.type == EventType::kPreset && ev.text.empty()) throw InputError(at + ": a preset event needs \"name\"");
      if (ev.type == EventType::kPreset && ev.text != "file") {  // "file": the --transfer file's function
        try {
          parse_transfer_preset(ev.text);
        } catch (const InputError& bad) {
          throw InputError(at + ": " + bad.what());
        }
      }
      ev.index = e.value("index", -1);
      if (ev.type == EventType::kJumpToFinding && ev.index < 0)
        throw InputError(at + ": a jump event needs \"index\" >= 0 (the finding's number, from 0)");
      if (ev.type == EventType::kWindowLevel) {
        if (!e.contains("window") || !e.contains("level"))
          throw InputError(at + ": a window_level event needs \"window\" and \"level\" (HU)");
        ev.x = e["window"].get<double>();
        ev.y = e["level"].get<double>();
        if (!(ev.x > 0) || !std::isfinite(ev.x) || !std::isfinite(ev.y))
          throw InputError(at + ": a window_level event needs a \"window\" > 0 and a finite \"level\" (HU)");
      }
      if (ev.type == EventType::kSliceClick || ev.type == EventType::kSliceScroll) {
        if (!e.contains("plane") || !e["plane"].is_string())
          throw InputError(at + ": a " + e["type"].get<std::string>() + " event needs \"plane\": axial, coronal or sagittal");
        try {
          ev.plane = static_cast<int>(parse_slice_plane(e["plane"].get<std::string>()));
        } catch (const InputError& bad) {
          throw InputError(at + ": " + bad.what());
        }
        if (ev.type == EventType::kSliceClick && (!e.contains("x") || !e.contains("y")))
          throw InputError(at + ": a slice_click event needs \"x\" and \"y\" (normalised over the slice, -1 to 1, y up)");
        if (ev.type == EventType::kSliceScroll) {
          if (!e.contains("steps") || !e["steps"].is_number_integer())
            throw InputError(at + ": a slice_scroll event needs whole \"steps\" (slices; negative: the other way)");
          ev.index = e["steps"].get<int>();
        }
      }
      if (ev.type == EventType::kSeed) {
        if (!e.contains("ijk") || !e["ijk"].is_array() || e["ijk"].size() != 3)
          throw InputError(at + ": a seed event needs \"ijk\": [i, j, k] (voxel indices)");
        for (int a = 0; a < 3; ++a) {
          if (!e["ijk"][a].is_number_integer()) throw InputError(at + ": \"ijk\" holds whole voxel indices");
          ev.ijk[static_cast<size_t>(a)] = e["ijk"][a].get<int64_t>();
        }
      }
      if (ev.type == EventType::kRegionMask) {
        if (!e.contains("file") || !e["file"].is_string() || e["file"].get<std::string>().empty())
          throw InputError(at + ": a region_mask event needs \"file\": the mask's path");
        ev.text = e["file"].get<std::string>();
      }
      if (ev.type == EventType::kRayLength) {
        if (!e.contains("mm") || !(e["mm"].get<double>() >= 0))
          throw InputError(at + ": a ray_length event needs \"mm\" >= 0 (0: unlimited)");
        ev.x = e["mm"].get<double>();
      }
      script.events.push_back(std::move(se));
    } catch (const nlohmann::json::exception& ex) {
      throw InputError(at + " has a field of the wrong type: " + ex.what());
    }
  }
  std::stable_sort(script.events.begin(), script.events.end(),
                   [](const ScriptEvent& a, const ScriptEvent& b) { return a.frame < b.frame; });
  return script;
}

InputScript read_input_script(const std::filesystem::path& path) {
  return parse_input_script(read_text_file(path, "script"), "script " + path.string());
}

std::vector<ViewerEvent> events_of_frame(const InputScript& script, int frame) {
  std::vector<ViewerEvent> out;
  for (const ScriptEvent& e : script.events)
    if (e.frame == frame) out.push_back(e.event);
  return out;
}

}  // namespace skelnav::viewer
