// skelnav-centerline-offsets: how close the voxel centerline and the flight path keep to
// the analytic axis of bent-tube phantoms (bends of 1.5-5 tube radii, thick slices,
// haustral folds, a radius changing 3x), for every edge cost (issue 25, item 1; the
// table in docs/accuracy.md).
//
// For each case and cost: the phantom's lumen is the region; DFB; the MCS tree and the
// centerline with S and E at the truth's ends (so only the cost is compared), then
//   floor     the mean distance to the axis of the voxel centres the axis passes through
//             (the axis rounded to the grid, the best a voxel path can do), mm;
//   mean      the voxel centerline's mean distance to the axis, mm (and / floor);
//   within    the fraction of axis points within 2 x the largest spacing of the path;
//   flight    the flight path's mean and 95th percentile distance to the axis (mm);
//   ends      with S and E left to the library (automatic source, farthest end): the larger
//             distance of the two from the truth's ends, and the flight path's p95 then;
//   tree s    wall time of build_mcs_tree.
// Points within (end radius + one voxel) of either end are left out of "mean" and
// "within" (the caps); the flight path's p95 is over every point, ends included.
// Output: a Markdown table on stdout; --json FILE writes every number.
//
// Sections: cases · metrics · main.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/phantom/axis_offsets.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/skeleton/flight_path.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace {

using namespace skelnav;  // a program file, not a header

// --- cases --------------------------------------------------------------------------------
struct Case {
  std::string name;
  BentTubePhantomOptions options;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (double ratio : {1.5, 2.0, 3.0, 5.0}) {
    BentTubePhantomOptions o;
    o.radius_mm = 7;
    o.radius_ratio = 12.0 / 7.0;
    o.bend_ratio = ratio;
    o.spacing_mm = {0.7, 0.7, 1.6};
    out.push_back({"bends " + std::to_string(ratio).substr(0, 3) + "r, r 7-12 mm, 0.7x0.7x1.6", o});
  }
  {
    BentTubePhantomOptions o;
    o.radius_mm = 10;
    o.bend_ratio = 2;
    o.fold_depth = 0.35;
    o.spacing_mm = {0.7, 0.7, 1.0};
    out.push_back({"haustral folds, r 10 mm, bends 2r, 0.7x0.7x1.0", o});
  }
  {
    BentTubePhantomOptions o;
    o.radius_mm = 4;
    o.radius_ratio = 3;
    o.bend_ratio = 2.5;
    o.spacing_mm = {0.7, 0.7, 2.0};
    out.push_back({"radius 4-12 mm (3x), bends 2.5r, 0.7x0.7x2.0", o});
  }
  {
    BentTubePhantomOptions o;
    o.radius_mm = 9;
    o.bend_ratio = 3;
    o.spacing_mm = {0.8, 0.8, 0.8};
    o.seed = 3;
    out.push_back({"isotropic 0.8 mm, r 9 mm, bends 3r", o});
  }
  {
    BentTubePhantomOptions o;
    o.radius_mm = 8;
    o.radius_ratio = 1.5;
    o.bend_ratio = 2;
    o.spacing_mm = {0.7, 0.7, 1.6};
    o.flat_ends = true;
    o.seed = 5;
    out.push_back({"flat ends, r 8-12 mm, bends 2r, 0.7x0.7x1.6", o});
  }
  return out;
}

// --- helpers ------------------------------------------------------------------------------
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}


