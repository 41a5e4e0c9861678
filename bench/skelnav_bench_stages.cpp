// skelnav-bench-stages: times the pipeline's stages on one benchmark case and
// prints JSON (read by bench/report.py, which writes docs/benchmarks.md).
//
// Sections: options · memory probes (/proc/self/status) · .npy writer (to feed the
// same mask to the Python peers) · cases (the colon phantom, or a synthetic tube
// of a given voxel count) · stages · main.
//
// Every stage runs `--repeats` times; the JSON holds every run and the median.
// Memory: before the timed runs, one untimed pass of the whole pipeline runs with
// the kernel's peak-RSS mark reset (/proc/self/clear_refs "5"), so
// peak_extra_mb = VmHWM during the pipeline - VmRSS with only the input in memory.
// Large allocations are forced to mmap (mallopt) so freed stage memory goes back
// to the kernel and every run pays for its own memory, as a CLI run would.

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "synthetic_tube.hpp"

namespace {

using skelnav::Index3;
using skelnav::MaskVolume;
using skelnav::Region;
using skelnav::RunContext;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string case_name = "tube";  // tube | colon
  int64_t target_voxels = 3'000'000;
  int repeats = 5;
  int threads = 0;
  std::string mask_npy;   // scan-sized uint8 mask, shape (nz, ny, nx)
  std::string dfb_npy;    // our DFB, float32, one per region voxel in scan C order
  std::string json_path;  // default: stdout
};

// --- memory probes --------------------------------------------------------------
double status_mb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string prefix = std::string(key) + ":";
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) return std::stod(line.substr(prefix.size())) / 1024.0;  // kB -> MB
  return -1;
}
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  return static_cast<bool>(out.flush());
}

// --- .npy writer (NumPy format 1.0, little-endian, C order) ---------------------
void write_npy(const std::string& path, const std::string& descr, const std::vector<int64_t>& shape,
               const void* data, size_t bytes) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (";
  for (size_t i = 0; i < shape.size(); ++i) dict += std::to_string(shape[i]) + (shape.size() == 1 ? "," : i + 1 < shape.size() ? ", " : "");
  dict += "), }";
  size_t total = 10 + dict.size() + 1;
  dict.append((64 - total % 64) % 64, ' ');
  dict += '\n';
  skelnav::write_file_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    const unsigned char magic[8] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
    out.write(reinterpret_cast<const char*>(magic), 8);
    const uint16_t len = static_cast<uint16_t>(dict.size());
    const unsigned char le[2] = {static_cast<unsigned char>(len & 0xff), static_cast<unsigned char>(len >> 8)};
    out.write(reinterpret_cast<const char*>(le), 2);
    out << dict;
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    if (!out.flush()) throw skelnav::InputError("cannot write " + path + ": check the folder and free space");
  });
}

// --- cases ------------------------------------------------------------------------
struct Case {
  std::string description;
  MaskVolume mask;  // the navigable region as a scan-sized mask (the stage input)
  double input_mb = 0;
};

Case make_case(const Options& o) {
  Case c;
  if (o.case_name == "tube") {
    skelnav::bench::TubeOptions t;
    t.target_voxels = o.target_voxels;
    c.mask = skelnav::bench::make_tube_mask(t);
    c.description = "synthetic tortuous tube (bench/synthetic_tube.hpp), about " + std::to_string(o.target_voxels) +
                    " voxels";
  } else {
    throw skelnav::InputError("unknown case '" + o.case_name + "': use tube or colon");
  }
  c.input_mb = double(c.mask.voxels.size()) / (1024.0 * 1024.0);
  return c;
}

