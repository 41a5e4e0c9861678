// skelnav render INPUT [region options] (--pose POSE.json [--frame N] | --at-dfs MM [--skeleton S.skel.json])
//   -o frame.png [--preset endoluminal|biopsy|bone|soft | --transfer TF.json] [--size WxH] [--fov DEG] [--step MM] [--max-distance MM]
//   [--quality full|every-pixel|interactive] [--direction antegrade|retrograde] [--no-overlay] [--no-caption]
//   [--overview overview.png]
// One endoluminal frame (paper §4) from a camera pose, with the centerline drawn in (Fig. 6)
// and the DFS as text; optionally the outside view with the camera marked. A region whose inside
// is not air (lumen_check.hpp) is warned about and rendered with the soft preset unless
// --preset or --transfer was given.
// POSE.json: {"position_mm": [x,y,z], "view": [x,y,z], "up": [x,y,z], "fov_deg": 90}, or a
// poses file of `skelnav navigate` ({"frames": [...]}) with --frame N.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_common.hpp"
#include "lumen_check.hpp"
#include "skeleton_source.hpp"
#include "region_options.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/json_document.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/camera/pose_file.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/render/flythrough.hpp"
#include "skelnav/render/overview.hpp"
#include "skelnav/render/render_frame.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "subcommands.hpp"
#include "transfer_options.hpp"

namespace skelnav::cli {
namespace {

struct RenderCommandOptions {
  std::string input;
  RegionOptions region;
  std::string pose;
  int frame = -1;
  std::optional<double> at_dfs_mm;
  SkeletonSourceOptions skeleton;
  std::string output;
  std::string overview;
  TransferOptions transfer;
  std::string size = "512x512";
  double fov_deg = 0;
  double step_mm = 0;
  double max_distance_mm = 0;
  std::string quality = "full";
  std::string direction = "antegrade";
  bool no_overlay = false;
  bool no_caption = false;
  bool direction_given = false;
  CommonOptions common;
};

std::pair<int, int> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra) || w < 1 || h < 1 || w > 8192 || h > 8192)
    throw InputError("--size " + text + ": give WIDTHxHEIGHT in pixels, e.g. 512x512 (1..8192 each)");
  return {w, h};
}

// A step far below the voxel takes billions of samples for nothing (trilinear values change
// little within a hundredth of a voxel); one above a voxel skips thin walls.
void check_sample_step(const ScalarVolume& scan, double step_mm) {
  if (step_mm <= 0) return;  // automatic: half the smallest spacing
  const Vec3& s = scan.geometry.spacing_mm;
  const double smallest_mm = std::min({s.x, s.y, s.z});
  if (step_mm < 0.01 * smallest_mm)
    throw InputError("--step " + number_text(step_mm) + " mm is under a hundredth of the smallest voxel spacing (" +
                     number_text(smallest_mm) + " mm); give at least " + number_text(0.01 * smallest_mm) +
                     " mm, or leave --step out for half the spacing");
  if (step_mm > smallest_mm)
    std::fprintf(stderr, "skelnav: note: --step %s mm is longer than the smallest voxel spacing (%s mm): thin walls "
                 "may be stepped over\n", number_text(step_mm).c_str(), number_text(smallest_mm).c_str());
}

