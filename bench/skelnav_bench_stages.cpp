// skelnav-bench-stages: times the pipeline's stages on one benchmark case and
// prints JSON (read by bench/report.py, which writes docs/benchmarks.md).
//
// Sections: options · memory probes (/proc/self/status) · .npy writer (to feed the
// same mask to the Python peers) · cases (the paper-scale colon phantom, or a
// synthetic tube of a given voxel count) · stages · main.
//
// The pipeline is the one `skelnav skeleton SCAN --seed ...` runs:
//   read     read_scan of the CT written as uncompressed NRRD (colon case only)
//   region   region_from_seed: threshold window [-2000, -800] HU + the seed (the
//            source end of the lumen), flooding only the seeded component
//   dfb      distance_from_boundary_mm
//   tree     build_mcs_tree from the given source S (the paper: S is user-given)
//   centerline + branches   skeletonize_with_tree (its own split is reported too: centerline,
//                           branches, links)
//   write    write_skeleton_json
//   auto source (extra, not in the totals): automatic_source, when S is not given
//   tree, the paper's cost (extra): build_mcs_tree with EdgeCost::kInverseDfb, the default
//            before issue 25, for the ratio of the default's tree to it
// Every stage runs `--repeats` times; the JSON holds every run and the median, both
// wall clock and process CPU time.
// Memory: before the timed runs, one untimed pass of region..write runs with the
// kernel's peak-RSS mark reset (/proc/self/clear_refs "5"), so
//   peak_extra_mb = VmHWM during the pipeline - VmRSS with only the input CT in memory.
// Large allocations are forced to mmap (mallopt) so freed stage memory goes back
// to the kernel and every run pays for its own memory, as a CLI run would.

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/segment/navigable_region.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "synthetic_tube.hpp"

namespace {

using namespace skelnav;  // a program file, not a header
using Clock = std::chrono::steady_clock;

struct Options {
  std::string case_name = "tube";  // tube | colon
  int64_t target_voxels = 3'000'000;
  int repeats = 5;
  int threads = 0;
  bool skeleton = true;
  std::string work_dir;   // scratch files (CT as NRRD, skeleton JSON)
  std::string mask_npy;   // the region as a scan-sized uint8 mask, shape (nz, ny, nx)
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
  for (size_t i = 0; i < shape.size(); ++i)
    dict += std::to_string(shape[i]) + (shape.size() == 1 ? "," : i + 1 < shape.size() ? ", " : "");
  dict += "), }";
  const size_t total = 10 + dict.size() + 1;
  dict.append((64 - total % 64) % 64, ' ');
  dict += '\n';
  write_file_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    const unsigned char magic[8] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
    out.write(reinterpret_cast<const char*>(magic), 8);
    const uint16_t len = static_cast<uint16_t>(dict.size());
    const unsigned char le[2] = {static_cast<unsigned char>(len & 0xff), static_cast<unsigned char>(len >> 8)};
    out.write(reinterpret_cast<const char*>(le), 2);
    out << dict;
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    if (!out.flush()) throw InputError("cannot write " + path + ": check the folder and free space");
  });
}

// --- cases ------------------------------------------------------------------------
struct Case {
  std::string description;
  std::filesystem::path ct_path;  // colon: the CT as NRRD, read by the read stage
  ScalarVolume ct;                // tube: the CT in memory (no read stage)
  Index3 seed_ijk{};              // source end of the lumen: the region seed and S
  double generate_s = 0;
};

