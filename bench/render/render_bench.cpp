// skelnav-render-bench: frames per second of the endoluminal ray caster with the camera inside
// a lumen, and the exact inputs (volume, camera, transfer function, sample distance) the VTK
// comparison (bench/render/vtk_raycast.py) renders, so both run on the same scene.
//
//   skelnav-render-bench --scene colon [--scale 1] | --scene chest --data DICOM_DIR
//       --out DIR [--sizes 512,256] [--runs 9] [--threads 2] [--crop-margin 8] [--full-only]
// Writes DIR/SCENE.mha (the scan cropped to the region's box + 8 voxels, or --crop-margin;
// identity direction), DIR/SCENE.json (camera, transfer function, sample step, our timings,
// how far the adaptive full-quality frame is from tracing every pixel, and how far the frame
// with a ray per pixel is from one rendered without any leaping or skipping) and prints one
// line per size and mode: "ours SCENE SIZE MODE wall_ms wall_fps cpu_ms cpu_fps". Never
// asserts a time. --full-only times the default full quality alone (no ray-per-pixel and
// interactive frames, no comparisons): for side-by-side runs of two builds and for profilers.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/render/empty_space.hpp"
#include "skelnav/render/flythrough.hpp"
#include "skelnav/render/render_frame.hpp"
#include "skelnav/segment/navigable_region.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

using namespace skelnav;

namespace {

struct Args {
  std::string scene = "colon";
  double scale = 1.0;
  std::string data;
  std::string out = ".";
  std::vector<int> sizes{512, 256};
  int runs = 9;
  int threads = 2;
  double at_fraction = 0.4;  // camera at this fraction of the centerline's DFS range
  int crop_margin = 8;       // voxels of scan kept around the region's box (large: the whole scan)
  bool full_only = false;    // only the default full quality, no comparisons
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError("missing value after " + k);
      return argv[++i];
    };
    if (k == "--scene") a.scene = next();
    else if (k == "--scale") a.scale = std::stod(next());
    else if (k == "--data") a.data = next();
    else if (k == "--out") a.out = next();
    else if (k == "--runs") a.runs = std::stoi(next());
    else if (k == "--threads") a.threads = std::stoi(next());
    else if (k == "--at") a.at_fraction = std::stod(next());
    else if (k == "--crop-margin") a.crop_margin = std::stoi(next());
    else if (k == "--full-only") a.full_only = true;
    else if (k == "--sizes") {
      a.sizes.clear();
      std::stringstream ss(next());
      std::string item;
      while (std::getline(ss, item, ',')) a.sizes.push_back(std::stoi(item));
    } else {
      throw InputError("unknown option " + k);
    }
  }
  return a;
}

// Mean and worst channel differences between two frames of the same size.
nlohmann::json frame_difference(const Image& a, const Image& b) {
  double sum = 0;
  int64_t over16 = 0, differing = 0;
  int worst = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    int w = 0;
    for (int c = 0; c < 3; ++c) w = std::max(w, std::abs(a.rgba[i + c] - b.rgba[i + c]));
    sum += w;
    over16 += w > 16;
    differing += w > 0;
    worst = std::max(worst, w);
  }
  const double pixels = static_cast<double>(a.rgba.size() / 4);
  return {{"mean_levels", sum / pixels}, {"max_levels", worst}, {"pixels_over_16_levels", over16},
          {"pixels_differing", differing}, {"pixels", pixels}};
}

// Relative first-hit depth differences |a - b| / b over the pixels where both hit (the depth
// buffer hides overlays behind the wall and answers picks), and the pixels where only one hits.
nlohmann::json depth_difference(const std::vector<float>& a, const std::vector<float>& b) {
  std::vector<double> relative;
  int64_t hit_mismatch = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const bool fa = std::isfinite(a[i]), fb = std::isfinite(b[i]);
    if (fa != fb) ++hit_mismatch;
    if (fa && fb && b[i] > 0) relative.push_back(std::abs(a[i] - b[i]) / b[i]);
  }
  if (relative.empty()) return {{"pixels_compared", 0}, {"pixels_hit_mismatch", hit_mismatch}};
  std::sort(relative.begin(), relative.end());
  const auto quantile = [&](double q) { return relative[static_cast<size_t>(q * static_cast<double>(relative.size() - 1))]; };
  return {{"pixels_compared", relative.size()}, {"median_relative", quantile(0.5)}, {"p99_relative", quantile(0.99)},
          {"max_relative", relative.back()}, {"pixels_hit_mismatch", hit_mismatch}};
}

// The scan cropped to the region's box grown by `margin` voxels (clamped to the scan), with the
// region re-expressed on the crop; identity direction required (VTK image data has none).
struct Cropped {
  ScalarVolume scan;
  Region region;
};

