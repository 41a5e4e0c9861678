// The reading workflow (see workflow.hpp).
//   1. The worker: jobs and their results
//   2. Start, poll, wait, cancel
//   3. Events
//   4. Per frame: the tour's camera, the slices
//   5. Output

#include "workflow.hpp"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "skelnav/cli_common.hpp"  // exit statuses
#include "skelnav/core/error.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/render/lumen_contents.hpp"

namespace skelnav::viewer {

std::string to_string(WorkflowStage stage) {
  switch (stage) {
    case WorkflowStage::kOpening: return "opening";
    case WorkflowStage::kNoRegion: return "no region";
    case WorkflowStage::kComputing: return "computing";
    case WorkflowStage::kFlying: return "flying";
    case WorkflowStage::kFailed: return "failed";
  }
  return "?";
}

bool region_options_given(const cli::RegionOptions& o) {
  return !o.mask_path.empty() || !o.threshold.empty() || o.airway || o.auto_lumen || !o.seed_ijk.empty() ||
         !o.seed_mm.empty();
}

BackgroundJob::~BackgroundJob() {
  cancel = true;
  if (worker.joinable()) worker.join();
}

// ---- 1. The worker --------------------------------------------------------------------------

namespace {

RunContext job_context(BackgroundJob& job, int threads) {
  RunContext ctx;
  ctx.threads = threads;
  ctx.progress = [&job](std::string_view stage, double fraction) {
    std::lock_guard<std::mutex> lock(job.mutex);
    job.stage = std::string(stage);
    job.fraction = fraction;
    return !job.cancel.load();
  };
  return ctx;
}

/// Runs `work` on the job's thread, catching what it throws into the job's error and status.
template <class Work>
void launch(BackgroundJob& job, Work work) {
  job.worker = std::thread([&job, work]() mutable {
    int status = kExitOk;
    std::string error;
    try {
      work();
    } catch (const InputError& e) {
      status = kExitBadInput;
      error = e.what();
    } catch (const Cancelled&) {
      status = kExitCancelled;
      error = "cancelled";
    } catch (const std::bad_alloc&) {
      status = kExitInternal;
      error = "out of memory; try a smaller region or crop the scan";
    } catch (const std::exception& e) {
      status = kExitInternal;
      error = std::string("internal error: ") + e.what();
    }
    std::lock_guard<std::mutex> lock(job.mutex);
    job.exit_status = status;
    job.error = error;
    job.done = true;
  });
}

/// The navigator of a new scene: the non-air check first (the soft preset unless the command
/// line chose a transfer function), then make_navigator.
void finish_scene(BackgroundJob& job, const WorkflowSettings& settings, const RunContext& ctx) {
  const Scene& scene = *job.scene;
  NavigatorSettings ns = settings.navigator;
  const LumenContents contents = lumen_contents(scene.scan, scene.region);
  job.warning = lumen_warning(contents);
  if (!contents.air && !settings.transfer_given) {
    ns.preset = TransferPreset::soft;
    ns.file_transfer.reset();
  }
  job.nav = std::make_unique<Navigator>(make_navigator(scene, ns, ctx));
}

}  // namespace

// ---- 2. Start, poll, wait, cancel --------------------------------------------------------------

void start_workflow(Workflow& wf, const WorkflowSettings& settings) {
  wf.settings = settings;
  wf.window_level = settings.navigator.window_level;
  wf.job = std::make_unique<BackgroundJob>();
  BackgroundJob& job = *wf.job;
  const RunContext ctx = job_context(job, settings.threads);
  if (region_options_given(settings.scene.region)) {
    wf.stage = WorkflowStage::kComputing;
    job.what = "the region of the command line";
    launch(job, [&job, ctx, s = wf.settings]() {
      job.scene = std::make_unique<Scene>(load_scene(s.scene, ctx));
      finish_scene(job, s, ctx);
    });
  } else {
    wf.stage = WorkflowStage::kOpening;
    job.what = "reading " + settings.scene.input;
    launch(job, [&job, ctx, s = wf.settings]() {
      ctx.report("reading the scan", 0.0);
      job.scan = read_scan(s.scene.input, {.series_uid = s.scene.region.series_uid}, ctx);
      ctx.report("reading the scan", 1.0);
    });
  }
}

void start_region(Workflow& wf, const RegionChoice& choice) {
  if (wf.job) {  // a region asked for while another computes: the new one wins
    cancel_job(wf);
    wait_for_job(wf);
  }
  if (wf.stage == WorkflowStage::kOpening || wf.stage == WorkflowStage::kFailed) {
    wf.message = "the scan is not open yet";
    return;
  }
  if (wf.scene) {  // the scan leaves the scene, which is dropped with its navigator
    wf.nav.reset();
    wf.scan = std::move(wf.scene->scan);
    wf.scene.reset();
    wf.tour.reset();
  }
  ++wf.seeds;
  wf.stage = WorkflowStage::kComputing;
  wf.job = std::make_unique<BackgroundJob>();
  BackgroundJob& job = *wf.job;
  job.what = describe_choice(choice);
  job.scan = std::move(wf.scan);
  const RunContext ctx = job_context(job, wf.settings.threads);
  launch(job, [&job, ctx, choice, s = wf.settings]() {
    auto scene = std::make_unique<Scene>();
    scene->input = s.scene.input;
    scene->scan = std::move(job.scan);
    try {
      ChosenRegion chosen = choose_region(scene->scan, choice, ctx);
      scene->region = std::move(chosen.region);
      scene->description = chosen.description;
      SceneOptions so = s.scene;
      if (!s.source_side_given) so.source_side = chosen.source_side;
      complete_scene(*scene, so, ctx);
      job.scene = std::move(scene);
      finish_scene(job, s, ctx);
    } catch (...) {
      // The scan goes back to the window, whatever failed.
      if (scene) job.scan = std::move(scene->scan);
      else if (job.scene) job.scan = std::move(job.scene->scan);
      job.nav.reset();
      job.scene.reset();
      throw;
    }
  });
}

bool poll_tour_job(Workflow& wf);

bool poll_workflow(Workflow& wf) {
  if (!wf.job) return false;
  if (wf.tour_result) return poll_tour_job(wf);
  {
    std::lock_guard<std::mutex> lock(wf.job->mutex);
    if (!wf.job->done) return false;
  }
  if (wf.job->worker.joinable()) wf.job->worker.join();
  std::unique_ptr<BackgroundJob> job = std::move(wf.job);
  const bool opening = wf.stage == WorkflowStage::kOpening;
  const bool from_command_line = wf.stage == WorkflowStage::kComputing && wf.seeds == 0;
  if (job->exit_status != kExitOk) {
    if (opening || from_command_line) {
      wf.stage = WorkflowStage::kFailed;
      wf.failure = job->error;
      wf.failure_status = job->exit_status;
      return true;
    }
    wf.scan = std::move(job->scan);
    wf.stage = WorkflowStage::kNoRegion;
    wf.message = job->exit_status == kExitCancelled ? "cancelled: " + job->what
                                                    : "no region from " + job->what + ": " + job->error;
    return true;
  }
  if (opening) {
    wf.scan = std::move(job->scan);
    const Geometry& g = wf.scan.geometry;
    wf.cursor_mm = g.index_to_mm({(g.dims[0] - 1) / 2.0, (g.dims[1] - 1) / 2.0, (g.dims[2] - 1) / 2.0});
    wf.stage = WorkflowStage::kNoRegion;
    wf.message = "click the organ's air on a slice (or choose \"all air inside the body\" or a mask file)";
    return true;
  }
  wf.scene = std::move(job->scene);
  wf.nav = std::move(job->nav);
  wf.nav->scene = wf.scene.get();
  wf.warning = job->warning;
  for (int& o : wf.slice_offset) o = 0;
  wf.nav->settings.window_level = wf.window_level;
  if (!wf.settings.initial_findings.marks.empty() && wf.seeds <= 1) {
    try {
      const std::string note = adopt_findings(*wf.nav, wf.settings.initial_findings);
      if (!note.empty()) wf.nav->message = note;
    } catch (const InputError& e) {
      wf.nav->message = e.what();
    }
  }
  wf.stage = WorkflowStage::kFlying;
  if (wf.nav->message.empty())
    wf.nav->message = wf.warning.empty() ? "region ready: double click to fly, shift+click to mark" : wf.warning;
  return true;
}

void wait_for_job(Workflow& wf) {
  if (!wf.job) return;
  if (wf.job->worker.joinable()) wf.job->worker.join();
  poll_workflow(wf);
}

void cancel_job(Workflow& wf) {
  if (wf.job) wf.job->cancel = true;
}

JobProgress job_progress(const Workflow& wf) {
  JobProgress p;
  if (!wf.job) return p;
  std::lock_guard<std::mutex> lock(wf.job->mutex);
  p.running = !wf.job->done;
  p.what = wf.job->what;
  p.stage = wf.job->stage;
  p.fraction = wf.job->fraction;
  return p;
}

const ScalarVolume* shown_scan(const Workflow& wf) {
  if (wf.scene) return &wf.scene->scan;
  if (wf.scan.geometry.voxel_count() > 0 && !wf.scan.voxels.empty()) return &wf.scan;
  return nullptr;
}

// ---- 3. Events -------------------------------------------------------------------------------------

namespace {

void say(Workflow& wf, const std::string& text) {
  if (wf.nav) wf.nav->message = text;
  else wf.message = text;
}

/// The point the slices go through (before their offsets).
Vec3 slice_point(const Workflow& wf) {
  if (wf.nav) return camera_pose(wf.nav->camera, wf.nav->params).position_mm;
  return wf.cursor_mm;
}

Vec3 plane_point(const Workflow& wf, int plane) {
  const ScalarVolume* scan = shown_scan(wf);
  Vec3 p = slice_point(wf);
  if (!scan || !wf.nav || wf.slice_offset[plane] == 0) return p;
  const SliceAxes a = slice_axes(scan->geometry, static_cast<SlicePlane>(plane));
  Vec3 step;
  step[a.fixed] = wf.slice_offset[plane];
  return p + scan->geometry.index_vector_to_mm(step);
}

void update_slices(Workflow& wf) {
  const ScalarVolume* scan = shown_scan(wf);
  if (!scan) return;
  const Vec3 view = wf.nav ? camera_pose(wf.nav->camera, wf.nav->params).view : Vec3{};
  for (int i = 0; i < 3; ++i)
    wf.slices[i] = make_slice(*scan, static_cast<SlicePlane>(i), plane_point(wf, i), view, wf.window_level);
}

void seed_at(Workflow& wf, const Index3& ijk) {
  const ScalarVolume* scan = shown_scan(wf);
  if (!scan) {
    say(wf, "the scan is not open yet");
    return;
  }
  if (!scan->geometry.contains(ijk)) {
    say(wf, "seed (" + std::to_string(ijk[0]) + "," + std::to_string(ijk[1]) + "," + std::to_string(ijk[2]) +
                ") lies outside the scan");
    return;
  }
  wf.cursor_mm = scan->geometry.index_to_mm(to_vec3(ijk));
  RegionChoice c;
  c.kind = RegionChoiceKind::kSeed;
  c.seed_ijk = ijk;
  start_region(wf, c);
}

void start_tour_stop(Workflow& wf) {
  PatchTour& tour = *wf.tour;
  Navigator& nav = *wf.nav;
  const double arc = nav.scene->path.points_mm.empty() ? 0.0
                         : nav.scene->path.nearest_arc_mm(camera_pose(nav.camera, nav.params).position_mm);
  const int s = next_tour_stop(tour, arc);
  if (s < 0) {
    nav.message = "every missed patch was visited; " + tour_progress_text(tour);
    return;
  }
  tour.current = s;
  tour.frame = 0;
  tour.clock_s = tour.frame_interval_s;  // the first frame at once
  nav.camera.mode = CameraMode::manual;
  nav.input = InputState{};
  char text[200];
  const PatchTourStop& stop = tour.plan.stops[static_cast<size_t>(s)];
  std::snprintf(text, sizeof text, "flying to missed patch %d of %zu (%.0f mm^2, DFS %.0f mm)", s + 1,
                tour.plan.stops.size(), stop.patch.area_mm2, stop.patch.dfs_mm);
  nav.message = text;
}

void start_tour(Workflow& wf) {
  if (!wf.nav) {
    say(wf, "no region yet: the tour needs a flight path");
    return;
  }
  if (wf.tour) {
    if (wf.tour->current >= 0) {
      wf.nav->message = "already flying to a patch; " + tour_progress_text(*wf.tour);
      return;
    }
    start_tour_stop(wf);
    return;
  }
  if (wf.job) {
    wf.nav->message = "still computing " + wf.job->what;
    return;
  }
  if (!wf.warning.empty()) {
    // Coverage counts wall the camera could see; here the transfer function never shows it.
    wf.nav->message = "no tour: the region's inside is not air, so no wall is seen from inside it and a coverage "
                      "figure would mean nothing; use a lumen of air (a seed in the air, or auto lumen)";
    return;
  }
  // Planned on the worker; the navigator flies meanwhile (the job only reads the scene).
  wf.job = std::make_unique<BackgroundJob>();
  BackgroundJob& job = *wf.job;
  job.what = "the tour of the missed patches";
  const RunContext ctx = job_context(job, wf.settings.threads);
  const Scene* scene = wf.scene.get();
  const CameraParams params = wf.nav->params;
  // A square frustum, as `skelnav coverage` measures (CoverageOptions' default), so that the
  // tour's figures compare with the command's; the panel's wider view only sees more.
  const int w = 1, h = 1;
  auto result = std::make_shared<std::optional<PatchTour>>();
  launch(job, [scene, params, w, h, ctx, result]() { *result = make_patch_tour(*scene, params, w, h, ctx); });
  // Adopted by poll_tour_job once done (below).
  wf.tour_result = result;
  wf.nav->message = "planning the tour of the missed patches ...";
}

}  // namespace

void handle_workflow_event(Workflow& wf, const ViewerEvent& e) {
  switch (e.type) {
    case EventType::kSliceClick: {
      const ScalarVolume* scan = shown_scan(wf);
      if (!scan) {
        say(wf, "the scan is not open yet");
        return;
      }
      update_slices(wf);  // the slice as it is now (a scroll or a camera move since the last frame)
      const SliceImage& s = wf.slices[e.plane];
      const double x_px = (e.x + 1) / 2 * s.image.width, y_px = (1 - e.y) / 2 * s.image.height;
      const SliceAxes a = slice_axes(scan->geometry, static_cast<SlicePlane>(e.plane));
      const int64_t index = s.slice_index >= 0 ? s.slice_index : scan->geometry.dims[a.fixed] / 2;
      seed_at(wf, slice_pixel_voxel(scan->geometry, static_cast<SlicePlane>(e.plane), index, x_px, y_px));
      return;
    }
    case EventType::kSliceScroll: {
      const ScalarVolume* scan = shown_scan(wf);
      if (!scan) return;
      const SliceAxes a = slice_axes(scan->geometry, static_cast<SlicePlane>(e.plane));
      if (wf.nav) {
        wf.slice_offset[e.plane] += e.index;
        return;
      }
      const Geometry& g = scan->geometry;
      Vec3 ijk = g.mm_to_index(wf.cursor_mm);
      ijk[a.fixed] = std::clamp(std::round(ijk[a.fixed]) + e.index, 0.0, static_cast<double>(g.dims[a.fixed] - 1));
      wf.cursor_mm = g.index_to_mm(ijk);
      return;
    }
    case EventType::kSeed:
      seed_at(wf, {e.ijk[0], e.ijk[1], e.ijk[2]});
      return;
    case EventType::kAutoLumen:
      start_region(wf, RegionChoice{RegionChoiceKind::kAutoLumen, {0, 0, 0}, ""});
      return;
    case EventType::kRegionMask:
      start_region(wf, RegionChoice{RegionChoiceKind::kMaskFile, {0, 0, 0}, e.text});
      return;
    case EventType::kNextPatch:
      start_tour(wf);
      return;
    case EventType::kKeyDown:
      if (e.key == "n") {
        start_tour(wf);
        return;
      }
      break;
    case EventType::kWindowLevel:
      wf.window_level = {e.x, e.y};
      if (wf.nav) handle_event(*wf.nav, e);
      return;
    default:
      break;
  }
  if (!wf.nav) {
    if (e.type != EventType::kMouseMove && e.type != EventType::kMouseUp && e.type != EventType::kKeyUp)
      wf.message = wf.stage == WorkflowStage::kComputing ? "still computing the region; Esc cancels"
                                                         : "no region yet: click the organ's air on a slice";
    return;
  }
  if (wf.tour && wf.tour->current >= 0 && e.type != EventType::kMouseMove && e.type != EventType::kMouseUp &&
      e.type != EventType::kKeyUp && e.type != EventType::kPreset && e.type != EventType::kRayLength &&
      e.type != EventType::kMark) {
    wf.tour->current = -1;  // the reader takes the camera back: the stop stays unvisited
    wf.nav->message = "tour stop left; \"next missed patch\" goes on";
  }
  handle_event(*wf.nav, e);
}

// ---- 4. Per frame -------------------------------------------------------------------------------

bool poll_tour_job(Workflow& wf) {
  if (!wf.tour_result || !wf.job) return false;
  {
    std::lock_guard<std::mutex> lock(wf.job->mutex);
    if (!wf.job->done) return false;
  }
  if (wf.job->worker.joinable()) wf.job->worker.join();
  std::unique_ptr<BackgroundJob> job = std::move(wf.job);
  auto result = std::move(wf.tour_result);
  if (job->exit_status != kExitOk || !*result) {
    if (wf.nav) wf.nav->message = "no tour: " + job->error;
    return true;
  }
  wf.tour = std::move(**result);
  if (wf.nav) {
    if (wf.tour->plan.stops.empty()) {
      wf.nav->message = "no missed patch to visit; " + tour_progress_text(*wf.tour);
    } else {
      start_tour_stop(wf);
    }
  }
  return true;
}

void advance_workflow(Workflow& wf, double dt_s) {
  if (!wf.nav) return;
  Navigator& nav = *wf.nav;
  if (!wf.tour || wf.tour->current < 0) {
    advance_navigator(nav, dt_s);
    return;
  }
  PatchTour& tour = *wf.tour;
  const PatchTourStop& stop = tour.plan.stops[static_cast<size_t>(tour.current)];
  tour.clock_s += dt_s;
  while (tour.clock_s >= tour.frame_interval_s && tour.frame < stop.frame_count) {
    tour.clock_s -= tour.frame_interval_s;
    const CameraPose& p = tour.plan.frames[static_cast<size_t>(stop.first_frame + tour.frame)];
    try {
      nav.camera = camera_state_at(camera_world(*nav.scene), nav.params, p.position_mm, p.view);
    } catch (const InputError& ex) {
      nav.message = std::string("tour: ") + ex.what();
    }
    nav.dirty = true;
    ++tour.frame;
  }
  ++nav.frame_index;
  if (tour.frame >= stop.frame_count) {
    tour.visited[static_cast<size_t>(tour.current)] = 1;
    tour.current = -1;
    nav.message = tour_progress_text(tour);
  }
}

void render_workflow(Workflow& wf, bool force_full, const RunContext& ctx) {
  if (wf.nav) {
    render_views(*wf.nav, force_full, ctx);
    if (wf.tour) draw_tour_on_overview(wf.nav->overview_image, wf.nav->overview, *wf.tour);
  }
  update_slices(wf);
}

// ---- 5. Output ------------------------------------------------------------------------------------

std::string workflow_status_line(const Workflow& wf) {
  if (wf.nav) return status_line(*wf.nav);
  switch (wf.stage) {
    case WorkflowStage::kOpening: return "opening the scan";
    case WorkflowStage::kNoRegion: return "no region: click the organ's air on a slice";
    case WorkflowStage::kComputing: return "computing the region (Esc cancels)";
    default: return to_string(wf.stage);
  }
}

const std::string& workflow_message(const Workflow& wf) { return wf.nav ? wf.nav->message : wf.message; }

std::string workflow_state_json(const Workflow& wf) {
  nlohmann::json j;
  if (wf.nav) {
    j = nlohmann::json::parse(navigator_state_json(*wf.nav));
    j["region_voxels"] = wf.scene->region.size();
    j["skeleton_paths"] = wf.scene->skeleton.paths.size();
    j["region"] = wf.scene->description;
  } else {
    j["format"] = "skelnav-viewer-state";
    j["version"] = 1;
    j["cursor_mm"] = {wf.cursor_mm.x, wf.cursor_mm.y, wf.cursor_mm.z};
  }
  j["stage"] = to_string(wf.stage);
  j["message"] = workflow_message(wf);
  if (!wf.warning.empty()) j["warning"] = wf.warning;
  const ScalarVolume* scan = shown_scan(wf);
  if (scan) {
    nlohmann::json slices = nlohmann::json::array();
    for (const SliceImage& s : wf.slices) slices.push_back(s.slice_index);
    j["slice_index"] = slices;
  }
  if (wf.tour) {
    const PatchTour& t = *wf.tour;
    j["tour"] = {{"stops", t.plan.stops.size()},
                 {"visited", tour_visited_count(t)},
                 {"flying_stop", t.current},
                 {"percent_seen_flights", t.plan.percent_before},
                 {"percent_seen_now", tour_percent_seen(t)},
                 {"percent_seen_with_tour", t.plan.percent_after},
                 {"patches_unreached", t.plan.patches_unreached}};
  }
  return j.dump(2) + "\n";
}

}  // namespace skelnav::viewer
