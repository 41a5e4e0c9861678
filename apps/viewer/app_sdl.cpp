// The window glue of skelnav-view: SDL2 window + OpenGL 3.3 core context + Dear ImGui
// (Debian's 1.86 with its SDL2/OpenGL3 example backends). Everything the viewer knows lives
// in workflow.hpp's Workflow and navigator.hpp's Navigator (no SDL, no GL), the panels in
// panels.cpp (ImGui only); this file owns the window, turns SDL input into ViewerEvents,
// uploads the pictures into GL textures and runs the frame loops.
//
// Sections: GL textures · SDL input · frames · the interactive loop · headless script mode ·
// run_viewer.

#include <SDL.h>
#include <SDL_opengl.h>  // GL 1.1 entry points: textures, glReadPixels, glViewport, glClear
#include <imgui.h>
#include <imgui_impl_opengl3.h>
#include <imgui_impl_sdl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "app.hpp"
#include "panels.hpp"
#include "script.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/png_io.hpp"
#include "workflow.hpp"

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

// --- the application's state (explicit; no statics) ------------------------------------

struct Textures {
  GlTexture view, overview, slices[3];
};

struct App {
  const ViewerOptions* options = nullptr;
  SDL_Window* window = nullptr;
  SDL_GLContext gl = nullptr;
  Textures textures;
  UiState ui;
  bool quit = false;
  bool escape = false;  // Esc this frame: cancels a computation, else quits
};

bool headless(const ViewerOptions& o) { return !o.script_path.empty() || o.frames >= 0; }

void log(const ViewerOptions& o, const std::string& line) {
  if (!o.common.quiet) std::fprintf(stderr, "%s\n", line.c_str());
}

// --- SDL input ------------------------------------------------------------------------------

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
    case SDLK_n: return "n";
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
      if (ev.type == SDL_KEYDOWN && ev.key.keysym.sym == SDLK_ESCAPE) app.escape = true;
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

// --- frames ---------------------------------------------------------------------------------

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

void upload_views(App& app, const Workflow& wf) {
  if (wf.nav) {
    upload(app.textures.view, wf.nav->frame.image);
    upload(app.textures.overview, wf.nav->overview_image);
  }
  for (int i = 0; i < 3; ++i) upload(app.textures.slices[i], wf.slices[i].image);
}