// --- stages -----------------------------------------------------------------------
struct StageTimes {
  std::string name;
  std::vector<double> runs_s;      // wall clock
  std::vector<double> cpu_runs_s;  // process CPU time (all threads): less sensitive to a busy machine
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double cpu_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

template <class Fn>
void timed(StageTimes& t, Fn&& fn) {
  const double c0 = cpu_now_s();
  const auto t0 = Clock::now();
  fn();
  t.runs_s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  t.cpu_runs_s.push_back(cpu_now_s() - c0);
}

int run(const Options& o) {
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
  RunContext ctx;
  ctx.threads = o.threads;
  const auto t_gen = Clock::now();
  Case c = make_case(o);
  const double generate_s = std::chrono::duration<double>(Clock::now() - t_gen).count();
  if (!o.mask_npy.empty()) {
    const Index3& d = c.mask.geometry.dims;
    write_npy(o.mask_npy, "|u1", {d[2], d[1], d[0]}, c.mask.voxels.data(), c.mask.voxels.size());
  }

  // Untimed pass with the peak-RSS mark reset: memory of the pipeline beyond its input.
  malloc_trim(0);
  const bool hwm_reset = reset_peak_rss();
  const double baseline_rss_mb = status_mb("VmRSS");
  int64_t region_voxels = 0, region_bytes = 0;
  Index3 box_dims{};
  skelnav::DfbWork work;
  {
    const Region region = Region::from_mask(c.mask);
    const std::vector<float> dfb = skelnav::distance_from_boundary_mm(region, ctx, work);
    region_voxels = region.size();
    region_bytes = region.memory_bytes();
    box_dims = region.box_dims();
    if (!o.dfb_npy.empty()) write_npy(o.dfb_npy, "<f4", {region.size()}, dfb.data(), dfb.size() * sizeof(float));
  }
  const double peak_rss_mb = status_mb("VmHWM");

  // Timed runs: each stage on its own, repeated.
  StageTimes t_region{"region", {}}, t_dfb{"dfb", {}};
  for (int rep = 0; rep < o.repeats; ++rep) {
    Region region;
    timed(t_region, [&] { region = Region::from_mask(c.mask); });
    std::vector<float> dfb;
    timed(t_dfb, [&] { dfb = skelnav::distance_from_boundary_mm(region, ctx); });
  }

  nlohmann::json j;
  j["case"] = o.case_name;
  j["description"] = c.description;
  j["threads"] = ctx.thread_count();
  j["repeats"] = o.repeats;
  const auto& g = c.mask.geometry;
  j["scan_dims"] = {g.dims[0], g.dims[1], g.dims[2]};
  j["spacing_mm"] = {g.spacing_mm[0], g.spacing_mm[1], g.spacing_mm[2]};
  j["scan_voxels"] = g.voxel_count();
  j["region_voxels"] = region_voxels;
  j["box_dims"] = {box_dims[0], box_dims[1], box_dims[2]};
  j["box_voxels"] = box_dims[0] * box_dims[1] * box_dims[2];
  j["generate_s"] = generate_s;
  j["dfb_work"] = {{"voxels_visited", work.voxels_visited}, {"runs", work.runs}};
  j["memory"] = {{"input_mb", c.input_mb},
                 {"baseline_rss_mb", baseline_rss_mb},
                 {"pipeline_peak_rss_mb", peak_rss_mb},
                 {"peak_extra_mb", hwm_reset ? peak_rss_mb - baseline_rss_mb : -1.0},
                 {"region_mb", double(region_bytes) / (1024.0 * 1024.0)},
                 {"peak_reset_supported", hwm_reset}};
  nlohmann::json stages = nlohmann::json::array();
  for (const StageTimes* s : {&t_region, &t_dfb})
    stages.push_back({{"name", s->name},
                      {"median_s", median(s->runs_s)},
                      {"runs_s", s->runs_s},
                      {"cpu_median_s", median(s->cpu_runs_s)},
                      {"cpu_runs_s", s->cpu_runs_s}});
  j["stages"] = stages;
  const std::string text = j.dump(2) + "\n";
  if (o.json_path.empty()) {
    std::cout << text;
  } else {
    skelnav::write_file_atomically(o.json_path, [&](const std::filesystem::path& tmp) {
      std::ofstream out(tmp);
      out << text;
      if (!out.flush()) throw skelnav::InputError("cannot write " + o.json_path);
    });
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Times skelnav's pipeline stages on a benchmark case; prints JSON", "skelnav-bench-stages"};
  Options o;
  app.add_option("--case", o.case_name, "tube (synthetic, --target-voxels) or colon (the paper-scale phantom)")
      ->check(CLI::IsMember({"tube", "colon"}));
  app.add_option("--target-voxels", o.target_voxels, "tube case: about this many region voxels")
      ->check(CLI::Range(int64_t{1000}, int64_t{60'000'000}));
  app.add_option("--repeats", o.repeats, "timed runs per stage (the median is reported)")->check(CLI::Range(1, 100));
  app.add_option("--threads", o.threads, "threads (0: all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--mask-npy", o.mask_npy, "also write the scan-sized mask as .npy (shape nz,ny,nx)");
  app.add_option("--dfb-npy", o.dfb_npy, "also write our DFB (float32 per region voxel, scan C order) as .npy");
  app.add_option("--json", o.json_path, "write the JSON here instead of stdout");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const skelnav::InputError& e) {
    std::fprintf(stderr, "skelnav-bench-stages: error: %s\n", e.what());
    return skelnav::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skelnav-bench-stages: internal error: %s\n", e.what());
    return skelnav::kExitInternal;
  }
}
