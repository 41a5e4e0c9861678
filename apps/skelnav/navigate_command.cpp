// skelnav navigate INPUT [region options] --skeleton S.skel.json
//   (--script SCRIPT.json | --auto [--direction toward-source|away]) [--path ID]
//   [--look ahead|first-disappear] [--speed MM_S] [--params PARAMS.json]
//   [--fps 30] [--duration S] -o poses.json
// The paper's §3 camera on a scan: region -> DFB -> flight path from the skeleton, then a
// recorded input script (or a pure fly-through) replayed at a frame rate, writing one
// camera pose per frame (docs/camera.md).

#include <cstdio>
#include <fstream>
#include <sstream>

#include "cli_common.hpp"
#include "region_options.hpp"
#include "skelnav/camera/camera_model.hpp"
#include "skelnav/camera/camera_script.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/skeleton/flight_path.hpp"
#include "subcommands.hpp"

namespace skelnav::cli {
namespace {

struct NavigateOptions {
  std::string input;
  RegionOptions region;
  std::string skeleton;
  int path_id = 0;
  std::string script;
  bool automatic = false;
  std::string direction = "toward-source";
  std::string look;
  double speed_mm_s = 0;
  std::string params;
  double fps = 30;
  double duration_s = 0;
  std::string output;
  CommonOptions common;
};

std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read " + what + " " + path + "; check the path");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string fmt(const char* f, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, f, v);
  return buffer;
}

void run_navigate(const NavigateOptions& o) {
  if (o.script.empty() == !o.automatic)
    throw InputError("give exactly one of --script SCRIPT.json (a recorded input timeline) or --auto (a fly-through)");
  const std::string extension = full_extension(o.output);
  if (extension != ".json" && extension != ".poses.json")  // (NAME.poses.json is the docs' own name)
    throw InputError("-o " + o.output + ": the poses are JSON; give a name ending in .json" +
                     (extension == ".skel.json" || extension == ".mrk.json"
                          ? " but not in " + extension + " (that is another file kind), e.g. poses.json"
                          : ""));
  check_outputs({o.output}, o.common, {o.input, o.region.mask_path, o.skeleton, o.script});

  // Parameters first: bad options fail before any heavy work.
  CameraParams params;
  CameraScript script;
  if (!o.script.empty()) {
    script = read_camera_script(o.script);
    apply_script_params(script, params);
  }
  if (!o.params.empty()) {
    try {
      apply_camera_params_json(read_text(o.params, "camera parameters"), params);
    } catch (const InputError& e) {
      throw InputError("--params " + o.params + ": " + e.what());
    }
  }
  if (o.look == "ahead") params.look_mode = LookMode::ahead;
  if (o.look == "first-disappear") params.look_mode = LookMode::first_disappear;
  // The command line wins over --params and the script; saying so when they disagree.
  if (o.speed_mm_s > 0 && params.fly_speed_mm_s != CameraParams{}.fly_speed_mm_s &&
      params.fly_speed_mm_s != o.speed_mm_s)
    std::fprintf(stderr, "skelnav: note: --speed %s mm/s replaces fly_speed_mm_s %s of the parameters given\n",
                 number_text(o.speed_mm_s).c_str(), number_text(params.fly_speed_mm_s).c_str());
  if (o.speed_mm_s > 0) params.fly_speed_mm_s = o.speed_mm_s;
  validate_camera_params(params);
  const PathDirection direction =
      o.direction == "away" ? PathDirection::away_from_source : PathDirection::toward_source;

  const Skeleton skeleton = read_skeleton_json(o.skeleton);
  const RunContext ctx = make_run_context(o.common);
  require_one_component(o.region, "skelnav navigate");
  LoadedScan loaded = load_scan_and_region(o.input, o.region, ctx);
  say(o.common, loaded.description);
  const Region& region = loaded.region;
  if (!same_grid(skeleton.volume, region.scan_geometry()))
    throw InputError("--skeleton " + o.skeleton + " was computed on a different grid than " + o.input +
                     "; pass the scan the skeleton came from");
  const SkeletonPath* path = nullptr;
  for (const SkeletonPath& p : skeleton.paths)
    if (p.id == o.path_id) path = &p;
  if (!path) throw InputError("--path " + std::to_string(o.path_id) + ": the skeleton has no path with that id (it has " +
                              std::to_string(skeleton.paths.size()) + " paths, ids from 0)");
  if (path->ijk.empty()) throw InputError("--path " + std::to_string(o.path_id) + " is empty in " + o.skeleton);
  int64_t outside = 0;
  for (const Index3& ijk : path->ijk) outside += region.region_index_scan_ijk(ijk) < 0;
  if (outside > 0)
    throw InputError(std::to_string(outside) + " of " + std::to_string(path->ijk.size()) + " points of path " +
                     std::to_string(o.path_id) + " lie outside the navigable region; pass the same region options " +
                     "that `skelnav skeleton` was given");

  const std::vector<float> dfb = distance_from_boundary_mm(region, ctx);
  const FlightPath flight = make_flight_path(*path, region, dfb);
  const CameraWorld world{region, dfb, flight};

  // The poses are all held in memory and written as one JSON (about 300 bytes each): refuse a
  // run whose frame count is out of proportion before simulating it. Without --duration an
  // automatic flight lasts about its path's length at the flying speed, plus its ramps.
  constexpr double kMaxFrames = 1e6;
  const double seconds = o.duration_s > 0 ? o.duration_s
                         : o.automatic     ? flight.length_mm() / params.fly_speed_mm_s + 10.0
                                           : script.duration_s.value_or(0.0);
  if (o.fps * seconds > kMaxFrames)
    throw InputError("--fps " + number_text(o.fps) + " over " + number_text(seconds, 4) + " s would make about " +
                     number_text(o.fps * seconds, 3) + " frames, more than the 1,000,000 a poses file may hold; " +
                     "lower --fps or --duration");
  ReplayOptions replay;
  replay.fps = o.fps;
  if (o.duration_s > 0) replay.duration_s = o.duration_s;
  replay.direction = direction;
  const std::vector<CameraFrame> frames = o.automatic ? replay_fly_through(world, params, direction, replay)
                                                      : replay_camera_script(script, world, params, replay);
  const std::string text = camera_frames_to_json(frames, world, params, o.fps);
  OutputStage outputs(o.common.force);  // no file that appeared meanwhile is replaced
  write_file_atomically(outputs.stage(o.output), [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) throw InputError("cannot write " + o.output + " (disk full?)");
  });
  outputs.publish();

