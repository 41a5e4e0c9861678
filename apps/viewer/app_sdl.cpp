// The window glue of skelnav-view: SDL2 window + OpenGL 3.3 core context + Dear ImGui
// (Debian's 1.86 with its SDL2/OpenGL3 example backends). Everything the viewer knows lives
// in navigator.hpp's Navigator (no SDL, no GL); this file only turns SDL/ImGui input into
// ViewerEvents, uploads the Navigator's pictures into GL textures and lays out the panels.
//
// Sections: GL textures · loading with progress · panels (view, overview, slices, controls,
// status) · the frame loop · headless script mode · run_viewer.

#include <SDL.h>
#include <SDL_opengl.h>  // GL 1.1 entry points: textures, glReadPixels, glViewport, glClear
#include <imgui.h>
#include <imgui_impl_opengl3.h>
#include <imgui_impl_sdl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "app.hpp"
#include "script.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/png_io.hpp"

#ifndef GL_CLAMP_TO_EDGE
#define GL_CLAMP_TO_EDGE 0x812F
#endif

namespace skelnav::viewer {

namespace {

// --- GL textures ---------------------------------------------------------------------

struct GlTexture {
  GLuint id = 0;
  int width = 0, height = 0;
};

void upload(GlTexture& t, const Image& image) {
  if (image.width <= 0 || image.height <= 0) return;
  if (t.id == 0) glGenTextures(1, &t.id);
  glBindTexture(GL_TEXTURE_2D, t.id);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (t.width != image.width || t.height != image.height) {
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 image.rgba.data());
    t.width = image.width;
    t.height = image.height;
  } else {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
  }
}

void release(GlTexture& t) {
  if (t.id) glDeleteTextures(1, &t.id);
  t = {};
}

ImTextureID texture_id(const GlTexture& t) { return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(t.id)); }

/// The whole window as RGBA (row 0 at the top), from the back buffer before the swap.
Image read_window(int width, int height) {
  Image image(width, height);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
  const size_t row = static_cast<size_t>(width) * 4;
  for (int y = 0; y < height / 2; ++y)
    std::swap_ranges(image.rgba.begin() + y * row, image.rgba.begin() + (y + 1) * row,
                     image.rgba.begin() + (height - 1 - y) * row);
  for (size_t p = 3; p < image.rgba.size(); p += 4) image.rgba[p] = 255;
  return image;
}

// --- loading with progress -------------------------------------------------------------

struct LoadStatus {
  std::mutex mutex;
  std::string stage = "starting";
  double fraction = 0;
  bool done = false;
  std::string error;        // InputError message
  int exit_status = kExitOk;
  std::atomic<bool> cancel{false};
};

// --- the application's state (explicit; no statics) ------------------------------------

struct Textures {
  GlTexture view, overview, slices[3];
};

struct UiState {
  char findings_path[512] = "findings.json";
  char name_edit[128] = "";
  int selected = -1;
  bool overwrite = false;
  bool screenshot_requested = false;
  int screenshot_counter = 0;
  ImVec2 view_min{0, 0}, view_max{0, 0};  // the endoscopic panel's rectangle (window pixels)
};

struct App {
  const ViewerOptions* options = nullptr;
  SDL_Window* window = nullptr;
  SDL_GLContext gl = nullptr;
  Textures textures;
  UiState ui;
  bool quit = false;
};

bool headless(const ViewerOptions& o) { return !o.script_path.empty() || o.frames >= 0; }

void log(const ViewerOptions& o, const std::string& line) {
  if (!o.common.quiet) std::fprintf(stderr, "%s\n", line.c_str());
}

// --- panels ----------------------------------------------------------------------------

// The presets, then the --transfer file's function when there is one.
const char* kPresetNames[] = {"endoluminal", "biopsy", "bone", "soft", "file"};

