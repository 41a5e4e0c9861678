// skelnav-view: the interactive navigator (paper §3-4). Parses the command line, checks the
// outputs before any work, and hands over to the SDL/GL glue (app_sdl.cpp). Exit statuses:
// 0 ok, 1 internal failure, 2 bad input, 130 cancelled.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "app.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/render/transfer_function_json.hpp"
#include "skelnav/skeleton_source.hpp"    // apps/skelnav: --source-side
#include "skelnav/transfer_options.hpp"  // apps/skelnav: --preset, --transfer

namespace {

std::pair<int, int> parse_size(const std::string& text, const char* what) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X') || w < 320 || h < 240 ||
      w > 8192 || h > 8192)
    throw skelnav::InputError(std::string(what) + " \"" + text + "\" is not WIDTHxHEIGHT with 320x240 <= size <= 8192x8192");
  return {w, h};
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skelnav;
  viewer::ViewerOptions o;
  CLI::App app{"skelnav-view: interactive virtual endoscopy along distance-field skeletons", "skelnav-view"};
  app.set_version_flag("--version", "skelnav-view 0.1.0");
  app.add_option("SCAN", o.scene.input, "DICOM folder or volume file (.nii, .nii.gz, .nrrd, .mha, ...)")->required();
  app.add_option("--skeleton", o.scene.skeleton_path, "Skeleton (*.skel.json) of this scan; computed when absent");
  cli::add_region_options(app, o.scene.region);
  std::string source_side;
  app.add_option("--source-side", source_side,
                 "When computing the skeleton: farthest (default) | lowest-slice | highest-slice (as skelnav skeleton)")
      ->check(CLI::IsMember(cli::kSourceSideNames));
  app.add_option("--levels", o.scene.levels, "Branch levels when computing the skeleton (default: all)")
      ->check(CLI::Range(0, kAllLevels));
  std::string start = "source";
  app.add_option("--start", start,
                 "Where the camera starts: source (default: the source S looking into the lumen, e.g. the rectum or the "
                 "trachea) | end (the far end E, flying toward the source)")
      ->check(CLI::IsMember({"end", "source"}));
  std::string size = "1280x800";
  app.add_option("--size", size, "Window size WIDTHxHEIGHT");
  app.add_option("--render-size", o.max_render_size, "Larger side of the full-quality endoscopic frame (pixels)")
      ->check(CLI::Range(64, 4096));
  cli::TransferOptions transfer;  // with a file, the menu keeps the presets and adds "file"
  cli::add_transfer_options(app, transfer);
  app.add_option("--fov", o.navigator.fov_deg, "Endoscope's vertical field of view (deg)")->check(cli::finite_in(cli::kMinFovDeg, cli::kMaxFovDeg));
  app.add_option("--max-distance", o.navigator.ray_length_mm, cli::kMaxDistanceHelp)->check(cli::non_negative());
  app.add_option("--findings", o.findings_in, "Findings JSON to load at start");
  app.add_option("--script", o.script_path, "Headless: replay input events from this JSON (docs/viewer.md)");
  app.add_option("--frames", o.frames, "Headless: frames to run, then exit")->check(cli::non_negative());
  app.add_option("--fps", o.fps, "Headless: frame rate of the script (frame step 1/fps s)")->check(cli::positive());
  app.add_option("--screenshot", o.screenshot_path, "Headless: write the window as PNG after the last frame");
  app.add_option("--state-out", o.state_path, "Headless: write the camera state JSON after the last frame");
  app.add_option("--findings-out", o.findings_out, "Headless: write the findings JSON after the last frame");
  cli::add_common_options(app, o.common);
  try {
    app.parse(argc, argv);
    const auto [w, h] = parse_size(size, "--size");
    o.window_width = w;
    o.window_height = h;
    o.navigator.preset = parse_transfer_preset(transfer.preset);
    if (!transfer.file.empty()) o.navigator.file_transfer = read_transfer_function_json(transfer.file);
    o.navigator.start_at_source = start == "source";
    o.fps_given = app.count("--fps") > 0;
    o.source_side_given = app.count("--source-side") > 0;
    o.transfer_given = app.count("--preset") > 0 || app.count("--transfer") > 0;
    o.scene.source_side = cli::parse_source_side(source_side);
    if (!o.scene.skeleton_path.empty()) {
      for (const char* option : {"--source-side", "--levels"})
        if (app.count(option) > 0)
          throw InputError(std::string(option) + " shapes a computed skeleton, but --skeleton " + o.scene.skeleton_path +
                           " was given, whose paths are fixed: drop one of them");
    }
    const bool headless = !o.script_path.empty() || o.frames >= 0;
    if (!headless && (!o.screenshot_path.empty() || !o.state_path.empty() || !o.findings_out.empty()))
      throw InputError("--screenshot, --state-out and --findings-out belong to the headless mode; add --frames N "
                       "(and --script EVENTS.json to replay input)");
    cli::require_extension(o.screenshot_path, "--screenshot", ".png", "the screenshot is a PNG image");
    cli::require_extension(o.state_path, "--state-out", ".json", "the camera state is JSON");
    cli::require_extension(o.findings_out, "--findings-out", ".json", "the findings are JSON");
    // (--findings-out may update --findings in place: that is the point of the pair.)
    cli::check_outputs({o.screenshot_path, o.state_path, o.findings_out}, o.common,
                       {o.scene.input, o.scene.region.mask_path, o.scene.skeleton_path, o.script_path, transfer.file});
    return viewer::run_viewer(o);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skelnav-view: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const Cancelled&) {
    std::fprintf(stderr, "skelnav-view: cancelled\n");
    return kExitCancelled;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "skelnav-view: error: out of memory; try a smaller region or crop the scan\n");
    return kExitInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skelnav-view: internal error: %s\n", e.what());
    return kExitInternal;
  }
}