PanelTextures panel_textures(const Textures& t) {
  PanelTextures p;
  auto copy = [](const GlTexture& g) { return PanelTexture{g.id, g.width, g.height}; };
  p.view = copy(t.view);
  p.overview = copy(t.overview);
  for (int i = 0; i < 3; ++i) p.slices[i] = copy(t.slices[i]);
  return p;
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

/// Lays out and draws every panel (and the progress window); returns the panels' events.
std::vector<ViewerEvent> draw_all(App& app, Workflow& wf) {
  int w = 0, h = 0;
  SDL_GetWindowSize(app.window, &w, &h);
  const Layout l = layout_for(w, h, !wf.nav);
  std::vector<ViewerEvent> events = draw_panels(wf, app.ui, panel_textures(app.textures), l);
  draw_progress(wf, app.ui, w, h);
  if (wf.nav) fit_render_size(*wf.nav, l.view_size, app.options->max_render_size);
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

void handle_all(Workflow& wf, const std::vector<ViewerEvent>& events) {
  for (const ViewerEvent& e : events) {
    try {
      handle_workflow_event(wf, e);
    } catch (const InputError& ex) {
      if (wf.nav) wf.nav->message = ex.what();
      else wf.message = ex.what();
    }
  }
}

// --- the interactive loop -------------------------------------------------------------------

int interactive_loop(App& app, Workflow& wf, const RunContext& ctx) {
  std::vector<ViewerEvent> pending;
  auto last = std::chrono::steady_clock::now();
  WorkflowStage shown_stage = wf.stage;
  while (!app.quit) {
    const auto t0 = std::chrono::steady_clock::now();
    app.escape = false;
    poll_sdl(app, pending);
    // Esc (or the cancel button) stops a computation; with none running it quits.
    if (app.ui.cancel_requested || (app.escape && job_progress(wf).running)) {
      cancel_job(wf);
      app.ui.cancel_requested = false;
    } else if (app.escape) {
      app.quit = true;
    }
    if (poll_workflow(wf) && wf.stage == WorkflowStage::kFailed) break;
    if (wf.stage != shown_stage) {
      shown_stage = wf.stage;
      log(*app.options, "skelnav-view: " + to_string(wf.stage) + (wf.scene ? "\n" + wf.scene->description : ""));
    }
    handle_all(wf, pending);
    pending.clear();
    const double dt = std::min(0.1, std::chrono::duration<double>(t0 - last).count());
    last = t0;
    advance_workflow(wf, dt);
    render_workflow(wf, false, ctx);
    upload_views(app, wf);
    begin_imgui_frame();
    pending = draw_all(app, wf);
    end_imgui_frame(app);
    if (app.ui.screenshot_requested) {
      app.ui.screenshot_requested = false;
      const std::string name = free_screenshot_name(app.ui);
      try {
        save_window_png(app, name);
        if (wf.nav) wf.nav->message = "saved " + name;
        else wf.message = "saved " + name;
      } catch (const InputError& e) {
        wf.message = e.what();
      }
    }
    SDL_GL_SwapWindow(app.window);
    if (wf.nav)
      wf.nav->times.frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!wf.nav) SDL_Delay(10);  // slices only: no need to spin
  }
  if (wf.stage == WorkflowStage::kFailed) return wf.failure_status;
  log(*app.options, "skelnav-view: " + std::to_string(wf.nav ? wf.nav->frame_index : 0) + " frames; " +
                        workflow_status_line(wf));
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

/// Waits for the running job, printing its stages on stderr (unless --quiet).
void wait_logging(App& app, Workflow& wf) {
  std::string last;
  while (job_progress(wf).running) {
    const JobProgress p = job_progress(wf);
    if (p.stage != last && !app.options->common.quiet) std::fprintf(stderr, "skelnav-view: %s: %s\n", p.what.c_str(), p.stage.c_str());
    last = p.stage;
    std::vector<ViewerEvent> discard;
    poll_sdl(app, discard);  // keep the window responsive
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  wait_for_job(wf);
}

int script_loop(App& app, Workflow& wf, const InputScript& script, const RunContext& ctx) {
  const ViewerOptions& o = *app.options;
  const double fps = script.fps.value_or(o.fps);
  int frames = o.frames;
  if (frames < 0) frames = script.events.empty() ? 1 : script.events.back().frame + 1;
  wait_logging(app, wf);
  if (wf.stage == WorkflowStage::kFailed) return wf.failure_status;
  if (wf.scene) log(o, wf.scene->description);
  // Lay the panels out once so the endoscopic frame has the panel's size (and aspect), and
  // the slices exist for clicks on them.
  render_workflow(wf, false, ctx);
  {
    std::vector<ViewerEvent> ignored;
    poll_sdl(app, ignored);
    begin_imgui_frame();
    draw_all(app, wf);
    end_imgui_frame(app);
  }
  for (int f = 0; f < frames; ++f) {
    std::vector<ViewerEvent> discard;
    poll_sdl(app, discard);  // keep the window responsive; real input is ignored here
    const std::vector<ViewerEvent> events = events_of_frame(script, f);
    handle_all(wf, events);
    if (job_progress(wf).running) {
      wait_logging(app, wf);  // a scripted region or tour is computed before the next frame
      if (wf.scene && wf.nav && wf.nav->frame_index == 0) {
        log(o, wf.scene->description);
        // The new navigator's frame takes the panel's size, as at the start.
        begin_imgui_frame();
        draw_all(app, wf);
        end_imgui_frame(app);
      }
    }
    advance_workflow(wf, 1.0 / fps);
  }
  const auto t0 = std::chrono::steady_clock::now();
  render_workflow(wf, true, ctx);
  upload_views(app, wf);
  if (wf.nav)
    wf.nav->times.frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  begin_imgui_frame();
  draw_all(app, wf);  // events from the (idle) real mouse are not applied
  end_imgui_frame(app);
  if (!o.screenshot_path.empty()) save_window_png(app, o.screenshot_path);
  SDL_GL_SwapWindow(app.window);
  if (!o.state_path.empty()) write_text_atomically(o.state_path, workflow_state_json(wf));
  if (!o.findings_out.empty() && wf.nav) write_findings_json(wf.nav->findings, o.findings_out);
  log(o, "skelnav-view: " + std::to_string(frames) + " frames; " + workflow_status_line(wf) +
             (workflow_message(wf).empty() ? "" : "; " + workflow_message(wf)));
  return kExitOk;
}

}  // namespace

// --- run_viewer ------------------------------------------------------------------------------

int run_viewer(const ViewerOptions& options) {
  App app;
  app.options = &options;
  // Inputs that can be checked cheaply are checked before the window opens and the scan loads.
  Findings initial_findings;  // adopted by the first navigator
  if (!options.findings_in.empty()) initial_findings = read_findings_json(options.findings_in);
  InputScript script;
  if (!options.script_path.empty()) script = read_input_script(options.script_path);
  if (options.fps_given && script.fps && *script.fps != options.fps)
    throw InputError("--fps " + number_text(options.fps) + " contradicts the script's \"fps\": " +
                     number_text(*script.fps) + "; drop one of them");
  if (options.frames > kMaxScriptFrame)
    throw InputError("--frames " + std::to_string(options.frames) + " is more than " + std::to_string(kMaxScriptFrame) +
                     " (an hour at 30 frames/s)");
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
    Workflow wf;
    WorkflowSettings ws;
    ws.scene = options.scene;
    ws.source_side_given = options.source_side_given;
    ws.navigator = options.navigator;
    ws.transfer_given = options.transfer_given;
    ws.initial_findings = std::move(initial_findings);
    ws.threads = options.common.threads;
    start_workflow(wf, ws);
    RunContext ctx = cli::make_run_context(options.common);
    ctx.progress = nullptr;
    try {
      status = headless(options) ? script_loop(app, wf, script, ctx) : interactive_loop(app, wf, ctx);
    } catch (const InputError& e) {
      status = kExitBadInput;
      error = e.what();
    }
    if (wf.stage == WorkflowStage::kFailed) {
      status = wf.failure_status;
      error = wf.failure;
    }
    cancel_job(wf);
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
