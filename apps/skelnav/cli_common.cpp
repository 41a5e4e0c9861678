#include "cli_common.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "skelnav/core/error.hpp"

namespace skelnav::cli {

const CLI::Validator& non_negative() {
  static const CLI::Validator check(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return "'" + text + "' is not a number";
        if (!(value >= 0)) return text + " is negative; give 0 or more";
        return {};
      },
      "NUMBER >= 0", "non-negative");
  return check;
}

void add_common_options(CLI::App& sub, CommonOptions& options) {
  sub.add_option("--threads", options.threads, "Worker threads (0: all cores); results do not depend on it")
      ->check(non_negative());
  sub.add_flag("-q,--quiet", options.quiet, "No progress and no summary");
  sub.add_flag("-f,--force", options.force, "Overwrite existing output files");
}

RunContext make_run_context(const CommonOptions& options) {
  RunContext ctx;
  ctx.threads = options.threads;
  if (!options.quiet && isatty(STDERR_FILENO)) {
    ctx.progress = [](std::string_view stage, double fraction) {
      std::fprintf(stderr, "\r%-24.*s %3d%%", static_cast<int>(stage.size()), stage.data(),
                   static_cast<int>(fraction * 100 + 0.5));
      if (fraction >= 1.0) std::fprintf(stderr, "\n");
      std::fflush(stderr);
      return true;
    };
  }
  return ctx;
}

void check_outputs(const std::vector<std::string>& paths, const CommonOptions& options) {
  namespace fs = std::filesystem;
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

}  // namespace skelnav::cli
