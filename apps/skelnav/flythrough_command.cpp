// skelnav flythrough INPUT [region options] [--skeleton S.skel.json] -o movie.mp4|FRAMES_DIR
//   [--direction antegrade|retrograde|both] [--fps N] [--size WxH] [--fov DEG] [--speed MM_S]
//   [--preset P | --transfer TF.json] [--quality full|every-pixel|interactive] [--max-distance MM] [--no-overlay] [--no-caption]
// An automatic fly-through (the camera model's §3.2 mode along the main centerline), every
// frame volume rendered (§4) with the centerline and the DFS drawn in. MP4 (H.264) by piping
// raw frames to Debian's ffmpeg when it is installed; otherwise (or for a folder) PNG frames
// frame_00000.png, frame_00001.png, ... A region whose inside is not air (lumen_check.hpp) is
// warned about and rendered with the soft preset unless --preset or --transfer was given.

#include <signal.h>
#include <sys/wait.h>  // WIFSIGNALED: what pclose says of ffmpeg
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "cli_common.hpp"
#include "frames_folder.hpp"
#include "lumen_check.hpp"
#include "skeleton_source.hpp"
#include "region_options.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/render/flythrough.hpp"
#include "skelnav/render/empty_space.hpp"
#include "skelnav/render/render_frame.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "subcommands.hpp"
#include "transfer_options.hpp"

namespace skelnav::cli {
namespace {

namespace fs = std::filesystem;

struct FlythroughOptions {
  std::string input;
  RegionOptions region;
  SkeletonSourceOptions skeleton;
  std::string output;
  std::string direction = "antegrade";
  double fps = 25;
  std::string size = "512x512";
  double fov_deg = 90;
  double speed_mm_s = 0;
  TransferOptions transfer;
  std::string quality = "full";
  double max_distance_mm = 0;
  bool no_overlay = false;
  bool no_caption = false;
  CommonOptions common;
};

std::pair<int, int> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra) || w < 2 || h < 2 || w > 8192 || h > 8192)
    throw InputError("--size " + text + ": give WIDTHxHEIGHT in pixels, e.g. 512x512 (2..8192 each)");
  return {w, h};
}

