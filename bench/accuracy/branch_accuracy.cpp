// skelnav-branch-accuracy: the skeleton's branches against the truth tips of hard
// phantoms (issue 25: "0 branches on colons"; "every tip on tree phantoms with wall noise,
// bulges and side pockets up to one radius deep, 2-4 levels: recall 1.0, precision >= 0.95").
//
// For each case of a fixed matrix -- tree phantoms (scale 1) at levels 2, 3, 4, seeds 0-2,
// each plain / wall noise 0.15 / bulges / side pockets 0.5 and 1.0 radius deep / all
// together; colon phantoms (scale 0.5, fold depth 0.6) plain / with pockets / bulges / both,
// seeds 0-1 -- build the phantom, take its analytic lumen as the region, DFB, and run
// skeletonize with the DEFAULT options except the source (the truth's source voxel); no
// levels unless --levels N. Ends (E and every branch tip) are scored against the truth tips
// with score_tips (tip_scores.hpp: one-to-one, within tip radius + 2 largest spacings); a
// false tip "in a pocket" lies within a truth pocket's radius + 2 spacings of its centre.
// Output: a Markdown table on stdout, a summary per variant, --json FILE with every case
// (and its false tips -- position, nearest truth axis point and pocket -- and missed tips).
//
// Sections: options · cases · one case · main.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skelnav/core/error.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/tip_scores.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace {

using namespace skelnav;

// --- options -----------------------------------------------------------------------
struct Options {
  std::optional<int> levels;  // SkeletonOptions::levels; the default when absent
  std::optional<double> salience;  // SkeletonOptions::min_branch_salience; the default when absent
  std::string json;
  std::string filter;         // only cases whose name contains this
  int threads = 0;
  double tree_scale = 1.0, colon_scale = 0.5;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    const auto value = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "skelnav-branch-accuracy: %s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (k == "--levels") o.levels = std::stoi(value());
    else if (k == "--salience") o.salience = std::stod(value());
    else if (k == "--json") o.json = value();
    else if (k == "--filter") o.filter = value();
    else if (k == "--threads") o.threads = std::stoi(value());
    else if (k == "--tree-scale") o.tree_scale = std::stod(value());
    else if (k == "--colon-scale") o.colon_scale = std::stod(value());
    else {
      std::fprintf(stderr,
                   "usage: skelnav-branch-accuracy [--levels N] [--json FILE] [--filter TEXT] [--threads N] "
                   "[--tree-scale S] [--colon-scale S]\n");
      std::exit(k == "--help" || k == "-h" ? 0 : 2);
    }
  }
  return o;
}

// --- cases -----------------------------------------------------------------------------
struct Case {
  std::string name, variant;
  bool colon = false;
  TreePhantomOptions tree;
  ColonPhantomOptions colon_options;
};

std::vector<Case> cases(const Options& o) {
  std::vector<Case> out;
  struct TreeVariant {
    const char* name;
    double noise;
    int bulges, pockets;
    double depth;
  };
  constexpr TreeVariant kTree[] = {{"plain", 0, 0, 0, 0.5},          {"noise 0.15", 0.15, 0, 0, 0.5},
                                   {"bulges 2", 0, 2, 0, 0.5},        {"pockets 3 x 0.5r", 0, 0, 3, 0.5},
                                   {"pockets 3 x 1.0r", 0, 0, 3, 1.0}, {"all", 0.15, 2, 3, 1.0}};
  for (int levels = 2; levels <= 4; ++levels)
    for (uint32_t seed = 0; seed < 3; ++seed)
      for (const TreeVariant& v : kTree) {
        Case c;
        c.variant = std::string("tree ") + v.name;
        c.name = "tree L" + std::to_string(levels) + " s" + std::to_string(seed) + " " + v.name;
        c.tree = {.seed = seed, .scale = o.tree_scale, .levels = levels, .wall_noise = v.noise, .bulges = v.bulges,
                  .bulge_amplitude = 0.4, .side_pockets = v.pockets, .pocket_depth = v.depth};
        out.push_back(c);
      }
  struct ColonVariant {
    const char* name;
    int pockets, bulges;
  };
  constexpr ColonVariant kColon[] = {{"folds 0.6", 0, 0},
                                     {"folds 0.6 + pockets 12 x 1.0r", 12, 0},
                                     {"folds 0.6 + bulges 8", 0, 8},
                                     {"folds 0.6 + pockets + bulges", 12, 8}};
  for (uint32_t seed = 0; seed < 2; ++seed)
    for (const ColonVariant& v : kColon) {
      Case c;
      c.colon = true;
      c.variant = std::string("colon ") + v.name;
      c.name = "colon s" + std::to_string(seed) + " " + v.name;
      c.colon_options = {.seed = seed, .scale = o.colon_scale, .fold_depth = 0.6, .pockets = v.pockets,
                         .pocket_depth = 1.0, .bulges = v.bulges, .bulge_amplitude = 0.4};
      out.push_back(c);
    }
  if (!o.filter.empty()) {
    std::erase_if(out, [&](const Case& c) { return c.name.find(o.filter) == std::string::npos; });
  }
  return out;
}

