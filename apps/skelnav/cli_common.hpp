#pragma once
// What every subcommand shares: --threads, --quiet, --force; progress on stderr;
// the check that outputs may be written before any work starts.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/core/vec3.hpp"

namespace skelnav::cli {

struct CommonOptions {
  int threads = 0;     // 0: all cores
  bool quiet = false;  // no progress, no summary
  bool force = false;  // allow overwriting existing outputs
};

void add_common_options(CLI::App& sub, CommonOptions& options);

/// Check for options that take a number >= 0. (CLI::NonNegativeNumber's message on a negative
/// double spells out the largest double as the allowed range.)
const CLI::Validator& non_negative();

/// Check for options that take a finite number in [lo, hi] (or (lo, hi] when lo_open), with the
/// range in the message as written here. (CLI::Range and CLI::PositiveNumber let NaN through,
/// and their messages spell out the largest double.)
CLI::Validator finite_in(double lo, double hi, bool lo_open = false);

/// A finite number > 0.
const CLI::Validator& positive();

/// --threads: at most this many (a larger count fails to create its threads).
inline constexpr int kMaxThreads = 256;

/// The range of --fov in every command and the viewer (degrees).
inline constexpr double kMinFovDeg = 1, kMaxFovDeg = 120;

/// From now on SIGINT, SIGTERM and SIGHUP cancel the run at its next progress report through
/// the RunContext of make_run_context (Cancelled: exit status 130, temporary outputs removed),
/// or end it 5 s later if it has not reached one by then.
/// For the command-line tool; the viewer keeps SDL's handlers, which turn them into a quit.
void cancel_on_stop_signals();

/// Whether one of those signals has arrived (e.g. a child process such as ffmpeg, which shares
/// the terminal's process group, failed because it got the same signal).
bool stop_requested();

/// Threads from the options; progress on stderr unless --quiet: drawn in place on a terminal,
/// otherwise (a log) a line every 5 s for a stage that runs longer.
RunContext make_run_context(const CommonOptions& options);

/// Throws InputError when an output exists (without --force), its folder does not, two
/// outputs name the same file, or an output is one of the run's `inputs` (the scan, mask,
/// skeleton, pose, script or transfer-function file: --force does not let a run overwrite
/// what it reads). Empty paths are skipped. Call before any work, so bad outputs fail fast.
void check_outputs(const std::vector<std::string>& paths, const CommonOptions& options,
                   const std::vector<std::string>& inputs = {});

/// Throws InputError unless `path` (skipped when empty) ends in `extension` (".png", ".mrk.json";
/// ".json" also takes "x.poses.json"): "OPTION PATH: WHAT; give a name ending in EXTENSION".
/// A writer picks the format from the option, not the name, so a wrong name would hide it.
void require_extension(const std::string& path, const std::string& option, const std::string& extension,
                       const std::string& what);

/// Help of --max-distance for the commands that render frames (render, flythrough).
inline constexpr const char* kMaxDistanceHelp =
    "Rays stop this far from the camera (mm; 0: at the scan's edge). Speeds up translucent presets "
    "(biopsy, soft), whose rays otherwise cross the whole body";

/// Parses "X,Y,Z" (three numbers); throws InputError naming `option` otherwise.
Vec3 parse_triple(const std::string& text, const std::string& option);

/// Peak resident memory of this process so far (MB), from /proc/self/status (0 if unknown).
double peak_memory_mb();

/// Prints a line to stdout unless --quiet.
void say(const CommonOptions& options, const std::string& line);

/// Which of two grids' parts differ beyond same_grid's tolerances, as a clause for a message:
/// "their spacing differs", "their origin and direction differ" ("their grids differ" if none).
std::string grid_difference_text(const Geometry& a, const Geometry& b, double tolerance = 1e-4);

}  // namespace skelnav::cli
