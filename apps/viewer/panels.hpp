#pragma once
// The window's panels, drawn with Dear ImGui from the workflow's state (workflow.hpp); each
// turns what the user does in it into ViewerEvents (applied by the caller next frame). No SDL
// here: app_sdl.cpp owns the window, the GL context and the textures' upload.
//
// Layout (layout_for): with no region the three slices fill the main area (a 2x2 grid, the
// fourth cell choosing the region); while flying the endoscopic view takes the upper left,
// the three slices a row beneath it (about 300 px each in a 1280x800 window), the overview
// and the controls the right column; the status bar runs along the bottom.

#include <imgui.h>

#include <vector>

#include "input.hpp"
#include "workflow.hpp"

namespace skelnav::viewer {

/// GL texture names (uploaded by the glue) and their sizes.
struct PanelTexture {
  unsigned id = 0;
  int width = 0, height = 0;
};

struct PanelTextures {
  PanelTexture view, overview, slices[3];
};

/// What the panels keep between frames (text fields, selection, requests to the glue).
struct UiState {
  char findings_path[512] = "findings.json";
  char mask_path[512] = "";
  char name_edit[128] = "";
  int selected = -1;
  bool overwrite = false;
  bool screenshot_requested = false;
  bool cancel_requested = false;         // the progress panel's cancel button
  int screenshot_counter = 0;
};

struct Layout {
  ImVec2 view_pos, view_size, overview_pos, overview_size, slices_pos, slices_size, controls_pos, controls_size,
      status_pos, status_size;
  bool no_region = false;
};

Layout layout_for(int width, int height, bool no_region);

/// Draws every panel of the stage; returns the events they produced.
std::vector<ViewerEvent> draw_panels(Workflow& wf, UiState& ui, const PanelTextures& textures, const Layout& layout);

/// The computing stage's progress window (stage, bar, cancel).
void draw_progress(const Workflow& wf, UiState& ui, int width, int height);

}  // namespace skelnav::viewer