// --- one case --------------------------------------------------------------------------

struct Result {
  int64_t region_voxels = 0, truth_tips = 0, pockets = 0, branches = 0, false_tips = 0, false_in_pockets = 0;
  TipScores scores;
  double seconds = 0;
  nlohmann::json json;
};

nlohmann::json point(const Vec3& p) { return {p.x, p.y, p.z}; }

// Where an end lies against the truth, for debugging a false tip: its nearest truth axis
// point (curve, arc length, distance, radius there) and the distance to the nearest pocket.
nlohmann::json where(const PhantomTruth& truth, const Vec3& p) {
  double best = 1e300, s_best = 0, r_best = 0, s = 0;
  int64_t curve = -1;
  for (size_t c = 0; c < truth.curves.size(); ++c) {
    const PhantomCurve& k = truth.curves[c];
    s = 0;
    for (size_t i = 0; i < k.points_mm.size(); ++i) {
      if (i) s += distance(k.points_mm[i - 1], k.points_mm[i]);
      const double d = distance(p, k.points_mm[i]);
      if (d < best) best = d, s_best = s, r_best = k.radius_mm[i], curve = static_cast<int64_t>(c);
    }
  }
  double pocket = 1e300;
  for (const Vec3& q : truth.pockets_mm) pocket = std::min(pocket, distance(p, q));
  nlohmann::json j = {{"nearest_curve", curve}, {"curve_level", curve >= 0 ? truth.curves[static_cast<size_t>(curve)].level : -1},
                      {"s_mm", s_best}, {"curve_length_mm", curve >= 0 ? truth.curves[static_cast<size_t>(curve)].length_mm() : 0.0},
                      {"axis_distance_mm", best}, {"radius_there_mm", r_best}};
  if (!truth.pockets_mm.empty()) j["nearest_pocket_mm"] = pocket;
  return j;
}