Cropped crop_to_region(const ScalarVolume& scan, const Region& region, int margin) {
  const Geometry& g = scan.geometry;
  Index3 lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max<int64_t>(0, region.box_min_ijk()[a] - margin);
    hi[a] = std::min<int64_t>(g.dims[a] - 1, region.box_min_ijk()[a] + region.box_dims()[a] - 1 + margin);
  }
  Geometry cg = g;
  cg.dims = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  cg.origin_mm = g.index_to_mm(to_vec3(lo));
  Cropped c;
  c.scan = ScalarVolume(cg);
  MaskVolume mask(cg, 0);
  for (int64_t k = 0; k < cg.dims[2]; ++k)
    for (int64_t j = 0; j < cg.dims[1]; ++j)
      for (int64_t i = 0; i < cg.dims[0]; ++i) {
        const Index3 s{i + lo[0], j + lo[1], k + lo[2]};
        c.scan.at(i, j, k) = scan.at(s);
        mask.at(i, j, k) = region.region_index_scan_ijk(s) >= 0;
      }
  c.region = Region::from_mask(mask);
  return c;
}

// CPU time of the whole process (all threads), ms: on a shared machine wall time measures the
// other users too; CPU time per frame / threads is what the frame costs on dedicated cores.
double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

nlohmann::json vec(const Vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

int main(int argc, char** argv) try {
  const Args args = parse(argc, argv);
  RunContext ctx;
  ctx.threads = args.threads;
  ScalarVolume scan;
  Region region;
  std::string description;
  if (args.scene == "colon") {
    ColonPhantomOptions po;
    po.scale = args.scale;
    Phantom ph = make_colon_phantom(po, ctx);
    scan = std::move(ph.ct);
    region = Region::from_mask(ph.lumen);
    description = "colon phantom (seed 0, scale " + std::to_string(args.scale) + ")";
  } else if (args.scene == "chest") {
    if (args.data.empty()) throw InputError("--scene chest needs --data DICOM_DIR");
    scan = read_scan(args.data);
    // The airway: air below -950 HU connected to the trachea (docs/segmentation.md's seed).
    const SeedOptions airway{.lo = -1024, .hi = -950, .seed_ijk = {240, 236, 260}, .connectivity = 26};
    region = std::move(region_from_seed(scan, airway).regions.at(0));
    description = "chest CT LIDC-IDRI-0314, airway (-1024..-950 HU from the trachea seed)";
  } else {
    throw InputError("--scene must be colon or chest");
  }
  const std::array<double, 9> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i)
    if (std::abs(scan.geometry.direction[i] - identity[i]) > 1e-6)
      throw InputError("the benchmark needs an axis-aligned scan (identity direction) to match VTK's image data");
  Cropped c = crop_to_region(scan, region, args.crop_margin);
  scan = ScalarVolume();
  const std::vector<float> dfb = distance_from_boundary_mm(c.region, ctx);
  const Skeleton skeleton = skeletonize(c.region, dfb, {}, ctx);
  const FlightPath path = centerline_flight_path(skeleton, c.region, dfb);
  const auto [dfs_lo, dfs_hi] = std::minmax_element(path.dfs_mm.begin(), path.dfs_mm.end());
  const double at = *dfs_lo + args.at_fraction * (*dfs_hi - *dfs_lo);
  const CameraPose pose = pose_at_dfs(path, at, FlyDirection::antegrade, 90.0);

  RenderOptions o;
  o.draw_overlays = false;
  const TransferFunction& tf = o.transfer;
  const double step = 0.5 * std::min({c.scan.geometry.spacing_mm.x, c.scan.geometry.spacing_mm.y,
                                      c.scan.geometry.spacing_mm.z});
  o.sample_step_mm = step;
  // Built once per scene and transfer function, as the viewer and fly-through do.
  const auto space_t0 = std::chrono::steady_clock::now();
  const EmptySpaceMap space = build_empty_space_map(c.scan, c.region, dfb, o.transfer, ctx);
  const double space_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - space_t0).count();
  const RenderScene scene{c.scan, c.region, dfb, nullptr, &space};

  std::filesystem::create_directories(args.out);
  const std::filesystem::path volume_path = std::filesystem::path(args.out) / (args.scene + ".mha");
  write_volume(c.scan, volume_path);

  nlohmann::json doc;
  doc["scene"] = args.scene;
  doc["description"] = description;
  doc["volume"] = volume_path.filename().string();
  doc["dims"] = {c.scan.geometry.dims[0], c.scan.geometry.dims[1], c.scan.geometry.dims[2]};
  doc["region_voxels"] = c.region.size();
  doc["camera"] = {{"position_mm", vec(pose.position_mm)},
                   {"focal_point_mm", vec(pose.position_mm + pose.view * 10.0)},
                   {"view", vec(pose.view)},
                   {"up", vec(pose.up)},
                   {"fov_deg", pose.fov_deg},
                   {"dfs_mm", at}};
  nlohmann::json points = nlohmann::json::array();
  for (const TransferPoint& p : tf.points) points.push_back({p.hu, p.r, p.g, p.b, p.opacity});
  doc["transfer"] = {{"points", points},
                     {"unit_distance_mm", tf.unit_distance_mm},
                     {"ambient", tf.material.ambient},
                     {"diffuse", tf.material.diffuse},
                     {"specular", tf.material.specular},
                     {"specular_power", tf.material.shininess}};
  doc["sample_step_mm"] = step;
  doc["threads"] = args.threads;
  doc["empty_space_map"] = {{"build_ms", space_ms}, {"bytes", space.memory_bytes()}};
  nlohmann::json timings = nlohmann::json::array();
  for (int size : args.sizes) {
    Image adaptive_frame, every_pixel_frame;
    std::vector<float> adaptive_depth, every_pixel_depth;
    o.width = o.height = size;
    // full: the default full quality (adaptive refinement); every_pixel: full quality with a
    // ray for every pixel (what VTK does); interactive: half resolution, twice the step.
    for (const char* mode : {"full", "every_pixel", "interactive"}) {
      const std::string m = mode;
      if (args.full_only && m != "full") continue;
      o.quality = m == "interactive" ? RenderQuality::interactive : RenderQuality::full;
      o.adaptive_refinement = m != "every_pixel";
      // One frame's buffers for the warm-up and all runs, as a viewer keeps them (VTK keeps its
      // own too).
      FrameBuffers fb;
      render_frame_buffers_into(fb, scene, pose, o, ctx);  // warm-up
      std::vector<double> ms, cpu;
      RenderStats stats;
      for (int r = 0; r < args.runs; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = process_cpu_ms();
        render_frame_buffers_into(fb, scene, pose, o, ctx);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        cpu.push_back(process_cpu_ms() - c0);
        stats = fb.stats;
        if (r == 0) {
          if (m != "interactive") {
            (m == "full" ? adaptive_frame : every_pixel_frame) = fb.image;
            (m == "full" ? adaptive_depth : every_pixel_depth) = fb.depth_mm;
          }
          write_png(fb.image, std::filesystem::path(args.out) /
                                  (args.scene + "_ours_" + m + "_" + std::to_string(size) + ".png"));
        }
      }
      const double med = median(ms), med_cpu = median(cpu);
      // Columns: ours SCENE SIZE MODE wall_ms wall_fps cpu_ms cpu_fps(= threads * 1000 / cpu_ms)
      std::printf("ours %s %d %s %.2f %.1f %.2f %.1f\n", args.scene.c_str(), size, mode, med, 1000.0 / med, med_cpu,
                  args.threads * 1000.0 / med_cpu);
      std::fflush(stdout);
      timings.push_back({{"size", size}, {"quality", m}, {"median_ms", med}, {"fps", 1000.0 / med},
                         {"min_ms", *std::min_element(ms.begin(), ms.end())},
                         {"median_cpu_ms", med_cpu}, {"cpu_fps", args.threads * 1000.0 / med_cpu}, {"runs", args.runs},
                         {"samples", stats.samples}, {"leaps", stats.leaps}, {"skipped", stats.skipped}, {"bundle_steps", stats.bundle_steps},
                         {"interpolated", stats.interpolated}, {"rays", stats.rays}});
    }
    if (args.full_only) continue;
    doc["adaptive_vs_every_pixel"][std::to_string(size)] = frame_difference(adaptive_frame, every_pixel_frame);
    doc["adaptive_vs_every_pixel"][std::to_string(size)]["depth"] = depth_difference(adaptive_depth, every_pixel_depth);
    // A ray per pixel without any skipping (no DFB leaps, no transparent cells): how far
    // leaping and skipping are from exact on this scene (exact by construction, docs/rendering.md;
    // this checks it). Rendered once, not timed.
    RenderOptions no_skipping = o;
    no_skipping.quality = RenderQuality::full;
    no_skipping.adaptive_refinement = false;
    no_skipping.space_leaping = false;
    doc["skipping_vs_none"][std::to_string(size)] =
        frame_difference(every_pixel_frame, render_frame(scene, pose, no_skipping, ctx));
  }
  doc["ours"] = timings;
  std::ofstream(std::filesystem::path(args.out) / (args.scene + ".json")) << doc.dump(2) << "\n";
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "skelnav-render-bench: %s\n", e.what());
  return 2;
}
