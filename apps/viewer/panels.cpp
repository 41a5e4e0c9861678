// The window's panels (see panels.hpp).
//   1. Helpers (texture ids, fitting, wrapping)
//   2. The endoscopic view
//   3. Slices (click seeds, wheel scrolls, orientation labels) and the region choice
//   4. Overview
//   5. Controls and findings
//   6. Status bar, progress, layout, draw_panels

#include "panels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "skelnav/core/error.hpp"

namespace skelnav::viewer {

namespace {

// ---- 1. Helpers ----------------------------------------------------------------------------------

ImTextureID texture_id(const PanelTexture& t) { return reinterpret_cast<ImTextureID>(static_cast<intptr_t>(t.id)); }

// Keeps the next item on the current line only when `next_width` pixels still fit there, so that
// narrow panels (small windows) wrap items rather than cut them off.
void same_line_if_fits(float next_width) {
  const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  if (ImGui::GetItemRectMax().x + ImGui::GetStyle().ItemSpacing.x + next_width <= right) ImGui::SameLine();
}

float button_width(const char* label) {
  return ImGui::CalcTextSize(label).x + 2 * ImGui::GetStyle().FramePadding.x;
}

// The presets, then the --transfer file's function when there is one.
const char* kPresetNames[] = {"endoluminal", "biopsy", "bone", "soft", "file"};

// ---- 2. The endoscopic view -------------------------------------------------------------------------

void view_panel(const PanelTextures& textures, Navigator& nav, ImVec2 pos, ImVec2 size, std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::Begin("Endoscopic view", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus |
                   ImGuiWindowFlags_NoScrollWithMouse);
  ImGui::Image(texture_id(textures.view), size);
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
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

// ---- 3. Slices and the region choice ------------------------------------------------------------

/// One slice in a rectangle of max_w x max_h: the picture with its physical aspect, the patient
/// directions at its edges, the wheel scrolling it, a click (a double click while flying)
/// seeding the region there.
void slice_view(Workflow& wf, const PanelTexture& t, int plane, float max_w, float max_h,
                std::vector<ViewerEvent>& events) {
  const SliceImage& s = wf.slices[plane];
  ImGui::Text("%s %d", to_string(static_cast<SlicePlane>(plane)).c_str(), s.slice_index);
  max_h = std::max(16.0f, max_h - ImGui::GetTextLineHeightWithSpacing());
  if (t.id == 0 || s.width_mm <= 0 || s.height_mm <= 0) {
    ImGui::Dummy(ImVec2(max_w, max_h));
    return;
  }
  const float k = std::min(max_w / static_cast<float>(s.width_mm), max_h / static_cast<float>(s.height_mm));
  const ImVec2 size(static_cast<float>(s.width_mm) * k, static_cast<float>(s.height_mm) * k);
  ImGui::SetCursorPosX(ImGui::GetCursorPosX() + (max_w - size.x) / 2);
  ImGui::Image(texture_id(t), size);
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  const ImGuiIO& io = ImGui::GetIO();
  if (ImGui::IsItemHovered()) {
    if (io.MouseWheel != 0) {
      ViewerEvent e;
      e.type = EventType::kSliceScroll;
      e.plane = plane;
      e.index = io.MouseWheel > 0 ? 1 : -1;
      events.push_back(e);
    }
    const bool seeding = wf.nav ? ImGui::IsMouseDoubleClicked(0) : ImGui::IsMouseClicked(0);
    if (seeding) {
      ViewerEvent e;
      e.type = EventType::kSliceClick;
      e.plane = plane;
      e.x = std::clamp((io.MousePos.x - a.x) / std::max(1.0f, b.x - a.x) * 2.0 - 1.0, -1.0, 1.0);
      e.y = std::clamp(1.0 - (io.MousePos.y - a.y) / std::max(1.0f, b.y - a.y) * 2.0, -1.0, 1.0);
      events.push_back(e);
    }
    ImGui::SetTooltip(wf.nav ? "wheel: scroll; double click: a new region seeded here"
                             : "wheel: scroll; click the organ's air: the region");
  }
  // Patient directions at the edges (radiological display, slices.hpp).
  const EdgeLabels l = slice_edge_labels(static_cast<SlicePlane>(plane));
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImU32 colour = IM_COL32(120, 230, 255, 255);
  const float th = ImGui::GetTextLineHeight();
  auto label = [&](ImVec2 at, const char* text) {  // on a dark box, readable over bright tissue
    const ImVec2 size = ImGui::CalcTextSize(text);
    draw->AddRectFilled(ImVec2(at.x - 2, at.y - 1), ImVec2(at.x + size.x + 2, at.y + size.y + 1), IM_COL32(0, 0, 0, 170));
    draw->AddText(at, colour, text);
  };
  // At the edges' middles, moved off the cross-hair's lines when they cross there.
  const float cx = s.cursor_x >= 0 ? a.x + (s.cursor_x + 0.5f) * k * static_cast<float>(s.width_mm) / s.image.width : -1e9f;
  const float cy = s.cursor_y >= 0 ? a.y + (s.cursor_y + 0.5f) * k * static_cast<float>(s.height_mm) / s.image.height : -1e9f;
  float mid_y = (a.y + b.y - th) / 2, mid_x = (a.x + b.x) / 2;
  if (std::abs(mid_y + th / 2 - cy) < th) mid_y = cy + th * 0.8f;
  if (std::abs(mid_x - cx) < 2 * th) mid_x = cx + 2 * th;
  label(ImVec2(a.x + 4, mid_y), l.left);
  label(ImVec2(b.x - 4 - ImGui::CalcTextSize(l.right).x, mid_y), l.right);
  label(ImVec2(mid_x - ImGui::CalcTextSize(l.top).x / 2, a.y + 3), l.top);
  label(ImVec2(mid_x - ImGui::CalcTextSize(l.bottom).x / 2, b.y - th - 3), l.bottom);
}

void window_level_controls(Workflow& wf, std::vector<ViewerEvent>& events) {
  float window = static_cast<float>(wf.window_level.window);
  float level = static_cast<float>(wf.window_level.level);
  ImGui::PushItemWidth(std::min(160.0f, (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x) / 2));
  bool changed = ImGui::DragFloat("##window", &window, 5.0f, 1.0f, 5000.0f, "W %.0f");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("window (width of the grey ramp, in the scan's units): drag");
  ImGui::SameLine();
  changed |= ImGui::DragFloat("##level", &level, 5.0f, -1500.0f, 3000.0f, "L %.0f");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("level (centre of the grey ramp): drag");
  ImGui::PopItemWidth();
  struct Wl { const char* name; float w, l; };
  const Wl presets[] = {{"lung", 1500, -500}, {"soft", 400, 40}, {"bone", 2000, 400}};
  for (const Wl& p : presets) {
    ImGui::SameLine();
    if (ImGui::SmallButton(p.name)) {
      window = p.w;
      level = p.l;
      changed = true;
    }
  }
  if (changed) {
    ViewerEvent e;
    e.type = EventType::kWindowLevel;
    e.x = window;
    e.y = level;
    events.push_back(e);
  }
}

void slices_row(Workflow& wf, const PanelTextures& textures, ImVec2 pos, ImVec2 size, std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::Begin("Slices (wheel scrolls, double click seeds a new region)", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoScrollbar);
  const float w = (ImGui::GetContentRegionAvail().x - 2 * ImGui::GetStyle().ItemSpacing.x) / 3;
  const float h = std::max(16.0f, ImGui::GetContentRegionAvail().y - ImGui::GetFrameHeightWithSpacing());
  for (int i = 0; i < 3; ++i) {
    if (i) ImGui::SameLine();
    ImGui::BeginGroup();
    slice_view(wf, textures.slices[i], i, w, h, events);
    ImGui::EndGroup();
  }
  window_level_controls(wf, events);
  ImGui::End();
}

/// No region yet: the slices in a 2x2 grid, the fourth cell choosing the region.
void no_region_panel(Workflow& wf, UiState& ui, const PanelTextures& textures, ImVec2 pos, ImVec2 size,
                     std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::Begin("Choose the region: click the organ's air on a slice", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoScrollbar);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float w = (avail.x - ImGui::GetStyle().ItemSpacing.x) / 2;
  const float h = (avail.y - ImGui::GetStyle().ItemSpacing.y) / 2;
  for (int cell = 0; cell < 4; ++cell) {
    if (cell % 2) ImGui::SameLine();
    ImGui::BeginChild(cell == 3 ? "choice" : to_string(static_cast<SlicePlane>(cell)).c_str(), ImVec2(w, h), false,
                      ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoScrollbar);
    if (cell < 3) {
      slice_view(wf, textures.slices[cell], cell, w, h, events);
    } else {
      ImGui::TextWrapped("%s", wf.settings.scene.input.c_str());
      ImGui::Spacing();
      ImGui::TextWrapped(
          "Click on a slice in the organ's air: in an airway the airway's own window is found (the trachea of a chest "
          "CT); elsewhere the air connected to the click (a colon). The wheel scrolls a slice.");
      ImGui::Spacing();
      if (ImGui::Button("all air inside the body")) {
        ViewerEvent e;
        e.type = EventType::kAutoLumen;
        events.push_back(e);
      }
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("auto lumen: air (<= -800 HU) not touching the scan's border, the largest part");
      ImGui::SetNextItemWidth(std::max(60.0f, ImGui::GetContentRegionAvail().x - button_width("region from a mask file") -
                                                  ImGui::GetStyle().ItemSpacing.x));
      ImGui::InputText("##mask", ui.mask_path, sizeof ui.mask_path);
      ImGui::SameLine();
      if (ImGui::Button("region from a mask file")) {
        ViewerEvent e;
        e.type = EventType::kRegionMask;
        e.text = ui.mask_path;
        events.push_back(e);
      }
      ImGui::Spacing();
      window_level_controls(wf, events);
    }
    ImGui::EndChild();
  }
  ImGui::End();
}

// ---- 4. Overview ------------------------------------------------------------------------------------

void overview_panel(const PanelTextures& textures, ImVec2 pos, ImVec2 size, std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  // (A title short enough for the narrowest panel, 300 px.)
  ImGui::Begin("Overview (click a path to go there)", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float side = std::max(16.0f, std::min(avail.x, avail.y));
  ImGui::SetCursorPosX(ImGui::GetCursorPosX() + (avail.x - side) / 2);
  ImGui::Image(texture_id(textures.overview), ImVec2(side, side));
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

// ---- 5. Controls and findings ----------------------------------------------------------------------

void controls_panel(Workflow& wf, UiState& ui, Navigator& nav, ImVec2 pos, ImVec2 size, std::vector<ViewerEvent>& events) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::Begin("Navigation and findings", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  if (!wf.warning.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.35f, 1.0f));
    ImGui::TextWrapped("Warning: %s", wf.warning.c_str());
    ImGui::PopStyleColor();
  }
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
  if (ImGui::Button("screenshot")) ui.screenshot_requested = true;
  const bool planning = wf.tour_result != nullptr;
  const char* tour_label = planning ? "planning the tour ..." : "next missed patch (N)";
  same_line_if_fits(button_width(tour_label));
  if (ImGui::Button(tour_label) && !planning) {
    ViewerEvent e;
    e.type = EventType::kNextPatch;
    events.push_back(e);
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("fly to the nearest patch of wall that the flights both ways did not show, look at it, come back");
  if (planning) {
    const JobProgress p = job_progress(wf);
    ImGui::ProgressBar(static_cast<float>(p.fraction), ImVec2(-1, 0), p.stage.c_str());
  } else if (wf.tour) {
    ImGui::TextWrapped("%s", tour_progress_text(*wf.tour).c_str());
  }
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
    if (ImGui::Selectable(label, ui.selected == static_cast<int>(i))) {
      ui.selected = static_cast<int>(i);
      std::snprintf(ui.name_edit, sizeof ui.name_edit, "%s", f.name.c_str());
    }
  }
  ImGui::EndChild();
  const int sel = ui.selected;
  const bool valid = sel >= 0 && sel < static_cast<int>(nav.findings.marks.size());
  if (valid) {
    ImGui::SetNextItemWidth(150);
    if (ImGui::InputText("name", ui.name_edit, sizeof ui.name_edit))
      nav.findings.marks[static_cast<size_t>(sel)].name = ui.name_edit;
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
      ui.selected = -1;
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
  ImGui::InputText("##path", ui.findings_path, sizeof ui.findings_path);
  ImGui::SameLine();
  if (ImGui::SmallButton("save")) {
    try {
      if (std::filesystem::exists(ui.findings_path) && !ui.overwrite)
        throw InputError(std::string(ui.findings_path) + " exists; tick 'overwrite' or choose another name");
      write_findings_json(nav.findings, ui.findings_path);
      nav.message = std::string("saved ") + ui.findings_path;
    } catch (const InputError& e) {
      nav.message = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::SmallButton("load")) {
    try {
      const std::string note = adopt_findings(nav, read_findings_json(ui.findings_path));
      nav.message = std::string("loaded ") + ui.findings_path + (note.empty() ? "" : "; " + note);
      ui.selected = -1;
    } catch (const InputError& e) {
      nav.message = e.what();
    }
  }
  ImGui::SameLine();
  ImGui::Checkbox("overwrite", &ui.overwrite);
  ImGui::End();
}

// ---- 6. Status bar, progress, layout ------------------------------------------------------------------

void status_bar(const Workflow& wf, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::Begin("status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  ImGui::TextUnformatted(workflow_status_line(wf).c_str());
  const std::string& message = workflow_message(wf);
  if (!message.empty()) {
    // The message after the status, cut with "..." where the bar ends (all of it on hover).
    ImGui::SameLine();
    const float room = ImGui::GetContentRegionAvail().x;
    std::string shown = "  " + message;
    if (ImGui::CalcTextSize(shown.c_str()).x > room) {
      while (shown.size() > 3 && ImGui::CalcTextSize((shown + "...").c_str()).x > room) shown.pop_back();
      shown += "...";
    }
    ImGui::TextColored(ImVec4(1.0f, 0.8f, 0.4f, 1.0f), "%s", shown.c_str());
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", message.c_str());
  }
  ImGui::End();
}

}  // namespace

Layout layout_for(int w, int h, bool no_region) {
  Layout l;
  l.no_region = no_region;
  const float status_h = 28;
  const float main_h = h - status_h;
  l.status_pos = ImVec2(0, main_h);
  l.status_size = ImVec2(static_cast<float>(w), status_h);
  if (no_region) {
    l.view_pos = ImVec2(0, 0);
    l.view_size = ImVec2(static_cast<float>(w), main_h);
    return l;
  }
  const float right_w = std::clamp(w * 0.30f, 300.0f, 520.0f);
  const float left_w = w - right_w;
  // The slices' row: a third of the height, at most what three panes of the row's width need.
  const float slices_h = std::clamp(main_h * 0.36f, 160.0f, left_w / 3 + 60);
  l.view_pos = ImVec2(0, 0);
  l.view_size = ImVec2(left_w, main_h - slices_h);
  l.slices_pos = ImVec2(0, main_h - slices_h);
  l.slices_size = ImVec2(left_w, slices_h);
  const float overview_h = std::min(right_w * 0.95f, main_h * 0.45f);
  l.overview_pos = ImVec2(left_w, 0);
  l.overview_size = ImVec2(right_w, overview_h);
  l.controls_pos = ImVec2(left_w, overview_h);
  l.controls_size = ImVec2(right_w, main_h - overview_h);
  return l;
}

std::vector<ViewerEvent> draw_panels(Workflow& wf, UiState& ui, const PanelTextures& textures, const Layout& l) {
  std::vector<ViewerEvent> events;
  if (l.no_region || !wf.nav) {
    no_region_panel(wf, ui, textures, l.view_pos, l.view_size, events);
  } else {
    view_panel(textures, *wf.nav, l.view_pos, l.view_size, events);
    slices_row(wf, textures, l.slices_pos, l.slices_size, events);
    overview_panel(textures, l.overview_pos, l.overview_size, events);
    controls_panel(wf, ui, *wf.nav, l.controls_pos, l.controls_size, events);
  }
  status_bar(wf, l.status_pos, l.status_size);
  return events;
}

void draw_progress(const Workflow& wf, UiState& ui, int width, int height) {
  const JobProgress p = job_progress(wf);
  if (!p.running || wf.tour_result) return;  // (the tour's planning shows in the controls)
  ImGui::SetNextWindowPos(ImVec2(width * 0.5f, height * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(480, 0));
  ImGui::Begin("Preparing the navigation", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoResize);
  ImGui::TextWrapped("%s", p.what.c_str());
  ImGui::Text("%s", p.stage.c_str());
  ImGui::ProgressBar(static_cast<float>(p.fraction), ImVec2(-1, 0));
  ImGui::TextDisabled("region, distance field, skeleton, flight path; Esc cancels");
  if (ImGui::Button("cancel")) ui.cancel_requested = true;
  ImGui::End();
}

}  // namespace skelnav::viewer