Result run_case(const Case& c, const Options& o, const RunContext& ctx) {
  const Phantom p = c.colon ? make_colon_phantom(c.colon_options, ctx) : make_tree_phantom(c.tree, ctx);
  const Geometry& g = p.ct.geometry;
  const double max_spacing = std::max({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
  const auto t0 = std::chrono::steady_clock::now();
  const Region region = Region::from_mask(p.lumen);
  const std::vector<float> dfb = distance_from_boundary_mm(region, ctx);
  SkeletonOptions so;
  so.source = region_voxel_near(region, p.truth.source_mm);
  if (o.levels) so.levels = *o.levels;
  if (o.salience) so.min_branch_salience = *o.salience;
  const Skeleton sk = skeletonize(region, dfb, so, ctx);
  Result r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<Vec3> ends;  // E and the branch tips (the centerline runs E -> S), but not the ends of a loop's cut
  for (size_t i = 0; i < sk.paths.size(); ++i)
    if (!sk.end_is_linked(i)) ends.push_back(sk.paths[i].xyz_mm.front());
  r.scores = score_tips(ends, p.truth.tips_mm, truth_tip_radii_mm(p.truth), max_spacing);
  r.region_voxels = region.size();
  r.truth_tips = static_cast<int64_t>(p.truth.tips_mm.size());
  r.pockets = static_cast<int64_t>(p.truth.pockets_mm.size());
  r.branches = static_cast<int64_t>(sk.paths.size()) - 1;
  r.false_tips = static_cast<int64_t>(r.scores.unmatched_ends.size());
  nlohmann::json false_tips = nlohmann::json::array(), missed = nlohmann::json::array();
  for (const int64_t e : r.scores.unmatched_ends) {
    const int64_t pocket = pocket_near(p.truth, ends[static_cast<size_t>(e)], max_spacing);
    r.false_in_pockets += pocket >= 0;
    const int level = e == 0 ? 0 : sk.paths[static_cast<size_t>(e)].level;
    false_tips.push_back({{"end", e}, {"path_level", level}, {"xyz_mm", point(ends[static_cast<size_t>(e)])},
                          {"pocket", pocket >= 0 ? nlohmann::json(pocket) : nlohmann::json(nullptr)},
                          {"truth", where(p.truth, ends[static_cast<size_t>(e)])}});
  }
  for (const int64_t t : r.scores.unmatched_truth) {
    missed.push_back({{"tip", t}, {"xyz_mm", point(p.truth.tips_mm[static_cast<size_t>(t)])},
                      {"curve_level", p.truth.curves[static_cast<size_t>(t)].level}});
  }
  r.json = {{"case", c.name},
            {"variant", c.variant},
            {"kind", p.kind},
            {"seed", p.seed},
            {"scale", p.scale},
            {"dims", {g.dims[0], g.dims[1], g.dims[2]}},
            {"spacing_mm", {g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z}},
            {"region_voxels", r.region_voxels},
            {"truth_tips", r.truth_tips},
            {"truth_pockets", r.pockets},
            {"skeleton_branches", r.branches},
            {"skeleton_levels", so.levels},
            {"matched", r.scores.matched},
            {"recall", r.scores.recall},
            {"precision", r.scores.precision},
            {"false_tips", false_tips},
            {"false_tips_in_pockets", r.false_in_pockets},
            {"missed_tips", missed},
            {"skeleton_seconds", r.seconds}};
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  RunContext ctx;
  ctx.threads = o.threads;
  const auto start = std::chrono::steady_clock::now();
  try {
    std::printf("| case | region voxels | truth tips | pockets | skeleton branches | matched | recall | precision | "
                "false tips (in pockets) | time (s) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    nlohmann::json all = nlohmann::json::array();
    struct Summary {
      int cases = 0, perfect_recall = 0, precision_ok = 0;
      double min_recall = 1, min_precision = 1;
      int64_t false_tips = 0, in_pockets = 0;
    };
    std::map<std::string, Summary> summary;
    std::vector<std::string> order;
    for (const Case& c : cases(o)) {
      const Result r = run_case(c, o, ctx);
      std::printf("| %s | %lld | %lld | %lld | %lld | %lld | %.2f | %.2f | %lld (%lld) | %.2f |\n", c.name.c_str(),
                  static_cast<long long>(r.region_voxels), static_cast<long long>(r.truth_tips),
                  static_cast<long long>(r.pockets), static_cast<long long>(r.branches),
                  static_cast<long long>(r.scores.matched), r.scores.recall, r.scores.precision,
                  static_cast<long long>(r.false_tips), static_cast<long long>(r.false_in_pockets), r.seconds);
      std::fflush(stdout);
      if (!summary.count(c.variant)) order.push_back(c.variant);
      Summary& s = summary[c.variant];
      ++s.cases;
      s.perfect_recall += r.scores.recall >= 1;
      s.precision_ok += r.scores.precision >= 0.95;
      s.min_recall = std::min(s.min_recall, r.scores.recall);
      s.min_precision = std::min(s.min_precision, r.scores.precision);
      s.false_tips += r.false_tips;
      s.in_pockets += r.false_in_pockets;
      all.push_back(r.json);
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("\n| variant | cases | recall 1.0 | precision >= 0.95 | min recall | min precision | false tips (in "
                "pockets) |\n|---|---|---|---|---|---|---|\n");
    for (const std::string& v : order) {
      const Summary& s = summary[v];
      std::printf("| %s | %d | %d | %d | %.2f | %.2f | %lld (%lld) |\n", v.c_str(), s.cases, s.perfect_recall,
                  s.precision_ok, s.min_recall, s.min_precision, static_cast<long long>(s.false_tips),
                  static_cast<long long>(s.in_pockets));
    }
    std::printf("\nskeleton levels: %s; total %.1f s\n",
                o.levels ? std::to_string(*o.levels).c_str() : "default", total);
    if (!o.json.empty()) {
      nlohmann::json doc = {{"format", "skelnav-branch-accuracy"},
                            {"levels", o.levels ? nlohmann::json(*o.levels) : nlohmann::json("default")},
                            {"tip_tolerance", "truth tip radius + 2 * largest spacing"},
                            {"pocket_tolerance", "pocket radius + 2 * largest spacing"},
                            {"total_seconds", total},
                            {"cases", all}};
      std::ofstream(o.json) << doc.dump(2) << "\n";
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "skelnav-branch-accuracy: %s\n", e.what());
    return 2;
  }
  return 0;
}
