#pragma once
// The viewer's input, independent of SDL: the events the window produces (or a script
// replays), the state they leave behind (buttons held, cursor offset, one-shot
// requests), and the controls of the paper's §3-4:
//   hold left = forward, hold right = backward, middle = stop; the cursor's offset from
//   the centre of the view yaws (x) and pitches (y) while a button is held;
//   double click = automatic fly-through; another click hands control back.
//   Keys: W/Up forward, S/Down backward, A/Left yaw left, D/Right yaw right,
//   Q/PageUp pitch up, E/PageDown pitch down, Space automatic on/off, R reverse direction,
//   X stop (like the middle button).
// View coordinates are normalised: x in [-1, 1] left to right, y in [-1, 1] bottom to top,
// (0, 0) at the centre of the endoscopic view, whatever the window's size.

#include <array>
#include <cstdint>
#include <string>

namespace skelnav::viewer {

enum class MouseButton { kLeft, kMiddle, kRight };

enum class EventType {
  kMouseMove,     // x, y: cursor in the view (outside the view: `inside` false)
  kMouseDown,     // button (x, y when given)
  kMouseUp,       // button
  kDoubleClick,   // the second press of a double click (button left)
  kKeyDown,       // key: "w", "a", "s", "d", "q", "e", "x", "up", "down", "left", "right",
  kKeyUp,         //      "pageup", "pagedown", "space", "r"
  kMark,          // mark the wall point seen at view position (x, y); text = name (optional)
  kPreset,        // text = transfer-function preset name, or "file" (the --transfer file's)
  kJumpToFinding, // index = finding number (0-based)
  kOverviewPick,  // x, y: normalised position in the overview panel (as the view)
  kWindowLevel,   // x = window, y = level (HU)
  kRayLength,     // x = how far rays reach from the camera (mm; 0: unlimited)
  // The reading workflow (workflow.hpp):
  kSliceClick,    // plane; x, y normalised over that slice's picture ([-1, 1], y up): seed there
  kSliceScroll,   // plane; index = steps (slices, + toward the higher index of the slice's axis)
  kSeed,          // ijk: seed the region at that voxel (as a click on it)
  kAutoLumen,     // the region: all air inside the body
  kRegionMask,    // text = a mask file on the scan's grid: the region
  kNextPatch,     // fly to the next missed patch of the wall (tour.hpp)
};

struct ViewerEvent {
  EventType type = EventType::kMouseMove;
  MouseButton button = MouseButton::kLeft;
  double x = 0, y = 0;
  bool inside = true;      // kMouseMove: the cursor is over the endoscopic view
  std::string key;
  std::string text;
  int index = -1;
  int plane = 0;                       // kSliceClick, kSliceScroll: 0 axial, 1 coronal, 2 sagittal
  std::array<int64_t, 3> ijk{0, 0, 0};  // kSeed
};

/// What the controls hold between frames.
struct InputState {
  bool mouse_left = false, mouse_middle = false, mouse_right = false;  // held, pressed in the view
  bool key_forward = false, key_backward = false, key_stop = false;
  bool key_yaw_left = false, key_yaw_right = false, key_pitch_up = false, key_pitch_down = false;
  double cursor_x = 0, cursor_y = 0;  // last cursor position in the view (normalised)
  bool cursor_inside = false;
  bool swallow_press = false;         // the click that left automatic mode moves nothing until released
  // One-shot requests, cleared by the frame that consumes them:
  bool toggle_automatic = false;
  bool reverse_direction = false;
};

/// What the camera is asked to do this frame, in the camera model's terms.
struct ControlDemand {
  bool forward = false;
  bool backward = false;
  bool stop = false;
  double yaw = 0;    // [-1, 1]: +1 = cursor at the right edge (turn right)
  double pitch = 0;  // [-1, 1]: +1 = cursor at the top edge (look up)
  bool toggle_automatic = false;
  bool reverse_direction = false;
};

/// Updates `state` with a mouse or key event (other event types are ignored here).
/// `automatic` is the camera's current mode: a press while automatic hands control back
/// (toggle request) and is swallowed; a double click while manual asks for automatic.
void apply_input_event(InputState& state, const ViewerEvent& event, bool automatic);

/// The demand of the current state; clears the one-shot requests.
/// Mouse: the cursor offset steers only while a mouse button is held. Keys add a steering
/// of +-0.5. Forward and backward held together cancel; stop (middle / X) overrides both.
ControlDemand take_control_demand(InputState& state);

/// True when the user is moving the camera (a button or a motion key held).
bool controls_active(const InputState& state);

}  // namespace skelnav::viewer