void view_panel(App& app, Navigator& nav, ImVec2 pos, ImVec2 size, std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::Begin("Endoscopic view", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus |
                   ImGuiWindowFlags_NoScrollWithMouse);
  ImGui::Image(texture_id(app.textures.view), size);
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  app.ui.view_min = a;
  app.ui.view_max = b;
  const bool hovered = ImGui::IsItemHovered();
  const ImGuiIO& io = ImGui::GetIO();
  const double x = std::clamp((io.MousePos.x - a.x) / std::max(1.0f, b.x - a.x) * 2.0 - 1.0, -1.0, 1.0);
  const double y = std::clamp(1.0 - (io.MousePos.y - a.y) / std::max(1.0f, b.y - a.y) * 2.0, -1.0, 1.0);
  ViewerEvent move;
  move.type = EventType::kMouseMove;
  move.x = x;
  move.y = y;
  move.inside = hovered;
  events.push_back(move);
  const MouseButton buttons[3] = {MouseButton::kLeft, MouseButton::kRight, MouseButton::kMiddle};  // ImGui order
  for (int i = 0; i < 3; ++i) {
    ViewerEvent e;
    e.button = buttons[i];
    e.x = x;
    e.y = y;
    if (hovered && ImGui::IsMouseClicked(i)) {
      if (i == 0 && io.KeyShift) {
        e.type = EventType::kMark;  // shift + click marks the wall
      } else {
        e.type = (i == 0 && ImGui::IsMouseDoubleClicked(0)) ? EventType::kDoubleClick : EventType::kMouseDown;
      }
      events.push_back(e);
    }
    if (ImGui::IsMouseReleased(i)) {
      e.type = EventType::kMouseUp;
      events.push_back(e);
    }
  }
  // Crosshair at the centre: the "no steering" point of the cursor.
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 c((a.x + b.x) / 2, (a.y + b.y) / 2);
  draw->AddLine(ImVec2(c.x - 8, c.y), ImVec2(c.x + 8, c.y), IM_COL32(255, 255, 255, 110));
  draw->AddLine(ImVec2(c.x, c.y - 8), ImVec2(c.x, c.y + 8), IM_COL32(255, 255, 255, 110));
  for (const Finding& f : nav.findings.marks) {
    const auto p = project_point(camera_pose(nav.camera, nav.params), static_cast<int>(b.x - a.x),
                                 static_cast<int>(b.y - a.y), f.xyz_mm);
    if (!p || p->x_px < 0 || p->y_px < 0 || p->x_px > b.x - a.x || p->y_px > b.y - a.y) continue;
    const ImVec2 q(a.x + static_cast<float>(p->x_px), a.y + static_cast<float>(p->y_px));
    draw->AddCircle(q, 6, IM_COL32(255, 150, 0, 255), 12, 2);
    draw->AddText(ImVec2(q.x + 8, q.y - 8), IM_COL32(255, 190, 80, 255), f.name.c_str());
  }
  ImGui::End();
  ImGui::PopStyleVar();
}

void image_fit(const GlTexture& t, double width_mm, double height_mm, float max_w, float max_h) {
  if (t.id == 0 || width_mm <= 0 || height_mm <= 0) {
    ImGui::Dummy(ImVec2(max_w, max_h));
    return;
  }
  const float s = std::min(max_w / static_cast<float>(width_mm), max_h / static_cast<float>(height_mm));
  ImGui::Image(texture_id(t), ImVec2(static_cast<float>(width_mm) * s, static_cast<float>(height_mm) * s));
}

