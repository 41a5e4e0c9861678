#include "cli_common.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/atomic_file.hpp"

namespace skelnav::cli {

namespace {

// A check for a finite number that `accept` takes. Messages: "'x' is not a number", "'nan' is not
// a finite number; give <wanted>", "<text><rejected>".
CLI::Validator number_check(std::function<bool(double)> accept, const std::string& wanted,
                            const std::string& rejected, const std::string& description, const std::string& name) {
  return CLI::Validator(
      [accept = std::move(accept), wanted, rejected](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return "'" + text + "' is not a number";
        if (!std::isfinite(value)) return "'" + text + "' is not a finite number; give " + wanted;
        if (!accept(value)) return text + rejected;
        return {};
      },
      description, name);
}

}  // namespace

const CLI::Validator& non_negative() {
  static const CLI::Validator check = number_check([](double v) { return v >= 0; }, "0 or more",
                                                   " is negative; give 0 or more", "NUMBER >= 0", "non-negative");
  return check;
}

CLI::Validator finite_in(double lo, double hi, bool lo_open) {
  const std::string range = (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
  return number_check([lo, hi, lo_open](double v) { return v >= lo && v <= hi && !(lo_open && v == lo); },
                      "one in " + range, " is outside " + range, "NUMBER in " + range, "finite range");
}

const CLI::Validator& positive() {
  static const CLI::Validator check = number_check([](double v) { return v > 0; }, "a number > 0",
                                                   " is not > 0; give a number > 0", "NUMBER > 0", "positive");
  return check;
}

void add_common_options(CLI::App& sub, CommonOptions& options) {
  sub.add_option("--threads", options.threads, "Worker threads (0: all cores); results do not depend on it")
      ->check(CLI::Range(0, kMaxThreads));
  sub.add_flag("-q,--quiet", options.quiet, "No progress and no summary");
  sub.add_flag("-f,--force", options.force, "Overwrite existing output files");
}

namespace {

// The signal that asked the run to stop (0: none). Set by the handler, read by the progress
// callback, which then cancels the work at its next report: the exceptions unwind through
// write_file_atomically() and the frame writers, which remove their temporary outputs.
std::atomic<int> stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "written by a signal handler");

// How long a cancelled run may take to reach its next progress report. Some stages report
// rarely or not at all (a long replay, a phantom, a region); past this the process ends at
// once (exit 128 + the signal), which may leave a temporary file behind. Once a report is
// reached the deadline is lifted: the clean-up (an encoder finishing, files removed) may take
// as long as it needs.
constexpr unsigned kCancelGraceSeconds = 5;

extern "C" void on_stop_signal(int signal_number) {
  stop_signal.store(signal_number);
  alarm(kCancelGraceSeconds);
}

extern "C" void on_cancel_overdue(int) {
  constexpr char message[] = "skelnav: cancelled; the run did not stop within 5 s and was ended\n";
  const ssize_t ignored = write(STDERR_FILENO, message, sizeof message - 1);
  (void)ignored;
  _exit(128 + stop_signal.load());
}

}  // namespace

// A repeated signal does not kill the run at once: coreutils' timeout sends its signal twice
// (to the command and to its process group). SIGQUIT (Ctrl and backslash) still does.
void cancel_on_stop_signals() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &action, nullptr);
  struct sigaction overdue {};
  overdue.sa_handler = on_cancel_overdue;
  sigemptyset(&overdue.sa_mask);
  sigaction(SIGALRM, &overdue, nullptr);
}

bool stop_requested() { return stop_signal.load() != 0; }

// Progress lines into a log (stderr not a terminal): a line for a stage still running after
// kLogLineInterval since its start or its last line, so a long movie or a paper-scale scan shows
// it is alive, and a short run writes none.
constexpr auto kLogLineInterval = std::chrono::seconds(5);

RunContext make_run_context(const CommonOptions& options) {
  RunContext ctx;
  ctx.threads = options.threads;
  const bool draw = !options.quiet && isatty(STDERR_FILENO);
  const bool log = !options.quiet && !draw;
  struct LogState {
    std::mutex mutex;
    std::string stage;
    std::chrono::steady_clock::time_point since;
  };
  auto state = std::make_shared<LogState>();
  ctx.progress = [draw, log, state](std::string_view stage, double fraction) {
    if (stop_signal.load() != 0) {
      alarm(0);  // the run reached a report: it unwinds now, removing its temporary files
      return false;
    }
    if (draw) {
      std::fprintf(stderr, "\r%-24.*s %3d%%", static_cast<int>(stage.size()), stage.data(),
                   static_cast<int>(fraction * 100 + 0.5));
      if (fraction >= 1.0) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    } else if (log) {
      const std::lock_guard<std::mutex> lock(state->mutex);
      const auto now = std::chrono::steady_clock::now();
      if (stage != state->stage) {
        state->stage = stage;
        state->since = now;
      } else if (fraction < 1.0 && now - state->since >= kLogLineInterval) {
        std::fprintf(stderr, "skelnav: %.*s %d%%\n", static_cast<int>(stage.size()), stage.data(),
                     static_cast<int>(fraction * 100));
        std::fflush(stderr);
        state->since = now;
      }
    }
    return true;
  };
  return ctx;
}