// Median wall time of build_mcs_tree per cost on the paper-scale colon phantom (seed 0,
// scale 1: 2.8M lumen voxels), the costs alternating run by run so load drifts hit all alike.
void time_colon_trees(const std::vector<EdgeCost>& costs, int runs) {
  const Phantom ph = make_colon_phantom();
  const Region region = Region::from_mask(ph.lumen);
  const std::vector<float> dfb = distance_from_boundary_mm(region);
  const int64_t source = region_voxel_near(region, ph.truth.source_mm);
  std::vector<std::vector<double>> seconds(costs.size());
  for (int r = 0; r < runs; ++r)
    for (size_t c = 0; c < costs.size(); ++c) {
      const auto t0 = std::chrono::steady_clock::now();
      const McsTree tree = build_mcs_tree(region, dfb, source, costs[c]);
      seconds[c].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  std::printf("| cost | colon tree median (s), %d runs, %lld voxels |\n|---|---|\n", runs,
              static_cast<long long>(region.size()));
  for (size_t c = 0; c < costs.size(); ++c)
    std::printf("| %s | %.3f |\n", to_string(costs[c]).c_str(), percentile(seconds[c], 0.5));
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  int colon_runs = 0;
  std::vector<EdgeCost> costs = all_edge_costs();
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    if (k == "--json" && a + 1 < argc) json_path = argv[++a];
    else if (k == "--colon-timing" && a + 1 < argc) colon_runs = std::stoi(argv[++a]);
    else if (k == "--costs" && a + 1 < argc) {
      costs.clear();
      std::string list = argv[++a];
      for (size_t p = 0; p <= list.size();) {
        const size_t q = std::min(list.find(',', p), list.size());
        if (q > p) {
          const auto c = parse_edge_cost(list.substr(p, q - p));
          if (!c) return std::fprintf(stderr, "unknown cost %s\n", list.substr(p, q - p).c_str()), 2;
          costs.push_back(*c);
        }
        p = q + 1;
      }
    } else {
      std::fprintf(stderr, "usage: skelnav-centerline-offsets [--costs a,b,...] [--json FILE] [--colon-timing RUNS]\n");
      return k == "--help" ? 0 : 2;
    }
  }
  if (colon_runs > 0) {
    time_colon_trees(costs, colon_runs);
    return 0;
  }
  nlohmann::json report = nlohmann::json::array();
  std::printf("| case | region voxels | cost | floor (mm) | centerline mean (mm) | mean / floor | axis within 2x "
              "spacing | flight mean / p95 (mm) | automatic S, E: worse end's error / flight p95 (mm) | tree (s) |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases()) {
    const Phantom ph = make_bent_tube_phantom(c.options);
    const Geometry& g = ph.ct.geometry;
    const PhantomCurve& truth = ph.truth.curves[0];
    const double max_spacing = std::max({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
    const double trim = std::max(truth.radius_mm.front(), truth.radius_mm.back()) + max_spacing;
    const Region region = Region::from_mask(ph.lumen);
    const std::vector<float> dfb = distance_from_boundary_mm(region);
    for (EdgeCost cost : costs) {
      SkeletonOptions so;
      so.source = region_voxel_near(region, ph.truth.source_mm);
      so.end = region_voxel_near(region, ph.truth.end_mm);
      so.levels = 0;
      so.edge_cost = cost;
      const auto t0 = std::chrono::steady_clock::now();
      const McsTree tree = build_mcs_tree(region, dfb, *so.source, cost);
      const double tree_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const SkeletonPath path = skeletonize_with_tree(region, dfb, tree, so).centerline();
      const AxisScores voxel = score_against_axis(path.xyz_mm, truth, g, trim, 2 * max_spacing);
      const AxisScores flight =
          score_against_axis(make_flight_path(path, region, dfb).points_mm, truth, g, trim, 2 * max_spacing);
      // The same with S and E chosen by the library (automatic source, farthest end): where
      // they lie against the truth's ends (either way round), and the flight path's p95.
      SkeletonOptions automatic;
      automatic.levels = 0;
      automatic.edge_cost = cost;
      const Skeleton ska = skeletonize(region, dfb, automatic);
      const Vec3 s_mm = g.index_to_mm(to_vec3(ska.source_ijk)), e_mm = g.index_to_mm(to_vec3(ska.end_ijk));
      const Vec3 front = truth.points_mm.front(), back = truth.points_mm.back();
      const double end_error = std::min(std::max(distance(s_mm, front), distance(e_mm, back)),
                                        std::max(distance(s_mm, back), distance(e_mm, front)));
      const AxisScores flight_a =
          score_against_axis(make_flight_path(ska.centerline(), region, dfb).points_mm, truth, g, trim, 2 * max_spacing);
      const double m = voxel.mean_mm, floor_mm = voxel.floor_mm, within = voxel.axis_near;
      std::printf("| %s | %lld | %s | %.3f | %.3f | %.2f | %.1f%% | %.3f / %.2f | %.2f / %.2f | %.3f |\n",
                  c.name.c_str(), static_cast<long long>(region.size()), to_string(cost).c_str(), floor_mm, m,
                  m / floor_mm, 100 * within, flight.mean_mm, flight.p95_mm, end_error, flight_a.p95_mm, tree_s);
      std::fflush(stdout);
      report.push_back({{"case", c.name}, {"cost", to_string(cost)}, {"region_voxels", region.size()},
                        {"floor_mm", floor_mm}, {"centerline_mean_mm", m}, {"mean_over_floor", m / floor_mm},
                        {"axis_within_2_spacings", within}, {"flight_mean_mm", flight.mean_mm},
                        {"flight_p95_mm", flight.p95_mm}, {"automatic_end_error_mm", end_error},
                        {"automatic_flight_p95_mm", flight_a.p95_mm}, {"tree_s", tree_s}});
    }
  }
  if (!json_path.empty()) std::ofstream(json_path) << report.dump(1) << "\n";
  return 0;
}
