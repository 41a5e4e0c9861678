// skelnav-accuracy: our skeleton against the analytic truth of the phantoms
// (issue 4, "Accuracy"; results in docs/accuracy.md, run by bench/accuracy/run.sh).
//
// For each phantom kind: build the phantom (src/skelnav/phantom), take its analytic
// lumen as the region, DFB -> MCS tree -> centerline + branches (the library, exactly
// what `skelnav skeleton` runs) with S and E at the truth's source and end voxels, then
//   - offset of the main centerline (voxel path, and the smoothed flight path) to the
//     truth curve 0: mean / max / 95th percentile, in mm and in voxels (ijk space);
//   - coverage: the fraction of truth points (all curves) within tolerance of the
//     skeleton, and of curve 0 within tolerance of the centerline;
//   - tips: recall and precision of skeleton ends (centerline end E + branch tips)
//     against the truth tips, one-to-one, nearest first, within radius + 2 voxels.
// It also writes, for the topological-thinning comparison (thinning_compare.py):
//   KIND.mask.npy (uint8, shape (nz, ny, nx)), KIND.centerline.ijk.txt, KIND.truth.json.
// Output: KIND.accuracy.json per kind in --out, and a Markdown table on stdout.
//
// Sections: options · geometry helpers · metrics · main.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/tip_scores.hpp"
#include "skelnav/skeleton/flight_path.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace {

using namespace skelnav;

// --- options -----------------------------------------------------------------------
struct Options {
  std::vector<std::string> kinds{"colon", "tree", "ribcage"};
  double scale = 1.0;
  uint32_t seed = 0;
  int threads = 0;
  std::string out = ".";
};

Options parse(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    const auto value = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "skelnav-accuracy: %s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (k == "--scale") o.scale = std::stod(value());
    else if (k == "--seed") o.seed = static_cast<uint32_t>(std::stoul(value()));
    else if (k == "--threads") o.threads = std::stoi(value());
    else if (k == "--out") o.out = value();
    else if (k == "--kinds") {
      o.kinds.clear();
      std::string list = value();
      for (size_t p = 0; p <= list.size();) {
        const size_t q = std::min(list.find(',', p), list.size());
        if (q > p) o.kinds.push_back(list.substr(p, q - p));
        p = q + 1;
      }
    } else {
      std::fprintf(stderr,
                   "usage: skelnav-accuracy [--kinds colon,tree,ribcage] [--scale S] [--seed N] [--threads N] "
                   "[--out DIR]\n");
      std::exit(k == "--help" || k == "-h" ? 0 : 2);
    }
  }
  return o;
}

// --- geometry helpers ---------------------------------------------------------------
// Distance from p to the polyline (point-to-segment, brute force over segments, with
// a bounding-sphere skip).
double distance_to_polyline(const Vec3& p, const std::vector<Vec3>& line) {
  double best = std::numeric_limits<double>::infinity();
  if (line.size() == 1) return distance(p, line[0]);
  for (size_t i = 1; i < line.size(); ++i) {
    const Vec3 a = line[i - 1], b = line[i];
    const Vec3 ab = b - a;
    const double len2 = dot(ab, ab);
    const double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, norm(p - (a + ab * t)));
  }
  return best;
}

struct Offsets {
  double mean = 0, max = 0, p95 = 0;
  size_t n = 0;
};

Offsets summarize(std::vector<double> d) {
  Offsets o;
  o.n = d.size();
  if (d.empty()) return o;
  double sum = 0;
  for (const double v : d) sum += v, o.max = std::max(o.max, v);
  o.mean = sum / static_cast<double>(d.size());
  std::sort(d.begin(), d.end());
  o.p95 = d[std::min(d.size() - 1, static_cast<size_t>(0.95 * static_cast<double>(d.size())))];
  return o;
}