  double min_dfb = frames.empty() ? 0 : frames.front().dfb_mm;
  int64_t automatic = 0;
  for (const auto& f : frames) min_dfb = std::min(min_dfb, f.dfb_mm), automatic += f.mode == CameraMode::automatic;
  const ResolvedCameraParams r = resolve_camera_params(world, params);
  say(o.common, "flight path " + std::to_string(o.path_id) + ": " + fmt("%.1f", flight.length_mm()) + " mm, " +
                    std::to_string(flight.points_mm.size()) + " samples");
  say(o.common, std::to_string(frames.size()) + " frames at " + fmt("%g", o.fps) + " fps (" +
                    fmt("%.2f", frames.empty() ? 0.0 : frames.back().t_s) + " s, " + std::to_string(automatic) +
                    " automatic); smallest DFB at the camera " + fmt("%.3f", min_dfb) + " mm (margin " +
                    fmt("%.3f", r.margin_mm) + " mm); largest view change " +
                    fmt("%.2f", max_view_change_deg(frames)) + " deg/frame");
  if (min_dfb < r.margin_mm && o.automatic)
    say(o.common, "  (below the margin where the flight path passes pinches narrower than it)");
  if (o.automatic && !(o.duration_s > 0)) {
    const std::string note = unfinished_flight_note(flight, frames, direction);
    if (!note.empty()) say(o.common, "  " + note);
  }
  say(o.common, "wrote " + o.output);
}

}  // namespace

void add_navigate_command(CLI::App& app) {
  auto o = std::make_shared<NavigateOptions>();
  CLI::App* sub = app.add_subcommand(
      "navigate", "Replay a camera input script (or fly through automatically) and write the camera poses");
  sub->add_option("input", o->input, "Scan: NIfTI/NRRD/MHA file or DICOM folder")->required();
  add_region_options(*sub, o->region);
  sub->add_option("--skeleton", o->skeleton, "Skeleton (*.skel.json from `skelnav skeleton` on the same region)")
      ->required();
  sub->add_option("--path", o->path_id, "Id of the skeleton path to fly along (0: the main centerline)")
      ->check(non_negative());
  sub->add_option("--script", o->script, "Input script (JSON timeline of events; docs/camera.md)");
  sub->add_flag("--auto", o->automatic, "A pure automatic fly-through from one end of the path to the other");
  sub->add_option("--direction", o->direction, "Fly toward the source or away from it")
      ->check(CLI::IsMember({"toward-source", "away"}));
  sub->add_option("--look", o->look, "Automatic view: a point ahead, or where the path first disappears")
      ->check(CLI::IsMember({"ahead", "first-disappear"}));
  sub->add_option("--speed", o->speed_mm_s, "Fly-through speed (mm/s; default 20)")->check(positive());
  sub->add_option("--params", o->params, "Camera parameters (JSON object of CameraParams fields; docs/camera.md)");
  sub->add_option("--fps", o->fps, "Frames per second of the poses")->check(positive());
  sub->add_option("--duration", o->duration_s, "Seconds to simulate (default: the script's, or until the end)")
      ->check(positive());
  sub->add_option("-o,--output", o->output, "Poses file (*.json)")->required();
  add_common_options(*sub, o->common);
  sub->callback([o]() { run_navigate(*o); });
}

}  // namespace skelnav::cli
