// skelnav coverage INPUT [region options] [--skeleton S.skel.json] [--fov DEG]
//   [--direction antegrade|retrograde|both] [--fps N] [--speed MM_S] [--min-patch MM2]
//   [--depth-size N] [--max-distance MM] [--tour-out TOUR.json] [--no-tour] [--allow-non-air]
//   [-o report.json]
// How much of the wall a fly-through shows (render/coverage.hpp): the percentage of the
// region's wall surface seen antegrade, retrograde and both ways, and the missed patches
// (connected unseen surface of at least --min-patch mm^2) with location, area and DFS.
// Then the tour of the missed patches (render/missed_patch_tour.hpp, as the navigator's N key)
// planned on what the flights flown saw: "with_tour" counts the flights' frames and the tour's
// (the same frustum and depth map), and --tour-out writes the tour's frames as a poses file
// (the format of `skelnav navigate`, for `skelnav render --pose TOUR.json --frame N`).
// A region whose inside is not air (lumen_check.hpp) is refused: no wall would be seen.

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "lumen_check.hpp"
#include "skeleton_source.hpp"
#include "region_options.hpp"
#include "skelnav/camera/camera_script.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/render/coverage.hpp"
#include "skelnav/render/flythrough.hpp"
#include "skelnav/render/missed_patch_tour.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "subcommands.hpp"