void run_render(const RenderCommandOptions& o) {
  if (o.pose.empty() == !o.at_dfs_mm.has_value())
    throw InputError("give exactly one of --pose POSE.json or --at-dfs MM (a distance from the skeleton's source)");
  if (full_extension(o.output) != ".png") throw InputError("-o " + o.output + ": frames are PNG; give a name ending in .png");
  if (!o.overview.empty() && full_extension(o.overview) != ".png")
    throw InputError("--overview " + o.overview + ": give a name ending in .png");
  check_outputs({o.output, o.overview}, o.common, {o.input, o.region.mask_path, o.skeleton.path, o.pose, o.transfer.file});
  const auto [width, height] = parse_size(o.size);
  RenderOptions options;
  options.width = width;
  options.height = height;
  options.transfer = chosen_transfer_function(o.transfer);
  options.sample_step_mm = o.step_mm;
  options.max_distance_mm = o.max_distance_mm;
  options.quality = o.quality == "interactive" ? RenderQuality::interactive : RenderQuality::full;
  options.adaptive_refinement = o.quality != "every-pixel";
  options.draw_overlays = !o.no_overlay;
  const FlyDirection direction = parse_fly_direction(o.direction);
  if (direction == FlyDirection::both) throw InputError("--direction for one frame is antegrade or retrograde");
  // Options of the other way to place the camera would be ignored.
  if (!o.pose.empty() && o.direction_given)
    throw InputError("--direction orients the camera of --at-dfs; a --pose has its own view: drop --direction");
  if (o.at_dfs_mm && o.frame >= 0)
    throw InputError("--frame picks a pose of a poses file (--pose); with --at-dfs drop --frame");
  std::optional<CameraPose> pose;
  if (!o.pose.empty()) {
    pose = read_pose_file(o.pose, o.frame);
    // (What the pose itself gets wrong is said before the scan is read; --fov replaces its fov.)
    CameraPose shape = *pose;
    if (o.fov_deg > 0) shape.fov_deg = o.fov_deg;
    validate_pose_shape(shape);
  }

  const RunContext ctx = make_run_context(o.common);
  require_one_component(o.region, "skelnav render");
  std::optional<Skeleton> given_skeleton = read_given_skeleton(o.skeleton);
  if (o.at_dfs_mm) {
    // (Said before the scan is read: a DFS outside a given centerline's range, or below 0.)
    if (given_skeleton && !given_skeleton->paths.empty()) {
      const std::vector<double>& dfs = given_skeleton->centerline().dfs_mm;
      const auto [lo, hi] = std::minmax_element(dfs.begin(), dfs.end());
      if (lo != dfs.end()) check_dfs_in_range(*o.at_dfs_mm, *lo, *hi);
    } else if (!std::isfinite(*o.at_dfs_mm) || *o.at_dfs_mm < -1.0) {
      throw InputError("--at-dfs " + number_text(*o.at_dfs_mm) + " mm: a DFS is a distance from the skeleton's "
                       "source, 0 mm or more; give a value in the centerline's range");
    }
  }
  LoadedScan loaded = load_scan_and_region(o.input, o.region, ctx);
  say(o.common, loaded.description);
  // A region whose inside is not air shows no wall: a warning, and the soft preset unless one was chosen.
  const TransferOptions transfer = warn_if_not_air(loaded.scan, loaded.region, o.transfer, o.transfer.chosen);
  if (transfer.preset != o.transfer.preset) options.transfer = chosen_transfer_function(transfer);
  const std::vector<float> dfb = distance_from_boundary_mm(loaded.region, ctx);
  std::optional<Skeleton> skeleton;
  if (!o.skeleton.path.empty() || o.at_dfs_mm || !o.no_overlay)
    skeleton = read_or_compute_skeleton(o.skeleton, std::move(given_skeleton), loaded.region, dfb, o.common, ctx);
  std::optional<FlightPath> path;
  if (skeleton && !skeleton->paths.empty()) path = centerline_flight_path(*skeleton, loaded.region, dfb);
  if (o.at_dfs_mm) {
    if (!path) throw InputError("--at-dfs needs a skeleton with a centerline");
    pose = pose_at_dfs(*path, *o.at_dfs_mm, direction, o.fov_deg > 0 ? o.fov_deg : 90.0);
  }
  if (o.fov_deg > 0) pose->fov_deg = o.fov_deg;
  validate_pose(loaded.scan, *pose);  // (before the notes below, which assume a pose inside the scan)
  check_sample_step(loaded.scan, o.step_mm);
  // The caption's DFS is the nearest flight-path point's: meaningless for a camera outside the
  // region (in tissue, or in another air space), which is said instead.
  const Vec3 eye_ijk = loaded.region.scan_geometry().mm_to_index(pose->position_mm);
  const Index3 eye_voxel{static_cast<int64_t>(std::lround(eye_ijk.x)), static_cast<int64_t>(std::lround(eye_ijk.y)),
                         static_cast<int64_t>(std::lround(eye_ijk.z))};
  const bool eye_in_region = loaded.region.region_index_scan_ijk(eye_voxel) >= 0;
  if (!eye_in_region)
    std::fprintf(stderr, "skelnav: note: the camera at %s mm lies outside the navigable region; the frame is "
                 "rendered, without a DFS caption\n", vec_text(pose->position_mm).c_str());
  if (!o.no_caption && !o.no_overlay && path && eye_in_region) {
    char caption[64];
    std::snprintf(caption, sizeof caption, "DFS %.1f MM", path->dfs_at(path->nearest_arc_mm(pose->position_mm)));
    options.overlays.caption = caption;
  }
  note_if_camera_in_opaque(loaded.scan, options.transfer, pose->position_mm, transfer);
  const RenderScene scene{loaded.scan, loaded.region, dfb, skeleton ? &*skeleton : nullptr};
  const FrameBuffers fb = render_frame_buffers(scene, *pose, options, ctx);
  if (fb.stats.samples == 0)
    std::fprintf(stderr, "skelnav: note: no ray took a sample, so the frame shows only the background%s; check "
                 "--max-distance, --step and the transfer function\n", options.draw_overlays ? " and overlays" : "");
  OutputStage outputs(o.common.force);  // the frame and the overview: all or none
  write_png(fb.image, outputs.stage(o.output));
  if (!o.overview.empty()) {
    OverviewOptions ov;
    ov.width = width;
    ov.height = height;
    ov.camera = *pose;
    write_png(render_overview(scene, ov, ctx), outputs.stage(o.overview));
  }
  outputs.publish();
  say(o.common, "wrote " + o.output + " (" + std::to_string(width) + "x" + std::to_string(height) + ", " +
                    transfer.name() + ", " +
                    std::to_string(fb.stats.samples) + " samples, " + std::to_string(fb.stats.leaps) + " leaps)");
  if (!o.overview.empty()) say(o.common, "wrote " + o.overview);
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderCommandOptions>();
  CLI::App* sub = app.add_subcommand("render", "Render one endoluminal frame (volume rendering) from a camera pose");
  sub->add_option("input", o->input, "Scan: NIfTI/NRRD/MHA file or DICOM folder")->required();
  add_region_options(*sub, o->region);
  sub->add_option("--pose", o->pose, "Camera pose JSON (position_mm, view, up, fov_deg) or a `navigate` poses file");
  sub->add_option("--frame", o->frame, "Frame of a poses file (default 0)")->check(non_negative());
  sub->add_option("--at-dfs", o->at_dfs_mm, "Place the camera on the centerline at this distance from the source (mm)");
  add_skeleton_source_options(*sub, o->skeleton);
  sub->add_option("-o,--output", o->output, "Frame (*.png)")->required();
  sub->add_option("--overview", o->overview, "Also write the outside view with the camera marked (*.png)");
  add_transfer_options(*sub, o->transfer);
  sub->add_option("--size", o->size, "Frame size WIDTHxHEIGHT (default 512x512)");
  sub->add_option("--fov", o->fov_deg, "Vertical field of view in degrees (default: the pose's, else 90)")
      ->check(finite_in(kMinFovDeg, kMaxFovDeg));
  sub->add_option("--step", o->step_mm, "Ray sample step (mm; default half the smallest spacing)")->check(positive());
  sub->add_option("--max-distance", o->max_distance_mm, kMaxDistanceHelp)->check(non_negative());
  sub->add_option("--quality", o->quality, "full (adaptive refinement: rays where the picture has detail), every-pixel (a ray per pixel), "
                  "or interactive (half resolution, upscaled)")
      ->check(CLI::IsMember({"full", "every-pixel", "interactive"}));
  sub->add_option("--direction", o->direction, "With --at-dfs: look antegrade (away from the source) or retrograde")
      ->check(CLI::IsMember({"antegrade", "retrograde"}));
  sub->add_flag("--no-overlay", o->no_overlay, "No centerline and no caption");
  sub->add_flag("--no-caption", o->no_caption, "No DFS text");
  add_common_options(*sub, o->common);
  sub->callback([o, sub]() {
    o->direction_given = sub->count("--direction") > 0;
    run_render(*o);
  });
}

}  // namespace skelnav::cli
