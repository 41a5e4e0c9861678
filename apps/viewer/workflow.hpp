#pragma once
// The reading workflow as explicit state (DESIGN "second wave"): a scan opened with no region
// (slices only) -> a region chosen (a click on a slice seeds it, "all air inside the body", a
// mask file) -> computing (region, DFB, skeleton, flight path, navigator, on a worker thread
// with progress; cancel goes back to the slices) -> flying (the Navigator). The command-line
// region options skip the choice: the scene is computed from them at once (load_scene).
// No SDL, no GL: the window glue (app_sdl.cpp) and the headless tests drive the same calls.
//
// Sections: settings · state · start and the worker · events · per frame · output.
//
// Per frame (in this order): poll_workflow (adopt a finished job), handle_workflow_event for
// each event, advance_workflow(dt), render_workflow. Headless scripts call wait_for_job after
// each frame's events, so a scripted seed is computed before the next frame (reproducible).
//
// Slices: through the camera while flying (each plane scrolled by its own offset, in slices of
// its fixed index axis), through `cursor_mm` before (a seed click moves it to the seed).

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "findings.hpp"
#include "navigator.hpp"
#include "region_choice.hpp"
#include "scene.hpp"
#include "slices.hpp"
#include "tour.hpp"

namespace skelnav::viewer {

// --- settings --------------------------------------------------------------------------

struct WorkflowSettings {
  SceneOptions scene;               // input, --skeleton, the command line's region options, levels
  bool source_side_given = false;   // --source-side: wins over the chosen region's own side
  NavigatorSettings navigator;
  bool transfer_given = false;      // --preset/--transfer: kept even when the region is not air
  Findings initial_findings;        // --findings: adopted by the first navigator
  int threads = 0;                  // RunContext::threads of the worker
};

/// True when the command line chose a region (--mask, --threshold, --airway, --auto-lumen or
/// a seed): the scene is then computed at start, as before the workflow existed.
bool region_options_given(const cli::RegionOptions& options);

// --- state -----------------------------------------------------------------------------

enum class WorkflowStage {
  kOpening,    // reading the scan (no region options) on the worker
  kNoRegion,   // the scan's slices; waiting for a seed, auto lumen or a mask
  kComputing,  // region + DFB + skeleton + flight path + navigator on the worker
  kFlying,     // the navigator
  kFailed,     // the start failed (unreadable scan, bad region options): exit with `failure`
};
std::string to_string(WorkflowStage stage);

/// One computation on a worker thread; its fields are shared under `mutex` until `done`.
struct BackgroundJob {
  std::thread worker;
  std::mutex mutex;
  std::string what;                 // what it computes ("seed (240,236,260)", "reading SCAN")
  std::string stage = "starting";   // the RunContext stage last reported
  double fraction = 0;
  bool done = false;
  std::atomic<bool> cancel{false};
  // Results, read by the main thread once done:
  std::string error;                // InputError / internal message, or "cancelled"
  int exit_status = 0;              // kExitOk, kExitBadInput, kExitCancelled, kExitInternal
  ScalarVolume scan;                // the scan read, or given back when the computation failed
  std::unique_ptr<Scene> scene;
  std::unique_ptr<Navigator> nav;
  std::string warning;              // lumen_warning of the new region ("" for air)
  ~BackgroundJob();                 // cancels and joins
};

struct JobProgress {
  bool running = false;
  std::string what, stage;
  double fraction = 0;
};

struct Workflow {
  WorkflowSettings settings;
  WorkflowStage stage = WorkflowStage::kOpening;
  ScalarVolume scan;                // the scan while no scene holds it (kNoRegion)
  std::unique_ptr<Scene> scene;     // kFlying (the navigator points into it)
  std::unique_ptr<Navigator> nav;
  std::unique_ptr<BackgroundJob> job;
  Vec3 cursor_mm;                   // the slices' point with no camera
  int slice_offset[3] = {0, 0, 0};  // scroll steps of each plane from the camera's slice (kFlying)
  WindowLevel window_level;
  SliceImage slices[3];             // axial, coronal, sagittal (render_workflow)
  std::string message;              // the last notice before a navigator exists (then nav->message)
  std::string warning;              // a lasting warning about the region (lumen_warning)
  std::string failure;              // kFailed: the message to exit with
  int failure_status = 0;           // kFailed: the exit status
  std::optional<PatchTour> tour;    // the missed patches' tour, once planned (tour.hpp)
  std::shared_ptr<std::optional<PatchTour>> tour_result;  // the planning job's result (job running)
  int64_t seeds = 0;                // regions started (a counter for tests)
};

// --- start and the worker --------------------------------------------------------------

/// Starts the workflow: the scene from the command line's region options (kComputing), or the
/// scan alone (kOpening). Returns at once; the job runs on a worker thread.
void start_workflow(Workflow& wf, const WorkflowSettings& settings);

/// Starts computing the region of `choice` and its scene (kComputing); the scan leaves the
/// current scene, which is dropped. A job already running is cancelled first.
void start_region(Workflow& wf, const RegionChoice& choice);

/// Adopts a finished job (kFlying, kNoRegion with the error as message, or kFailed); true
/// when it changed the stage.
bool poll_workflow(Workflow& wf);
/// Waits for the running job, if any, then polls.
void wait_for_job(Workflow& wf);
/// Asks the running job to stop (Esc); it ends at its next progress report.
void cancel_job(Workflow& wf);
JobProgress job_progress(const Workflow& wf);

/// The scan shown: the scene's, or the one read before a region exists (nullptr: none yet).
const ScalarVolume* shown_scan(const Workflow& wf);

// --- events ----------------------------------------------------------------------------

/// kSliceClick (seeds the voxel under the click), kSliceScroll, kSeed, kAutoLumen, kRegionMask,
/// kNextPatch, kWindowLevel here; the rest goes to the navigator (handle_event) once there is
/// one, else it is refused with a message ("no region yet ..."). Events during kComputing,
/// other than a new region, wait for nothing: they are dropped with a message.
void handle_workflow_event(Workflow& wf, const ViewerEvent& event);

// --- per frame ---------------------------------------------------------------------------

/// The navigator's camera (advance_navigator), or the tour's, by dt seconds.
void advance_workflow(Workflow& wf, double dt_s);
/// The navigator's views (render_views) and the three slices.
void render_workflow(Workflow& wf, bool force_full, const RunContext& ctx = {});

// --- output ------------------------------------------------------------------------------

/// The navigator's status line, or the stage's ("no region: click the organ's air on a slice").
std::string workflow_status_line(const Workflow& wf);
/// The last message (the navigator's once there is one).
const std::string& workflow_message(const Workflow& wf);
/// navigator_state_json with "stage", "region_voxels", "skeleton_paths" (and "tour" when one was
/// planned); before a navigator exists: format, version, stage, the cursor and the message.
std::string workflow_state_json(const Workflow& wf);

}  // namespace skelnav::viewer
