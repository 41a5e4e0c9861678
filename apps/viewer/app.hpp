#pragma once
// skelnav-view's options and its entry point into the SDL/GL/ImGui glue (app_sdl.cpp).
// main.cpp parses the command line into ViewerOptions; run_viewer opens the window,
// loads the scene with a progress bar, and runs the frame loop (or the headless script).

#include <string>

#include "navigator.hpp"
#include "scene.hpp"
#include "skelnav/cli_common.hpp"  // apps/skelnav: --threads/--quiet/--force

namespace skelnav::viewer {

struct ViewerOptions {
  SceneOptions scene;               // no region options: the window opens the scan and waits for a seed click
  bool source_side_given = false;   // --source-side: wins over the side of a region chosen in the window
  NavigatorSettings navigator;
  bool transfer_given = false;      // --preset or --transfer: kept for a region whose inside is not air
  cli::CommonOptions common;
  int window_width = 1280;
  int window_height = 800;
  int max_render_size = 640;        // the endoscopic frame's larger side at full quality (pixels)
  // Headless/test mode:
  std::string script_path;          // events to replay (script.hpp); frames advance by 1/fps
  int frames = -1;                  // with a script: frames to run, then exit; -1: script's last + 1
  double fps = 30;                  // frame step of the script (s = 1/fps); the script's "fps" wins
  bool fps_given = false;           // --fps given: a script with another "fps" is refused
  std::string screenshot_path;      // PNG of the whole window after the last frame
  std::string state_path;           // camera state JSON after the last frame (navigator_state_json)
  std::string findings_in;          // findings JSON loaded at start
  std::string findings_out;         // findings JSON written at exit (script mode)
};

/// Runs the viewer; returns the process exit status (0 ok, 2 bad input, 1 internal, 130
/// cancelled). Throws InputError for bad input found before the window opens.
int run_viewer(const ViewerOptions& options);

}  // namespace skelnav::viewer