void overview_panel(App& app, Navigator&, ImVec2 pos, ImVec2 size, std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  // (A title short enough for the narrowest panel, 300 px.)
  ImGui::Begin("Overview (click a path to go there)", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float side = std::max(16.0f, std::min(avail.x, avail.y));
  ImGui::SetCursorPosX(ImGui::GetCursorPosX() + (avail.x - side) / 2);
  ImGui::Image(texture_id(app.textures.overview), ImVec2(side, side));
  if (ImGui::IsItemClicked(0)) {
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    const ImVec2 m = ImGui::GetIO().MousePos;
    ViewerEvent e;
    e.type = EventType::kOverviewPick;
    e.x = (m.x - a.x) / (b.x - a.x) * 2 - 1;
    e.y = 1 - (m.y - a.y) / (b.y - a.y) * 2;
    events.push_back(e);
  }
  ImGui::End();
}

void slices_panel(App& app, Navigator& nav, ImVec2 pos, ImVec2 size, std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::Begin("Slices through the camera", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  const float w = (ImGui::GetContentRegionAvail().x - 2 * ImGui::GetStyle().ItemSpacing.x) / 3;
  const float h = std::max(16.0f, ImGui::GetContentRegionAvail().y - 2 * ImGui::GetFrameHeightWithSpacing() -
                                      ImGui::GetTextLineHeightWithSpacing());
  const char* names[3] = {"axial", "coronal", "sagittal"};
  for (int i = 0; i < 3; ++i) {
    if (i) ImGui::SameLine();
    ImGui::BeginGroup();
    ImGui::Text("%s %d", names[i], nav.slices[i].slice_index);
    image_fit(app.textures.slices[i], nav.slices[i].width_mm, nav.slices[i].height_mm, w, h);
    ImGui::EndGroup();
  }
  float window = static_cast<float>(nav.settings.window_level.window);
  float level = static_cast<float>(nav.settings.window_level.level);
  // Two fields side by side in any panel width; their text says which is which (W, L).
  ImGui::PushItemWidth((ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x) / 2);
  bool changed = ImGui::DragFloat("##window", &window, 5.0f, 1.0f, 5000.0f, "W %.0f");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("window (width of the grey ramp, in the scan's units): drag");
  ImGui::SameLine();
  changed |= ImGui::DragFloat("##level", &level, 5.0f, -1500.0f, 3000.0f, "L %.0f");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("level (centre of the grey ramp): drag");
  ImGui::PopItemWidth();
  struct Wl { const char* name; float w, l; };
  const Wl presets[] = {{"lung", 1500, -500}, {"soft", 400, 40}, {"bone", 2000, 400}};
  for (const Wl& p : presets) {
    if (ImGui::SmallButton(p.name)) {
      window = p.w;
      level = p.l;
      changed = true;
    }
    ImGui::SameLine();
  }
  ImGui::NewLine();
  if (changed) {
    ViewerEvent e;
    e.type = EventType::kWindowLevel;
    e.x = window;
    e.y = level;
    events.push_back(e);
  }
  ImGui::End();
}

// Keeps the next item on the current line only when `next_width` pixels still fit there, so that
// narrow panels (small windows) wrap items rather than cut them off.
void same_line_if_fits(float next_width) {
  const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  if (ImGui::GetItemRectMax().x + ImGui::GetStyle().ItemSpacing.x + next_width <= right) ImGui::SameLine();
}

float button_width(const char* label) {
  return ImGui::CalcTextSize(label).x + 2 * ImGui::GetStyle().FramePadding.x;
}

void controls_panel(App& app, Navigator& nav, ImVec2 pos, ImVec2 size, std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::Begin("Navigation and findings", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  int preset = nav.transfer_from_file ? 4 : static_cast<int>(nav.settings.preset);
  ImGui::SetNextItemWidth(140);
  if (ImGui::Combo("##transfer function", &preset, kPresetNames, nav.settings.file_transfer ? 5 : 4)) {
    ViewerEvent e;
    e.type = EventType::kPreset;
    e.text = kPresetNames[preset];
    events.push_back(e);
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("transfer function");
  // How far rays reach (0: the whole scan): translucent presets are much faster with a limit.
  // On the preset's line, so that the findings list keeps its room.
  same_line_if_fits(170);
  float ray_length = static_cast<float>(nav.settings.ray_length_mm);
  ImGui::SetNextItemWidth(std::min(170.0f, ImGui::GetContentRegionAvail().x));
  if (ImGui::SliderFloat("##ray length", &ray_length, 0.0f, 300.0f,
                         ray_length > 0 ? "rays reach %.0f mm" : "rays reach all")) {
    ViewerEvent e;
    e.type = EventType::kRayLength;
    e.x = std::max(0.0f, ray_length);
    events.push_back(e);
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("how far rays reach from the camera (0: the whole scan)");
  if (ImGui::Button(nav.camera.mode == CameraMode::automatic ? "manual (space)" : "automatic (space)")) {
    ViewerEvent e;
    e.type = EventType::kKeyDown;
    e.key = "space";
    events.push_back(e);
  }
  same_line_if_fits(button_width("reverse (R)"));
  if (ImGui::Button("reverse (R)")) {
    ViewerEvent e;
    e.type = EventType::kKeyDown;
    e.key = "r";
    events.push_back(e);
  }
  same_line_if_fits(button_width("screenshot"));
  if (ImGui::Button("screenshot")) app.ui.screenshot_requested = true;
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyle().Colors[ImGuiCol_TextDisabled]);
  ImGui::TextWrapped("hold L fwd, R back, M stop; dbl-click auto; shift+click mark");  // wrapped: narrow panels
  ImGui::PopStyleColor();

  ImGui::Separator();
  ImGui::Text("Findings (%zu)", nav.findings.marks.size());
  const float list_h = std::max(40.0f, ImGui::GetContentRegionAvail().y - 4 * ImGui::GetFrameHeightWithSpacing());
  // (Scrolls sideways for long names rather than cutting the coordinates off.)
  ImGui::BeginChild("findings list", ImVec2(0, list_h), true, ImGuiWindowFlags_HorizontalScrollbar);
  for (size_t i = 0; i < nav.findings.marks.size(); ++i) {
    const Finding& f = nav.findings.marks[i];
    char label[256];
    std::snprintf(label, sizeof label, "%s  (%.0f, %.0f, %.0f) mm  DFS %.1f mm##f%zu", f.name.c_str(), f.xyz_mm.x,
                  f.xyz_mm.y, f.xyz_mm.z, f.dfs_mm, i);
    if (ImGui::Selectable(label, app.ui.selected == static_cast<int>(i))) {
      app.ui.selected = static_cast<int>(i);
      std::snprintf(app.ui.name_edit, sizeof app.ui.name_edit, "%s", f.name.c_str());
    }
  }
  ImGui::EndChild();
  const int sel = app.ui.selected;
  const bool valid = sel >= 0 && sel < static_cast<int>(nav.findings.marks.size());
  if (valid) {
    ImGui::SetNextItemWidth(150);
    if (ImGui::InputText("name", app.ui.name_edit, sizeof app.ui.name_edit))
      nav.findings.marks[static_cast<size_t>(sel)].name = app.ui.name_edit;
    ImGui::SameLine();
    if (ImGui::SmallButton("jump")) {
      ViewerEvent e;
      e.type = EventType::kJumpToFinding;
      e.index = sel;
      events.push_back(e);
    }
    ImGui::SameLine();
    if (ImGui::SmallButton("delete")) {
      nav.findings.marks.erase(nav.findings.marks.begin() + sel);
      app.ui.selected = -1;
    }
  } else {
    ImGui::TextDisabled("select a finding to name, jump to or delete it");
  }
  if (nav.findings.marks.size() >= 2) {
    const size_t a = valid ? static_cast<size_t>(sel) : nav.findings.marks.size() - 2;
    const size_t b = a + 1 < nav.findings.marks.size() ? a + 1 : a - 1;
    ImGui::Text("distance %s - %s: %.1f mm", nav.findings.marks[a].name.c_str(), nav.findings.marks[b].name.c_str(),
                finding_distance_mm(nav.findings.marks[a], nav.findings.marks[b]));
  } else {
    ImGui::TextDisabled("mark two points to measure their distance");
  }
  ImGui::SetNextItemWidth(170);
  ImGui::InputText("##path", app.ui.findings_path, sizeof app.ui.findings_path);
  ImGui::SameLine();
  if (ImGui::SmallButton("save")) {
    try {
      if (std::filesystem::exists(app.ui.findings_path) && !app.ui.overwrite)
        throw InputError(std::string(app.ui.findings_path) + " exists; tick 'overwrite' or choose another name");
      write_findings_json(nav.findings, app.ui.findings_path);
      nav.message = std::string("saved ") + app.ui.findings_path;
    } catch (const InputError& e) {
      nav.message = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::SmallButton("load")) {
    try {
      const std::string note = adopt_findings(nav, read_findings_json(app.ui.findings_path));
      nav.message = std::string("loaded ") + app.ui.findings_path + (note.empty() ? "" : "; " + note);
      app.ui.selected = -1;
    } catch (const InputError& e) {
      nav.message = e.what();
    }
  }
  ImGui::SameLine();
  ImGui::Checkbox("overwrite", &app.ui.overwrite);
  ImGui::End();
}

void status_bar(const Navigator& nav, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::Begin("status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  ImGui::TextUnformatted(status_line(nav).c_str());
  if (!nav.message.empty()) {
    // The message after the status, cut with "..." where the bar ends (all of it on hover).
    ImGui::SameLine();
    const float room = ImGui::GetContentRegionAvail().x;
    std::string shown = "  " + nav.message;
    if (ImGui::CalcTextSize(shown.c_str()).x > room) {
      while (shown.size() > 3 && ImGui::CalcTextSize((shown + "...").c_str()).x > room) shown.pop_back();
      shown += "...";
    }
    ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.4f, 1.0f), "%s", shown.c_str());
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", nav.message.c_str());
  }
  ImGui::End();
}

struct Layout {
  ImVec2 view_pos, view_size, overview_pos, overview_size, slices_pos, slices_size, controls_pos, controls_size,
      status_pos, status_size;
};

Layout layout_for(int w, int h) {
  Layout l;
  const float status_h = 28;
  const float right_w = std::clamp(w * 0.32f, 300.0f, 460.0f);
  const float main_h = h - status_h;
  l.view_pos = ImVec2(0, 0);
  l.view_size = ImVec2(w - right_w, main_h);
  const float x = w - right_w;
  const float overview_h = std::min(right_w * 0.95f, main_h * 0.42f);
  const float slices_h = main_h * 0.28f;
  l.overview_pos = ImVec2(x, 0);
  l.overview_size = ImVec2(right_w, overview_h);
  l.slices_pos = ImVec2(x, overview_h);
  l.slices_size = ImVec2(right_w, slices_h);
  l.controls_pos = ImVec2(x, overview_h + slices_h);
  l.controls_size = ImVec2(right_w, main_h - overview_h - slices_h);
  l.status_pos = ImVec2(0, main_h);
  l.status_size = ImVec2(static_cast<float>(w), status_h);
  return l;
}

/// The endoscopic frame's size for a panel: the panel's aspect, the larger side at most max_side.
void fit_render_size(Navigator& nav, ImVec2 panel, int max_side) {
  const double s = std::min(1.0, max_side / std::max<double>(1.0, std::max(panel.x, panel.y)));
  const int w = std::max(16, static_cast<int>(std::lround(panel.x * s)));
  const int h = std::max(16, static_cast<int>(std::lround(panel.y * s)));
  if (w != nav.settings.view_width || h != nav.settings.view_height) {
    nav.settings.view_width = w;
    nav.settings.view_height = h;
    nav.dirty = true;
  }
}

// --- the frame loop --------------------------------------------------------------------

std::string key_name(SDL_Keycode k) {
  switch (k) {
    case SDLK_UP: return "up";
    case SDLK_DOWN: return "down";
    case SDLK_LEFT: return "left";
    case SDLK_RIGHT: return "right";
    case SDLK_PAGEUP: return "pageup";
    case SDLK_PAGEDOWN: return "pagedown";
    case SDLK_SPACE: return "space";
    case SDLK_w: return "w";
    case SDLK_a: return "a";
    case SDLK_s: return "s";
    case SDLK_d: return "d";
    case SDLK_q: return "q";
    case SDLK_e: return "e";
    case SDLK_x: return "x";
    case SDLK_r: return "r";
    default: return "";
  }
}

/// Polls SDL; key events become ViewerEvents (unless ImGui is taking text).
void poll_sdl(App& app, std::vector<ViewerEvent>& events) {
  SDL_Event ev;
  while (SDL_PollEvent(&ev)) {
    ImGui_ImplSDL2_ProcessEvent(&ev);
    if (ev.type == SDL_QUIT) app.quit = true;
    if (ev.type == SDL_WINDOWEVENT && ev.window.event == SDL_WINDOWEVENT_CLOSE) app.quit = true;
    if ((ev.type == SDL_KEYDOWN || ev.type == SDL_KEYUP) && !ImGui::GetIO().WantTextInput) {
      if (ev.type == SDL_KEYDOWN && ev.key.keysym.sym == SDLK_ESCAPE) app.quit = true;
      if (ev.type == SDL_KEYDOWN && ev.key.keysym.sym == SDLK_F12) app.ui.screenshot_requested = true;
      const std::string name = key_name(ev.key.keysym.sym);
      if (name.empty() || (ev.type == SDL_KEYDOWN && ev.key.repeat)) continue;
      ViewerEvent e;
      e.type = ev.type == SDL_KEYDOWN ? EventType::kKeyDown : EventType::kKeyUp;
      e.key = name;
      events.push_back(e);
    }
  }
}

void begin_imgui_frame() {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplSDL2_NewFrame();
  ImGui::NewFrame();
}

void end_imgui_frame(App& app) {
  ImGui::Render();
  int w = 0, h = 0;
  SDL_GL_GetDrawableSize(app.window, &w, &h);
  glViewport(0, 0, w, h);
  glClearColor(0.08f, 0.08f, 0.10f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void upload_views(App& app, const Navigator& nav) {
  upload(app.textures.view, nav.frame.image);
  upload(app.textures.overview, nav.overview_image);
  for (int i = 0; i < 3; ++i) upload(app.textures.slices[i], nav.slices[i].image);
}

/// Lays out every panel; returns the events the panels produced (for the next advance).
std::vector<ViewerEvent> draw_panels(App& app, Navigator& nav) {
  std::vector<ViewerEvent> events;
  int w = 0, h = 0;
  SDL_GetWindowSize(app.window, &w, &h);
  const Layout l = layout_for(w, h);
  view_panel(app, nav, l.view_pos, l.view_size, events);
  overview_panel(app, nav, l.overview_pos, l.overview_size, events);
  slices_panel(app, nav, l.slices_pos, l.slices_size, events);
  controls_panel(app, nav, l.controls_pos, l.controls_size, events);
  status_bar(nav, l.status_pos, l.status_size);
  fit_render_size(nav, l.view_size, app.options->max_render_size);
  return events;
}

std::string free_screenshot_name(UiState& ui) {
  for (;; ++ui.screenshot_counter) {
    char name[64];
    std::snprintf(name, sizeof name, "skelnav-view-%03d.png", ui.screenshot_counter);
    if (!std::filesystem::exists(name)) return name;
  }
}

void save_window_png(App& app, const std::string& path) {
  int w = 0, h = 0;
  SDL_GL_GetDrawableSize(app.window, &w, &h);
  const Image image = read_window(w, h);
  write_png_rgba8(path, image.width, image.height, image.rgba);
}

void handle_all(Navigator& nav, const std::vector<ViewerEvent>& events) {
  for (const ViewerEvent& e : events) {
    try {
      handle_event(nav, e);
    } catch (const InputError& ex) {
      nav.message = ex.what();
    }
  }
}

int interactive_loop(App& app, Navigator& nav, const RunContext& ctx) {
  std::vector<ViewerEvent> pending;
  auto last = std::chrono::steady_clock::now();
  while (!app.quit) {
    const auto t0 = std::chrono::steady_clock::now();
    poll_sdl(app, pending);
    handle_all(nav, pending);
    pending.clear();
    const double dt = std::min(0.1, std::chrono::duration<double>(t0 - last).count());
    last = t0;
    advance_navigator(nav, dt);
    render_views(nav, false, ctx);
    upload_views(app, nav);
    begin_imgui_frame();
    pending = draw_panels(app, nav);
    end_imgui_frame(app);
    if (app.ui.screenshot_requested) {
      app.ui.screenshot_requested = false;
      const std::string name = free_screenshot_name(app.ui);
      try {
        save_window_png(app, name);
        nav.message = "saved " + name;
      } catch (const InputError& e) {
        nav.message = e.what();
      }
    }
    SDL_GL_SwapWindow(app.window);
    nav.times.frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  log(*app.options, "skelnav-view: " + std::to_string(nav.frame_index) + " frames; " + status_line(nav));
  return kExitOk;
}

// --- headless script mode ----------------------------------------------------------------

void write_text_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw InputError("cannot write " + path + "; check the folder and free space");
  });
}

int script_loop(App& app, Navigator& nav, const InputScript& script, const RunContext& ctx) {
  const ViewerOptions& o = *app.options;
  const double fps = script.fps.value_or(o.fps);
  int frames = o.frames;
  if (frames < 0) frames = script.events.empty() ? 1 : script.events.back().frame + 1;
  // Lay the panels out once so the endoscopic frame has the panel's size (and aspect).
  {
    std::vector<ViewerEvent> ignored;
    poll_sdl(app, ignored);
    begin_imgui_frame();
    draw_panels(app, nav);
    end_imgui_frame(app);
  }
  for (int f = 0; f < frames; ++f) {
    std::vector<ViewerEvent> discard;
    poll_sdl(app, discard);  // keep the window responsive; real input is ignored here
    handle_all(nav, events_of_frame(script, f));
    advance_navigator(nav, 1.0 / fps);
  }
  const auto t0 = std::chrono::steady_clock::now();
  render_views(nav, true, ctx);
  upload_views(app, nav);
  nav.times.frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  begin_imgui_frame();
  draw_panels(app, nav);  // events from the (idle) real mouse are not applied
  end_imgui_frame(app);
  if (!o.screenshot_path.empty()) save_window_png(app, o.screenshot_path);
  SDL_GL_SwapWindow(app.window);
  if (!o.state_path.empty()) write_text_atomically(o.state_path, navigator_state_json(nav));
  if (!o.findings_out.empty()) write_findings_json(nav.findings, o.findings_out);
  log(o, "skelnav-view: " + std::to_string(frames) + " frames; " + status_line(nav));
  return kExitOk;
}

// --- loading -------------------------------------------------------------------------------

/// Loads the scene on a worker thread while the window shows the stage and a progress bar.
/// Returns nullptr when loading failed or was cancelled (status.exit_status says which).
std::unique_ptr<Scene> load_with_progress(App& app, LoadStatus& status, const RunContext& base) {
  std::unique_ptr<Scene> scene;
  RunContext ctx = base;
  const bool quiet = app.options->common.quiet;
  ctx.progress = [&status, quiet](std::string_view stage, double fraction) {
    std::lock_guard<std::mutex> lock(status.mutex);
    if (stage != status.stage && !quiet) std::fprintf(stderr, "skelnav-view: %.*s\n", static_cast<int>(stage.size()), stage.data());
    status.stage = std::string(stage);
    status.fraction = fraction;
    return !status.cancel.load();
  };
  std::thread worker([&] {
    try {
      auto s = std::make_unique<Scene>(load_scene(app.options->scene, ctx));
      std::lock_guard<std::mutex> lock(status.mutex);
      scene = std::move(s);
    } catch (const InputError& e) {
      std::lock_guard<std::mutex> lock(status.mutex);
      status.error = e.what();
      status.exit_status = kExitBadInput;
    } catch (const Cancelled&) {
      std::lock_guard<std::mutex> lock(status.mutex);
      status.error = "cancelled";
      status.exit_status = kExitCancelled;
    } catch (const std::bad_alloc&) {
      std::lock_guard<std::mutex> lock(status.mutex);
      status.error = "out of memory; try a smaller region or crop the scan";
      status.exit_status = kExitInternal;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(status.mutex);
      status.error = std::string("internal error: ") + e.what();
      status.exit_status = kExitInternal;
    }
    std::lock_guard<std::mutex> lock(status.mutex);
    status.done = true;
  });
  for (;;) {
    std::vector<ViewerEvent> ignored;
    poll_sdl(app, ignored);
    if (app.quit) status.cancel = true;
    std::string stage;
    double fraction = 0;
    {
      std::lock_guard<std::mutex> lock(status.mutex);
      if (status.done) break;
      stage = status.stage;
      fraction = status.fraction;
    }
    begin_imgui_frame();
    int w = 0, h = 0;
    SDL_GetWindowSize(app.window, &w, &h);
    ImGui::SetNextWindowPos(ImVec2(w * 0.5f, h * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowSize(ImVec2(460, 0));
    ImGui::Begin("Preparing the navigation", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse |
                                                          ImGuiWindowFlags_NoResize);
    ImGui::TextWrapped("%s", app.options->scene.input.c_str());
    ImGui::Text("%s", stage.c_str());
    ImGui::ProgressBar(static_cast<float>(fraction), ImVec2(-1, 0));
    ImGui::TextDisabled("region, distance field, skeleton, flight path; Esc cancels");
    ImGui::End();
    end_imgui_frame(app);
    SDL_GL_SwapWindow(app.window);
    SDL_Delay(30);
  }
  worker.join();
  return scene;
}

}  // namespace

// --- run_viewer ------------------------------------------------------------------------------

int run_viewer(const ViewerOptions& options) {
  App app;
  app.options = &options;
  // Inputs that can be checked cheaply are checked before the window opens and the scan loads.
  Findings initial_findings;
  if (!options.findings_in.empty()) initial_findings = read_findings_json(options.findings_in);
  InputScript script;
  if (!options.script_path.empty()) script = read_input_script(options.script_path);
  if (options.fps_given && script.fps && *script.fps != options.fps)
    throw InputError("--fps " + number_text(options.fps) + " contradicts the script's \"fps\": " +
                     number_text(*script.fps) + "; drop one of them");
  if (options.frames > kMaxScriptFrame)
    throw InputError("--frames " + std::to_string(options.frames) + " is more than " + std::to_string(kMaxScriptFrame) +
                     " (over nine hours at 30 frames/s)");
  if (options.frames >= 0 && !script.events.empty() && script.events.back().frame >= options.frames)
    throw InputError("the script has events up to frame " + std::to_string(script.events.back().frame) + ", past the " +
                     std::to_string(options.frames) + " frames of --frames: raise --frames to at least " +
                     std::to_string(script.events.back().frame + 1) + " or leave it out (the script's length then)");
  for (const ScriptEvent& e : script.events)
    if (e.event.type == EventType::kPreset && e.event.text == "file" && !options.navigator.file_transfer)
      throw InputError("the script switches to the \"file\" transfer function at frame " + std::to_string(e.frame) +
                       ", but no --transfer file was given");

  if (SDL_Init(SDL_INIT_VIDEO) != 0)
    throw InputError(std::string("cannot open a window: ") + SDL_GetError() +
                     " (is DISPLAY set? run under Xvfb for headless use)");
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_FLAGS, 0);
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_PROFILE_MASK, SDL_GL_CONTEXT_PROFILE_CORE);
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_MAJOR_VERSION, 3);
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_MINOR_VERSION, 3);
  SDL_GL_SetAttribute(SDL_GL_DOUBLEBUFFER, 1);
  SDL_GL_SetAttribute(SDL_GL_DEPTH_SIZE, 0);
  const Uint32 flags = SDL_WINDOW_OPENGL | (headless(options) ? 0u : SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI);
  app.window = SDL_CreateWindow("skelnav-view", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, options.window_width,
                                options.window_height, flags);
  if (!app.window) {
    const std::string err = SDL_GetError();
    SDL_Quit();
    throw InputError("cannot create the window: " + err);
  }
  app.gl = SDL_GL_CreateContext(app.window);
  if (!app.gl) {
    const std::string err = SDL_GetError();
    SDL_DestroyWindow(app.window);
    SDL_Quit();
    throw InputError("cannot create an OpenGL 3.3 core context: " + err +
                     " (with Mesa, LIBGL_ALWAYS_SOFTWARE=1 selects llvmpipe)");
  }
  SDL_GL_MakeCurrent(app.window, app.gl);
  SDL_GL_SetSwapInterval(headless(options) ? 0 : 1);
  log(options, std::string("skelnav-view: OpenGL ") + reinterpret_cast<const char*>(glGetString(GL_VERSION)) + " (" +
                   reinterpret_cast<const char*>(glGetString(GL_RENDERER)) + ")");

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the user's files
  ImGui::StyleColorsDark();
  ImGui_ImplSDL2_InitForOpenGL(app.window, app.gl);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  int status = kExitOk;
  std::string error;
  {
    RunContext ctx = cli::make_run_context(options.common);
    LoadStatus load;
    std::unique_ptr<Scene> scene = load_with_progress(app, load, ctx);
    if (!scene) {
      status = load.exit_status;
      error = load.error;
    } else {
      log(options, scene->description);
      try {
        ctx.progress = nullptr;
        Navigator nav = make_navigator(*scene, options.navigator, ctx);
        const std::string note = adopt_findings(nav, initial_findings);
        if (!note.empty()) {
          log(options, "skelnav-view: note: " + note);
          nav.message = note;
        }
        status = headless(options) ? script_loop(app, nav, script, ctx) : interactive_loop(app, nav, ctx);
      } catch (const InputError& e) {
        status = kExitBadInput;
        error = e.what();
      }
    }
  }

  release(app.textures.view);
  release(app.textures.overview);
  for (auto& t : app.textures.slices) release(t);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplSDL2_Shutdown();
  ImGui::DestroyContext();
  SDL_GL_DeleteContext(app.gl);
  SDL_DestroyWindow(app.window);
  SDL_Quit();
  if (status == kExitBadInput) throw InputError(error);
  if (status == kExitCancelled) throw Cancelled();
  if (status != kExitOk) throw std::runtime_error(error);
  return status;
}

}  // namespace skelnav::viewer