Case make_case(const Options& o) {
  Case c;
  const auto t0 = Clock::now();
  if (o.case_name == "tube") {
    bench::TubeOptions t;
    t.target_voxels = o.target_voxels;
    const MaskVolume mask = bench::make_tube_mask(t);
    c.ct = ScalarVolume(mask.geometry, 40.0f);
    for (size_t v = 0; v < mask.voxels.size(); ++v)
      if (mask.voxels[v]) c.ct.voxels[v] = -1000.0f;
    c.seed_ijk = bench::tube_start_ijk(t);
    c.description = "synthetic tortuous tube (bench/synthetic_tube.hpp), about " +
                    std::to_string(o.target_voxels / 1000) + "k voxels, air -1000 HU in 40 HU";
  } else {
    Phantom ph = make_colon_phantom();
    const Vec3 s = ph.ct.geometry.mm_to_index(ph.truth.source_mm);
    c.seed_ijk = {std::llround(s.x), std::llround(s.y), std::llround(s.z)};
    c.ct_path = std::filesystem::path(o.work_dir) / "colon.nrrd";
    std::filesystem::remove(c.ct_path);
    write_volume(ph.ct, c.ct_path, WriteOptions{.compress = false});
    c.description = "colon phantom (make_colon_phantom, seed 0, scale 1), CT read back from uncompressed NRRD";
  }
  c.generate_s = std::chrono::duration<double>(Clock::now() - t0).count();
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

Region segment(const ScalarVolume& ct, const Index3& seed) {
  SeedOptions so;
  so.lo = -2000;
  so.hi = -800;
  so.seed_ijk = seed;
  return std::move(region_from_seed(ct, so).regions.front());
}

struct Outcome {
  int64_t region_voxels = 0, region_bytes = 0;
  Index3 box_dims{};
  DfbWork work;
  double centerline_mm = 0;
  int branches = 0;
};

// One pass of region..write; times each stage into `t` when given.
Outcome pipeline(const Options& o, const Case& c, const ScalarVolume& ct, const RunContext& ctx,
                 std::vector<StageTimes>* t, bool write_npys) {
  Outcome out;
  auto stage = [&](size_t i, auto&& fn) {
    if (t) timed((*t)[i], fn);
    else fn();
  };
  Region region;
  stage(1, [&] { region = segment(ct, c.seed_ijk); });
  std::vector<float> dfb;
  stage(2, [&] { dfb = distance_from_boundary_mm(region, ctx, out.work); });
  out.region_voxels = region.size();
  out.region_bytes = region.memory_bytes();
  out.box_dims = region.box_dims();
  if (write_npys && !o.mask_npy.empty()) {
    const MaskVolume mask = region.to_scan_mask();
    const Index3& d = mask.geometry.dims;
    write_npy(o.mask_npy, "|u1", {d[2], d[1], d[0]}, mask.voxels.data(), mask.voxels.size());
  }
  if (write_npys && !o.dfb_npy.empty())
    write_npy(o.dfb_npy, "<f4", {region.size()}, dfb.data(), dfb.size() * sizeof(float));
  if (!o.skeleton) return out;
  SkeletonOptions so;
  so.source = region.region_index_scan_ijk(c.seed_ijk);
  McsTree tree;
  stage(3, [&] { tree = build_mcs_tree(region, dfb, *so.source, so.edge_cost, ctx); });
  Skeleton sk;
  stage(4, [&] { sk = skeletonize_with_tree(region, dfb, tree, so, ctx); });
  if (t) {
    // skeletonize's own split of stage 4 (wall clock only).
    for (auto [i, key] : {std::pair<size_t, const char*>{7, "centerline"}, {8, "branches"}, {9, "links"}}) {
      const auto it = sk.timings_s.find(key);
      (*t)[i].runs_s.push_back(it == sk.timings_s.end() ? 0.0 : it->second);
      (*t)[i].cpu_runs_s.push_back(-1);
    }
  }
  const std::filesystem::path skel_path = std::filesystem::path(o.work_dir) / "bench.skel.json";
  stage(5, [&] {
    std::filesystem::remove(skel_path);
    write_skeleton_json(sk, skel_path);
  });
  if (t) stage(6, [&] { automatic_source(region, dfb, SourceSide::kFarthest, so.edge_cost, ctx); });
  // The same tree with the paper's cost, the default before issue 25: the target is a default
  // no slower than it, measured in the same run.
  if (t) stage(10, [&] { tree = build_mcs_tree(region, dfb, *so.source, EdgeCost::kInverseDfb, ctx); });
  out.centerline_mm = sk.centerline().length_mm();
  for (int level = 1; level <= sk.max_level(); ++level) out.branches += sk.branch_count(level);
  return out;
}

int run(const Options& o) {
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
  RunContext ctx;
  ctx.threads = o.threads;
  Case c = make_case(o);
  std::vector<StageTimes> t{{"read", {}, {}},        {"region", {}, {}},     {"dfb", {}, {}},
                            {"tree", {}, {}},        {"centerline + branches", {}, {}},
                            {"write", {}, {}},       {"auto source", {}, {}}, {"of which centerline", {}, {}},
                            {"of which branches", {}, {}}, {"of which links", {}, {}},
                            {"tree, the paper's cost", {}, {}}};

  // The input CT: read from disk (colon) or the one in memory (tube).
  ScalarVolume read_ct;
  if (!c.ct_path.empty()) read_ct = read_scan(c.ct_path);
  const ScalarVolume& ct = c.ct_path.empty() ? c.ct : read_ct;
  const double input_mb = double(ct.voxels.size() * sizeof(float)) / (1024.0 * 1024.0);

  // Untimed pass with the peak-RSS mark reset: memory of the pipeline beyond its input.
  malloc_trim(0);
  const bool hwm_reset = reset_peak_rss();
  const double baseline_rss_mb = status_mb("VmRSS");
  const Outcome outcome = pipeline(o, c, ct, ctx, nullptr, false);
  const double peak_rss_mb = status_mb("VmHWM");
  pipeline(o, c, ct, ctx, nullptr, true);  // the .npy files for the peers (not measured)

  for (int rep = 0; rep < o.repeats; ++rep) {
    if (!c.ct_path.empty()) {
      read_ct = {};
      timed(t[0], [&] { read_ct = read_scan(c.ct_path); });
    }
    pipeline(o, c, ct, ctx, &t, false);
  }

  nlohmann::json j;
  j["case"] = o.case_name;
  j["description"] = c.description;
  j["threads"] = ctx.thread_count();
  j["repeats"] = o.repeats;
  const auto& g = ct.geometry;
  j["scan_dims"] = {g.dims[0], g.dims[1], g.dims[2]};
  j["spacing_mm"] = {g.spacing_mm[0], g.spacing_mm[1], g.spacing_mm[2]};
  j["scan_voxels"] = g.voxel_count();
  j["seed_ijk"] = {c.seed_ijk[0], c.seed_ijk[1], c.seed_ijk[2]};
  j["region_voxels"] = outcome.region_voxels;
  j["box_dims"] = {outcome.box_dims[0], outcome.box_dims[1], outcome.box_dims[2]};
  j["box_voxels"] = outcome.box_dims[0] * outcome.box_dims[1] * outcome.box_dims[2];
  j["generate_s"] = c.generate_s;
  j["dfb_work"] = {{"voxels_visited", outcome.work.voxels_visited}, {"runs", outcome.work.runs}};
  j["centerline_mm"] = outcome.centerline_mm;
  j["branches"] = outcome.branches;
  j["memory"] = {{"input_mb", input_mb},
                 {"baseline_rss_mb", baseline_rss_mb},
                 {"pipeline_peak_rss_mb", peak_rss_mb},
                 {"peak_extra_mb", hwm_reset ? peak_rss_mb - baseline_rss_mb : -1.0},
                 {"region_mb", double(outcome.region_bytes) / (1024.0 * 1024.0)},
                 {"peak_reset_supported", hwm_reset}};
  nlohmann::json stages = nlohmann::json::array();
  for (const StageTimes& s : t) {
    if (s.runs_s.empty()) continue;
    stages.push_back({{"name", s.name},
                      {"median_s", median(s.runs_s)},
                      {"runs_s", s.runs_s},
                      {"cpu_median_s", median(s.cpu_runs_s)},
                      {"cpu_runs_s", s.cpu_runs_s}});
  }
  j["stages"] = stages;
  const std::string text = j.dump(2) + "\n";
  if (o.json_path.empty()) {
    std::cout << text;
  } else {
    write_file_atomically(o.json_path, [&](const std::filesystem::path& tmp) {
      std::ofstream out(tmp);
      out << text;
      if (!out.flush()) throw InputError("cannot write " + o.json_path);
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
  app.add_flag("!--no-skeleton", o.skeleton, "stop after the DFB");
  app.add_option("--work-dir", o.work_dir, "folder for scratch files (CT as NRRD, skeleton JSON)")->required();
  app.add_option("--mask-npy", o.mask_npy, "also write the region as a scan-sized .npy mask (shape nz,ny,nx)");
  app.add_option("--dfb-npy", o.dfb_npy, "also write our DFB (float32 per region voxel, scan C order) as .npy");
  app.add_option("--json", o.json_path, "write the JSON here instead of stdout");
  CLI11_PARSE(app, argc, argv);
  try {
    if (!std::filesystem::is_directory(o.work_dir))
      throw InputError("--work-dir " + o.work_dir + " is not a folder; create it first");
    return run(o);
  } catch (const InputError& e) {
    std::fprintf(stderr, "skelnav-bench-stages: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skelnav-bench-stages: internal error: %s\n", e.what());
    return kExitInternal;
  }
}