std::string find_ffmpeg() {
  const char* path_env = std::getenv("PATH");
  std::string paths = path_env ? path_env : "/usr/bin:/bin";
  std::istringstream in(paths);
  std::string dir;
  while (std::getline(in, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "ffmpeg";
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

// Ignores SIGPIPE while alive: ffmpeg may exit early (e.g. libx264 refuses an odd size), and a
// write to its pipe must then fail with EPIPE (a clear error, the partial file removed) instead
// of killing the process with the partial movie left behind.
class IgnoreSigpipe {
 public:
  IgnoreSigpipe() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    sigaction(SIGPIPE, &ignore, &previous_);
  }
  ~IgnoreSigpipe() { sigaction(SIGPIPE, &previous_, nullptr); }
  IgnoreSigpipe(const IgnoreSigpipe&) = delete;
  IgnoreSigpipe& operator=(const IgnoreSigpipe&) = delete;

 private:
  struct sigaction previous_ {};
};

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void run_flythrough(const FlythroughOptions& o) {
  const auto [width, height] = parse_size(o.size);
  const FlyDirection direction = parse_fly_direction(o.direction);
  const bool want_mp4 = full_extension(o.output) == ".mp4";
  // Anything else is a folder of PNG frames. A name with another extension (movie.mkv, m.MP4,
  // f.png) would silently become such a folder, so it is refused unless it is a folder already.
  {
    fs::path named = o.output;
    if (named.filename().empty()) named = named.parent_path();
    const std::string ext = named.extension().string();
    if (!want_mp4 && !ext.empty() && !fs::is_directory(named))
      throw InputError("-o " + o.output + ": give NAME.mp4 for a movie (lower case), or a folder name without an "
                       "extension for PNG frames");
  }
  std::string ffmpeg = want_mp4 ? find_ffmpeg() : "";
  if (!ffmpeg.empty() && (width % 2 != 0 || height % 2 != 0))
    throw InputError("--size " + o.size + ": an MP4 (H.264, yuv420p) needs an even width and height; give an even "
                     "--size or write PNG frames to a folder instead");
  fs::path frames_dir;
  if (want_mp4) {
    check_outputs({o.output}, o.common, {o.input, o.region.mask_path, o.skeleton.path, o.transfer.file});
    if (ffmpeg.empty()) {
      frames_dir = fs::path(o.output).replace_extension("").string() + "_frames";
      std::fprintf(stderr, "skelnav: ffmpeg not found on PATH; writing PNG frames to %s instead\n",
                   frames_dir.c_str());
    }
  } else {
    frames_dir = o.output;
    if (frames_dir.filename().empty()) frames_dir = frames_dir.parent_path();  // "frames/" names "frames"
  }
  if (!frames_dir.empty()) {
    const fs::path parent = frames_dir.has_parent_path() ? frames_dir.parent_path() : fs::path(".");
    if (!fs::is_directory(parent)) throw InputError("cannot write frames into " + frames_dir.string() + ": folder " + parent.string() + " does not exist");
    if (fs::exists(frames_dir) && !fs::is_directory(frames_dir))
      throw InputError(frames_dir.string() + " exists and is not a folder; give a folder for the frames or a name ending in .mp4");
    bool holds_frames = false;
    if (fs::is_directory(frames_dir))
      for (const auto& entry : fs::directory_iterator(frames_dir))
        holds_frames = holds_frames || is_frame_file_name(entry.path().filename().string());
    if (holds_frames && !o.common.force)
      throw InputError(frames_dir.string() + " already holds frames; choose another folder or pass --force to overwrite them");
  }
  RenderOptions options;
  options.width = width;
  options.height = height;
  options.transfer = chosen_transfer_function(o.transfer);
  options.quality = o.quality == "interactive" ? RenderQuality::interactive : RenderQuality::full;
  options.adaptive_refinement = o.quality != "every-pixel";
  options.max_distance_mm = o.max_distance_mm;
  options.draw_overlays = !o.no_overlay;
  CameraParams params;
  params.fov_deg = o.fov_deg;
  if (o.speed_mm_s > 0) params.fly_speed_mm_s = o.speed_mm_s;
  validate_camera_params(params);

  const RunContext ctx = make_run_context(o.common);
  require_one_component(o.region, "skelnav flythrough");
  std::optional<Skeleton> given_skeleton = read_given_skeleton(o.skeleton);
  LoadedScan loaded = load_scan_and_region(o.input, o.region, ctx);
  say(o.common, loaded.description);
  // A region whose inside is not air shows no wall: a warning, and the soft preset unless one was chosen.
  const TransferOptions transfer = warn_if_not_air(loaded.scan, loaded.region, o.transfer, o.transfer.chosen);
  if (transfer.preset != o.transfer.preset) options.transfer = chosen_transfer_function(transfer);
  const std::vector<float> dfb = distance_from_boundary_mm(loaded.region, ctx);
  const Skeleton skeleton =
      read_or_compute_skeleton(o.skeleton, std::move(given_skeleton), loaded.region, dfb, o.common, ctx);
  const FlightPath path = centerline_flight_path(skeleton, loaded.region, dfb);
  std::vector<std::string> notes;
  const std::vector<CameraFrame> frames =
      fly_through_frames(loaded.region, dfb, path, direction, o.fps, params, &notes);
  say(o.common, "flight path " + std::to_string(static_cast<int>(path.length_mm())) + " mm, " +
                    std::to_string(frames.size()) + " frames (" + std::string(fly_direction_name(direction)) + ")");
  for (const std::string& note : notes) say(o.common, "  " + note);
  if (!frames.empty()) note_if_camera_in_opaque(loaded.scan, options.transfer, frames.front().pose.position_mm, transfer);
  // What the rays may skip, built once for all frames.
  const EmptySpaceMap empty_space = build_empty_space_map(loaded.scan, loaded.region, dfb, options.transfer, ctx);
  const RenderScene scene{loaded.scan, loaded.region, dfb, &skeleton, &empty_space};

  const auto t0 = std::chrono::steady_clock::now();
  auto render_one = [&](size_t i) {
    RenderOptions fo = options;
    if (!o.no_caption && !o.no_overlay) {
      char caption[64];
      std::snprintf(caption, sizeof caption, "DFS %.1f MM", frames[i].dfs_mm);
      fo.overlays.caption = caption;
    }
    ctx.report("flythrough", static_cast<double>(i) / frames.size());
    return render_frame(scene, frames[i].pose, fo, ctx);
  };
  if (!frames_dir.empty()) {
    write_frames_folder(frames_dir, frames.size(), render_one, o.common.force, ctx.thread_count());
  } else {
    OutputStage outputs(o.common.force);  // no file that appeared meanwhile is replaced
    write_file_atomically(outputs.stage(o.output), [&](const fs::path& tmp) {
      char rate[32];
      std::snprintf(rate, sizeof rate, "%g", o.fps);
      const std::string command = shell_quote(ffmpeg) + " -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgba -s " +
                                  std::to_string(width) + "x" + std::to_string(height) + " -r " + rate +
                                  " -i - -an -c:v libx264 -pix_fmt yuv420p -crf 20 -movflags +faststart " +
                                  shell_quote(tmp.string());
      const IgnoreSigpipe ignore_sigpipe;
      FILE* pipe = popen(command.c_str(), "w");
      if (!pipe) throw InputError("cannot start ffmpeg (" + ffmpeg + ")");
      bool ok = true;
      try {
        for (size_t i = 0; i < frames.size() && ok; ++i) {
          Image img = render_one(i);
          // yuv420p needs even sizes: ffmpeg is given the exact size, odd sizes are rejected there.
          ok = std::fwrite(img.rgba.data(), 1, img.rgba.size(), pipe) == img.rgba.size();
        }
      } catch (...) {
        // (Cancelled, say.) Let ffmpeg finish with the file before it is removed: removed while
        // ffmpeg still writes, it could be written again under its name.
        pclose(pipe);
        throw;
      }
      const int status = pclose(pipe);
      // A Ctrl-C reaches ffmpeg too (one process group): its failure is then the cancellation.
      if ((!ok || status != 0) && stop_requested()) throw Cancelled();
      if (!ok || status != 0) {
        // (pclose's wait status, decoded: the exit code or the signal, not the raw number.)
        const std::string how = status == -1          ? "could not be waited for"
                                : WIFSIGNALED(status) ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                                      : "exited with status " + std::to_string(WEXITSTATUS(status));
        throw InputError("ffmpeg failed to encode " + o.output + " (it " + how +
                         "); check that ffmpeg has libx264 (Debian's ffmpeg package does), or write PNG frames "
                         "to a folder instead");
      }
    });
    outputs.publish();
  }
  ctx.report("flythrough", 1.0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char summary[160];
  std::snprintf(summary, sizeof summary, "rendered %zu frames in %.1f s (%.1f frames/s); wrote %s", frames.size(),
                seconds, seconds > 0 ? frames.size() / seconds : 0.0,
                frames_dir.empty() ? o.output.c_str() : frames_dir.c_str());
  say(o.common, summary);
}

}  // namespace

void add_flythrough_command(CLI::App& app) {
  auto o = std::make_shared<FlythroughOptions>();
  CLI::App* sub = app.add_subcommand("flythrough", "Automatic fly-through movie (MP4 via ffmpeg, or PNG frames)");
  sub->add_option("input", o->input, "Scan: NIfTI/NRRD/MHA file or DICOM folder")->required();
  add_region_options(*sub, o->region);
  add_skeleton_source_options(*sub, o->skeleton);
  sub->add_option("-o,--output", o->output, "movie.mp4, or a folder for PNG frames")->required();
  sub->add_option("--direction", o->direction, "antegrade (away from the source), retrograde, or both (one after the other)")
      ->check(CLI::IsMember({"antegrade", "retrograde", "both"}));
  sub->add_option("--fps", o->fps, "Frames per second (default 25)")->check(finite_in(1.0, 240.0));
  sub->add_option("--size", o->size, "Frame size WIDTHxHEIGHT (default 512x512)");
  sub->add_option("--fov", o->fov_deg, "Vertical field of view in degrees (default 90)")->check(finite_in(kMinFovDeg, kMaxFovDeg));
  sub->add_option("--speed", o->speed_mm_s, "Flight speed in mm/s (default 20)")->check(positive());
  add_transfer_options(*sub, o->transfer);
  sub->add_option("--quality", o->quality, "full (adaptive refinement: rays where the picture has detail), every-pixel (a ray per pixel), "
                  "or interactive (half resolution, upscaled)")
      ->check(CLI::IsMember({"full", "every-pixel", "interactive"}));
  sub->add_option("--max-distance", o->max_distance_mm, kMaxDistanceHelp)->check(non_negative());
  sub->add_flag("--no-overlay", o->no_overlay, "No centerline and no caption");
  sub->add_flag("--no-caption", o->no_caption, "No DFS text");
  add_common_options(*sub, o->common);
  sub->callback([o]() { run_flythrough(*o); });
}

}  // namespace skelnav::cli