namespace skelnav::cli {
namespace {

struct CoverageCommandOptions {
  std::string input;
  RegionOptions region;
  SkeletonSourceOptions skeleton;
  double fov_deg = 90;
  std::string direction = "both";
  double fps = 10;
  double speed_mm_s = 0;
  double min_patch_mm2 = 25;
  int depth_size = 256;
  double max_distance_mm = 0;
  std::string output;
  std::string tour_out;
  bool no_tour = false;
  bool allow_non_air = false;
  CommonOptions common;
};

nlohmann::json vec_json(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

nlohmann::json summary_json(const CoverageSummary& s, int64_t frames) {
  nlohmann::json patches = nlohmann::json::array();
  for (const MissedPatch& p : s.missed)
    patches.push_back({{"area_mm2", p.area_mm2}, {"faces", p.faces}, {"centroid_mm", vec_json(p.centroid_mm)},
                       {"on_wall_mm", vec_json(p.on_wall_mm)},
                       {"dfs_mm", p.dfs_mm}});
  return {{"frames", frames},
          {"percent_seen", s.percent_seen},
          {"seen_area_mm2", s.seen_area_mm2},
          {"total_area_mm2", s.total_area_mm2},
          {"missed_patches", patches}};
}

// "missed 1203 mm^2, 2 patches of at least 25 mm^2 (largest 851 mm^2)": the whole missed area,
// so a large --min-patch that lists no patch does not read as nothing missed.
std::string missed_text(const CoverageSummary& s, double min_patch_mm2) {
  const size_t n = s.missed.size();
  char text[200];
  std::snprintf(text, sizeof text, "missed %.0f mm^2, %zu patch%s of at least %s mm^2", s.total_area_mm2 - s.seen_area_mm2,
                n, n == 1 ? "" : "es", number_text(min_patch_mm2).c_str());
  std::string out = text;
  if (n > 0) {
    std::snprintf(text, sizeof text, " (largest %.0f mm^2)", s.missed[0].area_mm2);
    out += text;
  }
  return out;
}

nlohmann::json stops_json(const PatchTourPlan& plan) {
  nlohmann::json stops = nlohmann::json::array();
  for (const PatchTourStop& st : plan.stops)
    stops.push_back({{"leave_arc_mm", st.leave_arc_mm},
                     {"viewpoint_mm", vec_json(st.viewpoint_mm)},
                     {"look_at_mm", vec_json(st.look_at_mm)},
                     {"patch_area_mm2", st.patch.area_mm2},
                     {"patch_dfs_mm", st.patch.dfs_mm},
                     {"seen_area_mm2", st.seen_area_mm2},
                     {"first_frame", st.first_frame},
                     {"frame_count", st.frame_count},
                     {"round", st.round}});
  return stops;
}

void write_text(OutputStage& outputs, const std::string& path, const std::string& text) {
  write_file_atomically(outputs.stage(path), [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) throw InputError("cannot write " + path + " (disk full?)");
  });
}

void run_coverage(const CoverageCommandOptions& o) {
  if (!o.output.empty() && full_extension(o.output) != ".json")
    throw InputError("-o " + o.output + ": the report is JSON; give a name ending in .json");
  if (!o.tour_out.empty()) {
    const std::string extension = full_extension(o.tour_out);
    if (extension != ".json" && extension != ".poses.json")
      throw InputError("--tour-out " + o.tour_out + ": the tour is a poses file (JSON); give a name ending in .json, "
                       "e.g. tour.poses.json");
    if (o.no_tour) throw InputError("--tour-out writes the tour that --no-tour skips: give one of them");
  }
  check_outputs({o.output, o.tour_out}, o.common, {o.input, o.region.mask_path, o.skeleton.path});
  const FlyDirection direction = parse_fly_direction(o.direction);
  CameraParams params;
  params.fov_deg = o.fov_deg;
  if (o.speed_mm_s > 0) params.fly_speed_mm_s = o.speed_mm_s;
  validate_camera_params(params);

  const RunContext ctx = make_run_context(o.common);
  require_one_component(o.region, "skelnav coverage");
  std::optional<Skeleton> given_skeleton = read_given_skeleton(o.skeleton);
  LoadedScan loaded = load_scan_and_region(o.input, o.region, ctx);
  say(o.common, loaded.description);
  const Region& region = loaded.region;
  // (Before the heavy work: a skeleton of another grid, then a region with no visible wall, are refused here.)
  require_skeleton_on_region_grid(o.skeleton, given_skeleton, region);
  const LumenContents contents = refuse_coverage_if_not_air(loaded.scan, region, o.allow_non_air);
  if (!contents.air && contents.sampled > 0)
    std::fprintf(stderr, "skelnav: warning: %s; counted anyway (--allow-non-air)\n", lumen_warning(contents).c_str());
  const std::vector<float> dfb = distance_from_boundary_mm(region, ctx);
  const Skeleton skeleton = read_or_compute_skeleton(o.skeleton, std::move(given_skeleton), region, dfb, o.common, ctx);
  const FlightPath path = centerline_flight_path(skeleton, region, dfb);
  const WallSurface surface = extract_wall_surface(region, dfb);
  CoverageOptions co;
  co.depth_width = co.depth_height = o.depth_size;
  co.max_distance_mm = o.max_distance_mm;

  nlohmann::json report;
  report["format"] = "skelnav-coverage";
  report["version"] = 1;
  report["input"] = o.input;
  report["options"] = {{"fov_deg", o.fov_deg},     {"fps", o.fps},
                       {"fly_speed_mm_s", params.fly_speed_mm_s}, {"min_patch_mm2", o.min_patch_mm2},
                       {"depth_size", o.depth_size}, {"max_distance_mm", o.max_distance_mm},
                       {"direction", std::string(fly_direction_name(direction))}};
  report["wall"] = {{"faces", surface.size()}, {"area_mm2", surface.total_area_mm2}};
  report["flight_path_mm"] = path.length_mm();
  report["lumen"] = {{"median_hu", contents.median_hu}, {"sampled_voxels", contents.sampled},
                     {"air", contents.air}, {"air_limit_hu", contents.air_limit_hu}};

  // The union of the flights flown (both ways with --direction both).
  std::vector<uint8_t> both(static_cast<size_t>(surface.size()), 0);
  int64_t both_frames = 0;
  for (FlyDirection d : {FlyDirection::antegrade, FlyDirection::retrograde}) {
    if (direction != FlyDirection::both && direction != d) continue;
    std::vector<std::string> notes;
    const std::vector<CameraFrame> frames = fly_through_frames(region, dfb, path, d, o.fps, params, &notes);
    std::vector<CameraPose> poses;
    poses.reserve(frames.size());
    for (const CameraFrame& f : frames) poses.push_back(f.pose);
    const std::vector<uint8_t> seen = seen_faces(surface, region, dfb, poses, co, ctx);
    for (size_t i = 0; i < seen.size(); ++i) both[i] |= seen[i];
    both_frames += static_cast<int64_t>(frames.size());
    const CoverageSummary s = summarize_coverage(surface, region, seen, o.min_patch_mm2, path.points_mm, path.dfs_mm);
    report[std::string(fly_direction_name(d))] = summary_json(s, static_cast<int64_t>(frames.size()));
    char line[160];
    std::snprintf(line, sizeof line, "%-10s %6.2f%% of %.0f mm^2 seen in %zu frames; ",
                  std::string(fly_direction_name(d)).c_str(), s.percent_seen, s.total_area_mm2, frames.size());
    say(o.common, line + missed_text(s, o.min_patch_mm2));
    // A flight that stopped short saw only part of the wall: say so beside its percentage.
    for (const std::string& note : notes) {
      say(o.common, "  " + note);
      report[std::string(fly_direction_name(d))]["unfinished"] = note;
    }
  }
  if (direction == FlyDirection::both) {
    const CoverageSummary s = summarize_coverage(surface, region, both, o.min_patch_mm2, path.points_mm, path.dfs_mm);
    report["both"] = summary_json(s, both_frames);
    char line[160];
    std::snprintf(line, sizeof line, "%-10s %6.2f%% seen; ", "both", s.percent_seen);
    say(o.common, line + missed_text(s, o.min_patch_mm2));
  }
  std::string tour_text;
  if (!o.no_tour) {
    PatchTourOptions to;
    to.min_patch_mm2 = o.min_patch_mm2;
    to.fov_deg = o.fov_deg;
    to.coverage = co;  // the flights' frustum and depth map: the figures compare
    to.vertical = params.vertical;
    const PatchTourPlan plan = plan_patch_tour(surface, region, dfb, both, path, to, ctx);
    const CoverageSummary s = summarize_coverage(surface, region, plan.seen, o.min_patch_mm2, path.points_mm, path.dfs_mm);
    nlohmann::json with = summary_json(s, both_frames + static_cast<int64_t>(plan.frames.size()));
    with["flights"] = std::string(fly_direction_name(direction));
    with["tour_frames"] = plan.frames.size();
    with["percent_seen_flights"] = plan.percent_before;
    with["patches_unreached"] = plan.patches_unreached;
    with["rounds"] = plan.rounds_run;
    with["step_mm"] = to.step_mm;
    with["stops"] = stops_json(plan);
    report["with_tour"] = std::move(with);
    char line[200];
    std::snprintf(line, sizeof line, "%-10s %6.2f%% seen (%zu stops, %zu frames; %lld patch%s no viewpoint saw); ",
                  "with tour", s.percent_seen, plan.stops.size(), plan.frames.size(),
                  static_cast<long long>(plan.patches_unreached), plan.patches_unreached == 1 ? "" : "es");
    say(o.common, line + missed_text(s, o.min_patch_mm2));
    if (!o.tour_out.empty()) {
      const CameraWorld world{region, dfb, path};
      const std::vector<CameraFrame> frames = patch_tour_camera_frames(plan, world, params, to.step_mm);
      tour_text = camera_frames_to_json(frames, world, params, params.fly_speed_mm_s / to.step_mm);
      report["with_tour"]["tour_out"] = o.tour_out;
    }
  }
  // Every output staged, then published at once: all or none, no file that appeared meanwhile replaced.
  OutputStage outputs(o.common.force);
  if (!o.output.empty()) write_text(outputs, o.output, report.dump(2) + "\n");
  if (!o.tour_out.empty()) write_text(outputs, o.tour_out, tour_text);
  outputs.publish();
  if (!o.output.empty()) say(o.common, "wrote " + o.output);
  if (!o.tour_out.empty()) say(o.common, "wrote " + o.tour_out);
}

}  // namespace

void add_coverage_command(CLI::App& app) {
  auto o = std::make_shared<CoverageCommandOptions>();
  CLI::App* sub = app.add_subcommand("coverage", "Percentage of the wall seen during a fly-through, and missed patches");
  sub->add_option("input", o->input, "Scan: NIfTI/NRRD/MHA file or DICOM folder")->required();
  add_region_options(*sub, o->region);
  add_skeleton_source_options(*sub, o->skeleton);
  sub->add_option("--fov", o->fov_deg, "Vertical field of view in degrees (default 90)")->check(finite_in(kMinFovDeg, kMaxFovDeg));
  sub->add_option("--direction", o->direction, "antegrade, retrograde, or both (default: both, reporting each)")
      ->check(CLI::IsMember({"antegrade", "retrograde", "both"}));
  sub->add_option("--fps", o->fps, "Frames per second of the fly-through sampled (default 10)")->check(finite_in(0.5, 240.0));
  sub->add_option("--speed", o->speed_mm_s, "Flight speed in mm/s (default 20)")->check(positive());
  sub->add_option("--min-patch", o->min_patch_mm2, "Report missed patches of at least this area (mm^2; default 25)")
      ->check(non_negative());
  sub->add_option("--depth-size", o->depth_size, "Depth-map resolution per frame (default 256; coarser maps count more wall as seen: "
                  "64 gave 4 points more than 256 on the colon phantom)")->check(CLI::Range(16, 2048));
  sub->add_option("--max-distance", o->max_distance_mm, "Count only wall within this distance of the camera (mm; 0: any)")
      ->check(non_negative());
  sub->add_option("--tour-out", o->tour_out, "Write the tour of the missed patches (camera poses in the `navigate` "
                  "format, for render --pose F --frame N) (*.json)");
  sub->add_flag("--no-tour", o->no_tour, "Do not plan the tour of the missed patches (no \"with_tour\" in the report)");
  sub->add_flag("--allow-non-air", o->allow_non_air, "Count the wall even when the region's inside is not air (median "
                "above -500 HU), e.g. an MR scan whose values are not HU");
  sub->add_option("-o,--output", o->output, "Report (*.json)");
  add_common_options(*sub, o->common);
  sub->callback([o]() { run_coverage(*o); });
}

}  // namespace skelnav::cli
