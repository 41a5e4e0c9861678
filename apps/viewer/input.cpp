#include "input.hpp"

#include <algorithm>

namespace skelnav::viewer {

namespace {

bool* key_flag(InputState& s, const std::string& key) {
  if (key == "w" || key == "up") return &s.key_forward;
  if (key == "s" || key == "down") return &s.key_backward;
  if (key == "a" || key == "left") return &s.key_yaw_left;
  if (key == "d" || key == "right") return &s.key_yaw_right;
  if (key == "q" || key == "pageup") return &s.key_pitch_up;
  if (key == "e" || key == "pagedown") return &s.key_pitch_down;
  if (key == "x") return &s.key_stop;
  return nullptr;
}

bool& button_flag(InputState& s, MouseButton b) {
  switch (b) {
    case MouseButton::kLeft: return s.mouse_left;
    case MouseButton::kMiddle: return s.mouse_middle;
    case MouseButton::kRight: return s.mouse_right;
  }
  return s.mouse_left;
}

}  // namespace

void apply_input_event(InputState& s, const ViewerEvent& e, bool automatic) {
  switch (e.type) {
    case EventType::kMouseMove:
      s.cursor_inside = e.inside;
      if (e.inside) {
        s.cursor_x = std::clamp(e.x, -1.0, 1.0);
        s.cursor_y = std::clamp(e.y, -1.0, 1.0);
      }
      break;
    case EventType::kMouseDown:
      s.cursor_inside = true;
      s.cursor_x = std::clamp(e.x, -1.0, 1.0);
      s.cursor_y = std::clamp(e.y, -1.0, 1.0);
      if (automatic) {
        s.toggle_automatic = true;  // another click hands control back
        s.swallow_press = true;
        break;
      }
      if (!s.swallow_press) button_flag(s, e.button) = true;
      break;
    case EventType::kMouseUp:
      button_flag(s, e.button) = false;
      if (!s.mouse_left && !s.mouse_middle && !s.mouse_right) s.swallow_press = false;
      break;
    case EventType::kDoubleClick:
      s.mouse_left = s.mouse_middle = s.mouse_right = false;
      s.swallow_press = true;  // until the button is released
      // A double click always ends in automatic mode: from manual it asks for automatic; while
      // automatic it cancels the hand-back its first press (same frame) may have requested.
      s.toggle_automatic = !automatic;
      break;
    case EventType::kKeyDown:
      if (e.key == "space") {
        s.toggle_automatic = !s.toggle_automatic;
      } else if (e.key == "r") {
        s.reverse_direction = !s.reverse_direction;
      } else if (bool* f = key_flag(s, e.key)) {
        *f = true;
      }
      break;
    case EventType::kKeyUp:
      if (bool* f = key_flag(s, e.key)) *f = false;
      break;
    default:
      break;
  }
}

ControlDemand take_control_demand(InputState& s) {
  ControlDemand d;
  const bool mouse_held = s.mouse_left || s.mouse_right || s.mouse_middle;
  d.stop = s.mouse_middle || s.key_stop;
  const bool fwd = s.mouse_left || s.key_forward;
  const bool back = s.mouse_right || s.key_backward;
  if (!d.stop && fwd != back) {
    d.forward = fwd;
    d.backward = back;
  }
  double yaw = 0, pitch = 0;
  if (mouse_held) {
    yaw = s.cursor_x;
    pitch = s.cursor_y;
  }
  yaw += 0.5 * ((s.key_yaw_right ? 1 : 0) - (s.key_yaw_left ? 1 : 0));
  pitch += 0.5 * ((s.key_pitch_up ? 1 : 0) - (s.key_pitch_down ? 1 : 0));
  d.yaw = std::clamp(yaw, -1.0, 1.0);
  d.pitch = std::clamp(pitch, -1.0, 1.0);
  d.toggle_automatic = s.toggle_automatic;
  d.reverse_direction = s.reverse_direction;
  s.toggle_automatic = false;
  s.reverse_direction = false;
  return d;
}

bool controls_active(const InputState& s) {
  return s.mouse_left || s.mouse_right || s.key_forward || s.key_backward || s.key_yaw_left || s.key_yaw_right ||
         s.key_pitch_up || s.key_pitch_down;
}

}  // namespace skelnav::viewer