// Offsets of points (mm) to a truth polyline, in mm and in voxels (both in ijk space).
// The first and last `trim_mm` of the path are left out (the caps: a path ends at the
// wall of the end cap, the truth curve at its centre).
std::pair<Offsets, Offsets> offsets(const std::vector<Vec3>& pts_mm, const std::vector<Vec3>& truth_mm,
                                    const Geometry& g, double trim_mm) {
  std::vector<Vec3> truth_ijk;
  for (const Vec3& t : truth_mm) truth_ijk.push_back(g.mm_to_index(t));
  const Vec3 t0 = truth_mm.front(), t1 = truth_mm.back();
  std::vector<double> mm, vox;
  for (const Vec3& p : pts_mm) {
    if (distance(p, t0) < trim_mm || distance(p, t1) < trim_mm) continue;
    mm.push_back(distance_to_polyline(p, truth_mm));
    vox.push_back(distance_to_polyline(g.mm_to_index(p), truth_ijk));
  }
  return {summarize(mm), summarize(vox)};
}

nlohmann::json to_json(const Offsets& o) { return {{"mean", o.mean}, {"max", o.max}, {"p95", o.p95}, {"n", o.n}}; }

void write_npy_mask(const std::string& path, const MaskVolume& mask) {
  const Index3 d = mask.geometry.dims;
  std::string header = "{'descr': '|u1', 'fortran_order': False, 'shape': (" + std::to_string(d[2]) + ", " +
                       std::to_string(d[1]) + ", " + std::to_string(d[0]) + "), }";
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::ofstream f(path, std::ios::binary);
  const char magic[] = "\x93NUMPY\x01\x00";
  f.write(magic, 8);
  const uint16_t len = static_cast<uint16_t>(header.size());
  f.write(reinterpret_cast<const char*>(&len), 2);
  f.write(header.data(), static_cast<std::streamsize>(header.size()));
  f.write(reinterpret_cast<const char*>(mask.voxels.data()), static_cast<std::streamsize>(mask.voxels.size()));
}


}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  RunContext ctx;
  ctx.threads = o.threads;
  std::printf("| phantom | region voxels | centerline mean / max / p95 (mm) | centerline mean / max (voxels) | "
              "flight path mean / max (mm) | flight path mean / max (voxels) | truth covered (all / curve 0) | "
              "tips recall | tips precision | skeleton time (s) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& kind : o.kinds) {
    const Phantom p = make_phantom(kind, o.seed, o.scale, ctx);
    const Geometry& g = p.ct.geometry;
    const double max_spacing = std::max({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
    const auto t0 = std::chrono::steady_clock::now();
    const Region region = Region::from_mask(p.lumen);
    const std::vector<float> dfb = distance_from_boundary_mm(region, ctx);
    SkeletonOptions so;
    so.source = region_voxel_near(region, p.truth.source_mm);
    so.end = region_voxel_near(region, p.truth.end_mm);
    // Everything else at the defaults: every level, the salience test.
    const Skeleton sk = skeletonize(region, dfb, so, ctx);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const SkeletonPath& centerline = sk.centerline();
    const FlightPath flight = make_flight_path(centerline, region, dfb);

    // Offsets of the centerline to the truth curve 0, leaving out the end caps.
    const PhantomCurve& truth0 = p.truth.curves[0];
    const double trim = std::max(truth0.radius_mm.front(), truth0.radius_mm.back()) + max_spacing;
    const auto [voxel_mm, voxel_vox] = offsets(centerline.xyz_mm, truth0.points_mm, g, trim);
    const auto [flight_mm, flight_vox] = offsets(flight.points_mm, truth0.points_mm, g, trim);

    // Coverage: truth points within max(r / 2, 2 voxels) of the skeleton.
    std::vector<Vec3> all_skeleton;
    for (const SkeletonPath& path : sk.paths) all_skeleton.insert(all_skeleton.end(), path.xyz_mm.begin(), path.xyz_mm.end());
    int64_t truth_points = 0, covered = 0, main_points = 0, main_covered = 0;
    for (size_t c = 0; c < p.truth.curves.size(); ++c) {
      const PhantomCurve& curve = p.truth.curves[c];
      for (size_t i = 0; i < curve.points_mm.size(); i += 4) {
        const double tol = std::max(0.5 * curve.radius_mm[i], 2 * max_spacing);
        double d_all = 1e300;
        for (const Vec3& q : all_skeleton) d_all = std::min(d_all, distance(q, curve.points_mm[i]));
        ++truth_points;
        covered += d_all <= tol;
        if (c == 0) {
          double d0 = 1e300;
          for (const Vec3& q : centerline.xyz_mm) d0 = std::min(d0, distance(q, curve.points_mm[i]));
          ++main_points;
          main_covered += d0 <= tol;
        }
      }
    }
    // Tips: skeleton ends vs truth tips, one-to-one, nearest pairs first (tip_scores.hpp).
    std::vector<Vec3> ends;  // E and the branch tips (the centerline runs E -> S), but not the ends of a loop's cut
    for (size_t i = 0; i < sk.paths.size(); ++i)
    if (!sk.end_is_linked(i)) ends.push_back(sk.paths[i].xyz_mm.front());
    const TipScores tips = score_tips(ends, p.truth.tips_mm, truth_tip_radii_mm(p.truth), max_spacing);
    const auto matched = static_cast<size_t>(tips.matched);
    const double recall = tips.recall, precision = tips.precision;

    nlohmann::json j;
    j["kind"] = kind;
    j["seed"] = o.seed;
    j["scale"] = o.scale;
    j["dims"] = {g.dims[0], g.dims[1], g.dims[2]};
    j["spacing_mm"] = {g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z};
    j["region_voxels"] = region.size();
    j["truth_curves"] = p.truth.curves.size();
    j["truth_tips"] = p.truth.tips_mm.size();
    j["truth_main_length_mm"] = truth0.length_mm();
    j["skeleton_paths"] = sk.paths.size();
    j["skeleton_ends"] = ends.size();
    j["centerline_length_mm"] = centerline.length_mm();
    j["centerline_offset_mm"] = to_json(voxel_mm);
    j["centerline_offset_voxels"] = to_json(voxel_vox);
    j["flight_path_offset_mm"] = to_json(flight_mm);
    j["flight_path_offset_voxels"] = to_json(flight_vox);
    j["end_trim_mm"] = trim;
    j["coverage_all"] = static_cast<double>(covered) / static_cast<double>(std::max<int64_t>(1, truth_points));
    j["coverage_main"] = static_cast<double>(main_covered) / static_cast<double>(std::max<int64_t>(1, main_points));
    j["coverage_tolerance"] = "max(radius / 2, 2 * largest spacing)";
    j["tips_matched"] = matched;
    j["tips_recall"] = recall;
    j["tips_precision"] = precision;
    j["tip_tolerance"] = "truth tip radius + 2 * largest spacing";
    j["levels"] = so.levels;
    j["skeleton_seconds"] = seconds;
    const std::string base = o.out + "/" + kind;
    std::ofstream(base + ".accuracy.json") << j.dump(2) << "\n";
    write_npy_mask(base + ".mask.npy", p.lumen);
    {
      std::ofstream f(base + ".centerline.ijk.txt");
      for (const Index3& v : centerline.ijk) f << v[0] << ' ' << v[1] << ' ' << v[2] << '\n';
    }
    std::ofstream(base + ".truth.json") << phantom_truth_json(p);

    std::printf("| %s (seed %u, scale %g, %lldx%lldx%lld) | %lld | %.2f / %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | "
                "%.2f / %.2f | %.1f%% / %.1f%% | %zu/%zu | %zu/%zu | %.2f |\n",
                kind.c_str(), o.seed, o.scale, static_cast<long long>(g.dims[0]), static_cast<long long>(g.dims[1]),
                static_cast<long long>(g.dims[2]), static_cast<long long>(region.size()), voxel_mm.mean, voxel_mm.max,
                voxel_mm.p95, voxel_vox.mean, voxel_vox.max, flight_mm.mean, flight_mm.max, flight_vox.mean,
                flight_vox.max, 100 * j["coverage_all"].get<double>(), 100 * j["coverage_main"].get<double>(), matched,
                p.truth.tips_mm.size(), matched, ends.size(), seconds);
    std::fflush(stdout);
  }
  return 0;
}