void check_outputs(const std::vector<std::string>& paths, const CommonOptions& options,
                   const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  // An output that is an input (also through a link or another spelling of its path): even
  // with --force, writing it would destroy what the run reads.
  for (const std::string& p : paths) {
    if (p.empty() || !fs::exists(p)) continue;
    for (const std::string& in : inputs) {
      std::error_code ec;
      if (!in.empty() && fs::exists(in) && fs::equivalent(p, in, ec) && !ec)
        throw InputError("output " + p + " is also an input of this run (" + in +
                         "); writing it would destroy it: give the output another name");
    }
  }
  // Two outputs of one run with the same name: the later would silently replace the earlier.
  std::vector<fs::path> seen;
  for (const std::string& p : paths) {
    if (p.empty()) continue;
    std::error_code ec;
    const fs::path resolved = fs::weakly_canonical(fs::absolute(p), ec);
    const fs::path key = ec ? fs::absolute(p).lexically_normal() : resolved;
    for (const fs::path& other : seen)
      if (other == key)
        throw InputError("two outputs of this run name the same file, " + p + "; give each output its own name");
    seen.push_back(key);
  }
  for (const std::string& p : paths) {
    if (p.empty()) continue;
    const fs::path path(p);
    const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
    if (!fs::is_directory(folder)) {
      throw InputError("cannot write " + p + ": folder " + folder.string() + " does not exist; create it first");
    }
    if (fs::exists(path) && !options.force) {
      throw InputError("output " + p + " already exists; choose another name or pass --force to overwrite it");
    }
  }
}

void require_extension(const std::string& path, const std::string& option, const std::string& extension,
                       const std::string& what) {
  if (path.empty() || full_extension(path) == extension ||
      std::filesystem::path(path).extension().string() == extension)
    return;
  throw InputError(option + " " + path + ": " + what + "; give a name ending in " + extension);
}

Vec3 parse_triple(const std::string& text, const std::string& option) {
  Vec3 v;
  char comma1 = 0, comma2 = 0;
  std::istringstream in(text);
  in >> v.x >> comma1 >> v.y >> comma2 >> v.z;
  if (!in || comma1 != ',' || comma2 != ',' || !(in >> std::ws).eof() || !is_finite(v)) {
    throw InputError(option + " '" + text + "': expected three numbers separated by commas, e.g. " + option +
                     " 120,200,45");
  }
  return v;
}

double peak_memory_mb() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kb = 0;
      status >> kb;
      return kb / 1024.0;
    }
    status.ignore(1 << 20, '\n');
  }
  return 0;
}

void say(const CommonOptions& options, const std::string& line) {
  if (!options.quiet) std::printf("%s\n", line.c_str());
}

std::string grid_difference_text(const Geometry& a, const Geometry& b, double tolerance) {
  auto beyond = [](const auto& x, const auto& y, size_t n, double limit) {
    for (size_t i = 0; i < n; ++i)
      if (std::abs(x[i] - y[i]) > limit) return true;
    return false;
  };
  // (same_grid's tolerances: `tolerance` for spacing and direction, 100 x for the origin, mm.)
  std::vector<std::string> parts;
  if (a.dims != b.dims) parts.push_back("dims");
  if (beyond(a.spacing_mm, b.spacing_mm, 3, tolerance)) parts.push_back("spacing");
  if (beyond(a.origin_mm, b.origin_mm, 3, 100 * tolerance)) parts.push_back("origin");
  if (beyond(a.direction, b.direction, 9, tolerance)) parts.push_back("direction");
  if (parts.empty()) return "their grids differ";
  std::string text = "their " + parts[0];
  for (size_t i = 1; i < parts.size(); ++i) text += (i + 1 == parts.size() ? " and " : ", ") + parts[i];
  // ("dims" is a plural.)
  return text + (parts.size() == 1 && parts[0] != "dims" ? " differs" : " differ");
}

}  // namespace skelnav::cli
