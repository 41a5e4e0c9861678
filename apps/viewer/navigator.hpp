#pragma once
// The navigator's core: all the viewer's state in one explicit struct (no statics) and the
// per-frame work, with no SDL and no GL in it (STYLE 11), so it runs headless in tests.
//
// Sections: NavigatorSettings · Navigator (state) · setup · events · per frame · output.
//
// Per frame (the window glue or a test calls, in this order):
//   handle_event(nav, e) for each event of the frame  -> input state, findings, presets
//   advance_navigator(nav, dt)                         -> the camera model (camera_model.hpp)
//   render_views(nav, ctx)                             -> endoscopic frame, slices, overview
// The endoscopic frame is rendered at the interactive resolution while the camera moves
// and at full quality once it rests (paper §4: real-time navigation, full quality frames).
// The DFS shown is the camera's distance from the source along the flight path, in cm.

#include <optional>
#include <string>
#include <vector>

#include "findings.hpp"
#include "input.hpp"
#include "overview.hpp"
#include "scene.hpp"
#include "skelnav/camera/camera_model.hpp"
#include "skelnav/render/empty_space.hpp"
#include "skelnav/render/render_frame.hpp"
#include "skelnav/render/transfer_function.hpp"
#include "slices.hpp"

namespace skelnav::viewer {

struct NavigatorSettings {
  int view_width = 640;              // endoscopic frame at full quality (pixels)
  int view_height = 640;
  int interactive_downscale = 2;     // while moving: 1/downscale resolution
  int overview_size = 320;           // overview panel (square, pixels)
  double fov_deg = 90;               // endoscope's vertical field of view
  TransferPreset preset = TransferPreset::endoluminal;
  /// A transfer-function file's function (--transfer): in use from the start, until a preset is
  /// chosen, and again when the preset kFileTransfer is chosen.
  std::optional<TransferFunction> file_transfer;
  double ray_length_mm = 0;          // rays end this far from the camera; 0: at the scan's edge
  WindowLevel window_level;          // slices
  bool overlays = true;              // centerline/branches in the endoscopic view
  /// Start at the source S looking along the path, automatic direction away from the source;
  /// false: the camera model's start (the far end E, looking toward the source).
  bool start_at_source = false;
};

struct FrameTimes {
  double frame_ms = 0;      // last whole frame (events + camera + views), measured by the caller
  double render_ms = 0;     // last endoscopic rendering
  bool full_quality = false;
};

struct Navigator {
  const Scene* scene = nullptr;      // not owned; outlives the navigator
  NavigatorSettings settings;
  CameraParams params;
  CameraState camera;
  InputState input;
  Findings findings;
  int measure_a = -1, measure_b = -1;   // finding indices measured against each other
  TransferFunction transfer;
  bool transfer_from_file = false;   // `transfer` is settings.file_transfer, not the preset's
  EmptySpaceMap empty_space;         // what rays may skip, for `transfer` (kept in step with it)
  // views
  FrameBuffers frame;                // the last endoscopic frame (RGBA + depth)
  std::optional<CameraPose> frame_pose;  // pose of `frame`; nullopt: none yet
  SliceImage slices[3];              // axial, coronal, sagittal
  OverviewPanel overview;
  Image overview_image;              // overview + marks + camera
  FrameTimes times;
  int64_t frame_index = 0;
  bool dirty = true;                 // something changed that needs a new full frame
  std::string message;               // the last notice (saved file, pick missed, ...)
};

// --- setup ---------------------------------------------------------------------------
/// The camera at the flight path's far end looking toward the source (initial_camera_state),
/// or at the source looking away from it (settings.start_at_source), the preset's transfer
/// function and the overview rendered. `scene` must outlive it.
Navigator make_navigator(const Scene& scene, const NavigatorSettings& settings, const RunContext& ctx = {});

/// The camera world of the scene (references into it).
inline CameraWorld camera_world(const Scene& scene) { return CameraWorld{scene.region, scene.dfb_mm, scene.path}; }
/// The render scene with the navigator's empty-space map (built once, not per frame).
inline RenderScene render_scene(const Navigator& nav) {
  const Scene& scene = *nav.scene;
  return RenderScene{scene.scan, scene.region, scene.dfb_mm, &scene.skeleton, &nav.empty_space};
}

// --- events --------------------------------------------------------------------------
/// Mouse and keys go to the input state (input.hpp); kMark picks the wall at the view
/// position (first opaque hit of the ray, render_frame.hpp pick_point_mm) and adds a
/// finding with the DFS of the nearest flight-path sample; kPreset switches the transfer
/// function (InputError for an unknown name, or "file" without a --transfer file); kJumpToFinding moves the camera to the
/// flight-path sample nearest the finding, looking at it; kOverviewPick moves the camera to
/// the picked skeleton point (x, y normalised over the overview panel, y up), looking along
/// the path; kWindowLevel sets the slices' window (x) and level (y); kRayLength the rays'
/// length (x, mm; 0: unlimited; negative: an InputError).
void handle_event(Navigator& nav, const ViewerEvent& event);

/// Takes findings read from a file as the navigator's: InputError when a point lies outside the
/// scan (the file belongs to another scan; nothing is taken); each DFS is recomputed on this
/// scene's flight path. Returns a note when the file names another scan, else "".
std::string adopt_findings(Navigator& nav, const Findings& loaded);

/// Moves the camera to a point of the skeleton (path index, point index), looking along the
/// path toward its next point (toward the source on the centerline). Returns false when the
/// point is not a valid index or lies outside the region.
bool move_camera_to_skeleton_point(Navigator& nav, int path, int64_t index);

// --- per frame -----------------------------------------------------------------------
/// Advances the camera by dt seconds with the current controls (CameraInput from
/// take_control_demand).
void advance_navigator(Navigator& nav, double dt_s);

/// True while the camera translates or turns noticeably, or the user holds a control.
bool camera_moving(const Navigator& nav);

/// Renders what changed: the endoscopic frame (interactive while moving, full at rest or when
/// force_full), the three slices and the overview marks.
void render_views(Navigator& nav, bool force_full, const RunContext& ctx = {});

// --- output --------------------------------------------------------------------------
/// "manual" / "automatic".
std::string mode_name(const Navigator& nav);
/// "toward source" / "away from source".
std::string direction_name(const Navigator& nav);
/// Signed speed along the view (mm/s) in manual mode, along the path in automatic mode.
double camera_speed_mm_s(const Navigator& nav);
/// The status line: mode, direction, speed, DFS (cm), frame time.
std::string status_line(const Navigator& nav);
/// Camera state as JSON (format "skelnav-viewer-state"): frame, time_s, position_mm, view, up,
/// mode, direction, dfb_mm, dfs_mm, speed_mm_s, findings count (docs/viewer.md).
std::string navigator_state_json(const Navigator& nav);

}  // namespace skelnav::viewer
