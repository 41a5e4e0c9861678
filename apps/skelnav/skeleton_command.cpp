// skelnav skeleton INPUT [region options] [--source ..] [--end ..] [--min-branch-length MM]
//   [--levels N] -o OUT.skel.json [--vtk ..] [--swc ..] [--markups ..] [--csv ..] [--preview ..]
//   [--save-dfb ..] [--save-dfs ..]
// The paper's §2 on a scan: region -> DFB -> MCS tree -> centerline + branches, then
// the outputs, with a summary of sizes, lengths, time and memory per stage.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_common.hpp"
#include "region_options.hpp"
#include "skeleton_source.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/png_io.hpp"
#include "skelnav/io/region_field_io.hpp"
#include "skelnav/io/skeleton_exports.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/render/skeleton_preview.hpp"
#include "skelnav/skeleton/path_length.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "subcommands.hpp"

namespace skelnav::cli {
namespace {

constexpr int kMaxLevels = kAllLevels;  // --levels

struct SkeletonCommandOptions {
  std::string input;
  RegionOptions region;
  std::string source_ijk, source_mm, end_ijk, end_mm;
  std::string source_side;  // empty: not given (farthest)
  std::string edge_cost = to_string(EdgeCost::kInverseDfbSquared);
  double min_branch_length_mm = 0;
  double min_branch_salience = SkeletonOptions{}.min_branch_salience;
  double tip_clearance_ratio = SkeletonOptions{}.tip_clearance_ratio;
  int levels = SkeletonOptions{}.levels;
  std::string output, vtk, swc, markups, csv, preview, save_dfb, save_dfs;
  CommonOptions common;
};

using Clock = std::chrono::steady_clock;
// Voxels this many times longer along one axis than another get the edge-cost note.
constexpr double kAnisotropyNote = 1.5;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string format(const char* fmt, double a) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, fmt, a);
  return buffer;
}

std::string ijk_text(const Index3& v) {
  return "(" + std::to_string(v[0]) + "," + std::to_string(v[1]) + "," + std::to_string(v[2]) + ")";
}

// Region index of a voxel given by --X (ijk) or --X-mm; -1 when neither is given.
int64_t voxel_option(const Region& region, const std::string& ijk_text_value, const std::string& mm_text,
                     const std::string& name) {
  if (ijk_text_value.empty() && mm_text.empty()) return -1;
  if (!ijk_text_value.empty() && !mm_text.empty())
    throw InputError("give either --" + name + " or --" + name + "-mm, not both");
  Index3 ijk{};
  std::string given;
  if (!ijk_text_value.empty()) {
    const Vec3 v = parse_triple(ijk_text_value, "--" + name);
    ijk = {std::llround(v.x), std::llround(v.y), std::llround(v.z)};
    given = "--" + name + " " + ijk_text_value;
  } else {
    const Vec3 v = region.scan_geometry().mm_to_index(parse_triple(mm_text, "--" + name + "-mm"));
    ijk = {std::llround(v.x), std::llround(v.y), std::llround(v.z)};
    given = "--" + name + "-mm " + mm_text + " (voxel " + ijk_text(ijk) + ")";
  }
  const Geometry& g = region.scan_geometry();
  if (!g.contains(ijk)) {
    throw InputError(given + " lies outside the volume (" + std::to_string(g.dims[0]) + "x" + std::to_string(g.dims[1]) +
                     "x" + std::to_string(g.dims[2]) + " voxels); give a voxel inside the navigable region");
  }
  const int64_t r = region.region_index_scan_ijk(ijk);
  if (r < 0) {
    throw InputError(given + " lies outside the navigable region; pick a voxel inside it (`skelnav region` writes the "
                     "region as a mask to check), or omit --" + name + " to choose it automatically");
  }
  return r;
}

// "out.skel.json" -> "out.c2.skel.json" for the n-th component (n >= 2).
std::string component_path(const std::string& path, size_t n) {
  if (path.empty() || n < 2) return path;
  const std::string ext = full_extension(path);
  return path.substr(0, path.size() - ext.size()) + ".c" + std::to_string(n) + ext;
}

void skeletonize_component(const SkeletonCommandOptions& o, const Region& region, size_t component,
                           const RunContext& ctx, double read_s, const std::string& airway_window) {
  auto out = [&](const std::string& p) { return component_path(p, component); };
  std::map<std::string, double> stage_mb;

  auto t0 = Clock::now();
  const std::vector<float> dfb = distance_from_boundary_mm(region, ctx);
  const double dfb_s = seconds_since(t0);
  stage_mb["dfb"] = peak_memory_mb();

  SkeletonOptions options;
  const int64_t source = voxel_option(region, o.source_ijk, o.source_mm, "source");
  const int64_t end = voxel_option(region, o.end_ijk, o.end_mm, "end");
  if (source >= 0 && source == end)
    throw InputError("--source and --end name the same voxel " + ijk_text(region.scan_ijk_of(end)) +
                     "; give two different voxels, or omit --end to take the voxel farthest from the source");
  if (source >= 0) options.source = source;
  if (end >= 0) options.end = end;
  options.source_side = parse_source_side(o.source_side);
  options.edge_cost = *parse_edge_cost(o.edge_cost);  // (checked by CLI11 against the known names)
  options.min_branch_length_mm = o.min_branch_length_mm;
  options.tip_clearance_ratio = o.tip_clearance_ratio;
  options.min_branch_salience = o.min_branch_salience;
  options.levels = o.levels;

  McsTree tree;  // for --save-dfs, and for the look one level deeper below
  Skeleton skeleton = skeletonize(region, dfb, options, ctx, &tree);
  stage_mb["skeleton"] = peak_memory_mb();
  // Whether the tree goes deeper than --levels: a structure whose branches hang off branches
  // (the upper ribs of a rib cage, off the spine above the centerline's exit) needs more
  // levels than the default, and nothing else would tell. One more level is O(N) on the tree.
  int deeper_branches = 0;
  if (!o.common.quiet && options.levels > 0 && options.levels < kMaxLevels &&
      skeleton.max_level() == options.levels) {
    SkeletonOptions one_more = options;
    one_more.levels = options.levels + 1;
    deeper_branches = skeletonize_with_tree(region, dfb, tree, one_more, ctx).branch_count(options.levels + 1);
  }
  if (o.save_dfs.empty()) tree = McsTree{};
  if (skeleton.centerline().ijk.size() < 2 && end >= 0)
    throw InputError("--end " + ijk_text(region.scan_ijk_of(end)) + " is not connected to the source inside the region");
  skeleton.timings_s["read_and_region"] = read_s;
  skeleton.timings_s["edt"] = dfb_s;
  skeleton.options["input"] = nlohmann::json(o.input).dump();
  skeleton.options["region"] = region_options_json(o.region, airway_window);
  if (o.region.all_components) skeleton.options["component"] = std::to_string(component);
  skeleton.options["min_branch_length_mm"] = std::to_string(o.min_branch_length_mm);

  t0 = Clock::now();
  // Every output staged, then published together: all or none (io/output_stage.hpp).
  OutputStage outputs(o.common.force);
  auto staged = [&](const std::string& p) { return outputs.stage(out(p)); };
  write_skeleton_json(skeleton, staged(o.output));
  if (!o.vtk.empty()) write_skeleton_vtk(skeleton, staged(o.vtk));
  if (!o.swc.empty()) write_skeleton_swc(skeleton, staged(o.swc));
  if (!o.markups.empty()) write_skeleton_markups(skeleton, staged(o.markups));
  if (!o.csv.empty()) write_skeleton_csv(skeleton, staged(o.csv));
  if (!o.preview.empty()) {
    const Image image = render_skeleton_preview(region, dfb, skeleton);
    write_png_rgba8(staged(o.preview), image.width, image.height, image.rgba);
  }
  // (A .nrrd slab by slab: the fields never exist on the scan's grid as a whole.)
  if (!o.save_dfb.empty()) write_region_field(region, dfb, 0.0f, staged(o.save_dfb));
  if (!o.save_dfs.empty()) write_region_field(region, tree.dfs_mm, -1.0f, staged(o.save_dfs));
  outputs.publish();
  const double write_s = seconds_since(t0);
  stage_mb["write"] = peak_memory_mb();  // scan-sized fields (--save-dfb/dfs) and exports

  if (o.common.quiet) return;
  const SkeletonPath& main = skeleton.centerline();
  std::ostringstream s;
  s << "region " << component << ": " << region.size() << " region voxels ("
    << format("%.1f", static_cast<double>(region.size()) * region.scan_geometry().spacing_mm.x *
                          region.scan_geometry().spacing_mm.y * region.scan_geometry().spacing_mm.z / 1000.0)
    << " ml), box " << region.box_dims()[0] << "x" << region.box_dims()[1] << "x" << region.box_dims()[2] << "\n";
  s << "  source S " << ijk_text(skeleton.source_ijk) << ", end E " << ijk_text(skeleton.end_ijk) << "\n";
  // The length of the curve the voxels follow; the DFS (the paper's, as every file stores it) and
  // the sum of the voxel steps count the staircase too (path_length.hpp).
  s << "  centerline: " << main.ijk.size() << " voxels, " << format("%.1f", smoothed_length_mm(main)) << " mm long ("
    << format("%.1f", main.length_mm()) << " mm along the voxel steps), DFS at E "
    << format("%.1f", main.dfs_mm.front()) << " mm, radius " << format("%.2f", *std::min_element(main.radius_mm.begin(), main.radius_mm.end()))
    << ".." << format("%.2f", *std::max_element(main.radius_mm.begin(), main.radius_mm.end())) << " mm\n";
  s << "  branches:";
  if (options.levels == 0) {
    s << " not searched (--levels 0)\n";
  } else {
    if (skeleton.max_level() == 0) s << " none";
    for (int level = 1; level <= skeleton.max_level(); ++level) s << " level " << level << ": " << skeleton.branch_count(level);
    if (options.min_branch_length_mm > 0)
      s << " (longer than " << format("%g", options.min_branch_length_mm) << " mm)\n";
    else
      s << " (tips standing out of their parent's lumen by more than " << format("%g", options.min_branch_salience)
        << " x their radius)\n";
  }
  if (!skeleton.links.empty())
    s << "  loops: " << count_text(static_cast<int>(skeleton.links.size()), "link", "links")
      << " where the spanning tree cut a loop of the region (paths that meet through the lumen)\n";
  if (deeper_branches > 0)
    s << "  note: --levels " << options.levels + 1 << " would find " << count_text(deeper_branches, "more branch", "more branches")
      << ", off the deepest ones found; raise --levels to follow the tree further\n";
  // The paper's cost counts voxels entered, whatever their size: on thick slices the tree runs
  // along them and grows stubs to the rims of flat ends (a straight tube at 0.7 x 0.7 x 2.5 mm
  // got 13 branches, none with length-over-dfb).
  const Vec3& spacing = region.scan_geometry().spacing_mm;
  const double anisotropy = std::max({spacing.x, spacing.y, spacing.z}) / std::min({spacing.x, spacing.y, spacing.z});
  if (options.edge_cost == EdgeCost::kInverseDfb && anisotropy >= kAnisotropyNote && skeleton.max_level() > 0)
    s << "  note: the voxels are " << format("%.1f", anisotropy) << "x longer along one axis than another; the paper's "
      << "cost (1/DFB per voxel entered) favours the long steps and can grow spurious branches at flat ends: "
      << "--edge-cost length-over-dfb weighs each step by its length (or resample to near-isotropic voxels)\n";
  s << "  time (s): read+region " << format("%.3f", read_s) << ", dfb " << format("%.3f", dfb_s) << ", tree "
    << format("%.3f", skeleton.timings_s["mcs"]) << ", centerline " << format("%.4f", skeleton.timings_s["centerline"])
    << ", branches " << format("%.4f", skeleton.timings_s["branches"]) << ", links "
    << format("%.4f", skeleton.timings_s["links"]) << ", write " << format("%.3f", write_s) << "\n";
  s << "  peak memory (MB): after dfb " << format("%.0f", stage_mb["dfb"]) << ", after skeleton "
    << format("%.0f", stage_mb["skeleton"]) << ", after write " << format("%.0f", stage_mb["write"]) << "\n";
  s << "  wrote " << out(o.output);
  for (const std::string* p : {&o.vtk, &o.swc, &o.markups, &o.csv, &o.preview, &o.save_dfb, &o.save_dfs})
    if (!p->empty()) s << ", " << out(*p);
  std::printf("%s\n", s.str().c_str());
}

void run_skeleton(const SkeletonCommandOptions& o) {
  if (full_extension(o.output) != ".json" && full_extension(o.output) != ".skel.json")
    throw InputError("-o " + o.output + ": the skeleton is JSON; give a name ending in .skel.json");
  for (const std::string* p : {&o.save_dfb, &o.save_dfs})
    if (!p->empty()) check_writable_volume_path(*p);
  require_extension(o.vtk, "--vtk", ".vtk", "it is written as VTK legacy polydata");
  require_extension(o.swc, "--swc", ".swc", "it is written as SWC");
  require_extension(o.markups, "--markups", ".mrk.json", "3D Slicer reads markups from .mrk.json files");
  require_extension(o.csv, "--csv", ".csv", "it is written as CSV");
  require_extension(o.preview, "--preview", ".png", "the preview is a PNG image");
  const std::vector<std::string> outputs{o.output, o.vtk, o.swc, o.markups, o.csv, o.preview, o.save_dfb, o.save_dfs};
  check_outputs(outputs, o.common, {o.input, o.region.mask_path});

  if ((!o.source_ijk.empty() || !o.source_mm.empty()) && !o.source_side.empty())
    throw InputError("--source-side chooses the source when none is given, but --source" +
                     (o.source_ijk.empty() ? "-mm " + o.source_mm : " " + o.source_ijk) +
                     " gives one: drop one of them");

  const RunContext ctx = make_run_context(o.common);
  const auto t0 = Clock::now();
  LoadedScan loaded = load_scan_and_region(o.input, o.region, ctx, ScanNeed::grid_only);
  const double read_s = seconds_since(t0);
  say(o.common, loaded.description);
  const bool voxel_given = !(o.source_ijk + o.source_mm + o.end_ijk + o.end_mm).empty();
  if (voxel_given && !loaded.more_regions.empty())
    throw InputError("--source/--end name voxels of one component, but --all-components selected " +
                     std::to_string(1 + loaded.more_regions.size()) +
                     "; drop --all-components, or run once per component without --source/--end");
  // Outputs of further components (--all-components) must be free too.
  for (size_t n = 2; n <= 1 + loaded.more_regions.size(); ++n) {
    std::vector<std::string> more;
    for (const std::string& p : outputs) more.push_back(component_path(p, n));
    check_outputs(more, o.common, {o.input, o.region.mask_path});
  }
  skeletonize_component(o, loaded.region, 1, ctx, read_s, loaded.airway_window);
  for (size_t n = 0; n < loaded.more_regions.size(); ++n)
    skeletonize_component(o, loaded.more_regions[n], n + 2, ctx, 0, loaded.airway_window);
}

}  // namespace

void add_skeleton_command(CLI::App& app) {
  auto o = std::make_shared<SkeletonCommandOptions>();
  CLI::App* sub = app.add_subcommand("skeleton", "Centerline and branches of the navigable region (paper §2)");
  sub->add_option("input", o->input, "Scan: DICOM folder, .nii/.nii.gz, .nrrd/.nhdr, .mha/.mhd")->required();
  add_region_options(*sub, o->region);
  sub->add_option("--source", o->source_ijk, "Source S as voxel X,Y,Z (default: automatic, see --source-side)");
  sub->add_option("--source-mm", o->source_mm, "Source S as a physical point X,Y,Z (LPS mm)");
  sub->add_option("--end", o->end_ijk, "End E as voxel X,Y,Z (default: the voxel of largest DFS)");
  sub->add_option("--end-mm", o->end_mm, "End E as a physical point X,Y,Z (LPS mm)");
  sub->add_option("--source-side", o->source_side,
                  "Automatic source: 'farthest' (an end of a two-sweep farthest-point search), 'lowest-slice' or "
                  "'highest-slice' (the centre of the region's most inferior/superior slice: the rectum, the trachea); "
                  "default farthest")
      ->check(CLI::IsMember(kSourceSideNames));
  sub->add_option("--min-branch-length", o->min_branch_length_mm,
                  "The paper's test: keep a branch when dfs(T) - dfs(B) exceeds this (mm); 0: the salience test "
                  "instead (--min-branch-salience)")
      ->check(non_negative())
      ->capture_default_str();
  sub->add_option("--min-branch-salience", o->min_branch_salience,
                  "Keep a branch when its tip, on its axis, lies out of the inscribed balls of the paths found so "
                  "far by more than this many of its own radii (scale-free; pockets and bulges stay below 1)")
      ->check(non_negative())
      ->capture_default_str();
  sub->add_option("--tip-clearance", o->tip_clearance_ratio,
                  "Also: a branch's farthest voxel must lie farther than this many local radii from every path "
                  "already found (0: off)")
      ->check(non_negative())
      ->capture_default_str();
  sub->add_option("--levels", o->levels,
                  "Branch levels: 0 centerline only, 1 first-level skeleton (paper), N at most N; default: all, to "
                  "the tree's last level")
      ->check(CLI::Range(0, kMaxLevels));
  std::vector<std::string> cost_names;
  for (EdgeCost c : all_edge_costs()) cost_names.push_back(to_string(c));
  sub->add_option("--edge-cost", o->edge_cost,
                  "'inverse-dfb-squared' (1/dfb^2 of the voxel entered: keeps to the axis through bends), "
                  "'inverse-dfb' (the paper: 1/dfb), 'length-over-dfb' or 'length-over-dfb-squared' (edge length / "
                  "dfb or dfb^2: slower); docs/accuracy.md has their offsets")
      ->check(CLI::IsMember(cost_names))
      ->capture_default_str();
  sub->add_option("-o,--output", o->output, "Skeleton file (*.skel.json)")->required();
  sub->add_option("--vtk", o->vtk, "Also write VTK legacy polydata (.vtk) for ParaView");
  sub->add_option("--swc", o->swc, "Also write SWC (.swc)");
  sub->add_option("--markups", o->markups, "Also write 3D Slicer markups curves (.mrk.json)");
  sub->add_option("--csv", o->csv, "Also write one CSV row per path point (.csv)");
  sub->add_option("--preview", o->preview, "Also write three MIP views with the paths drawn (.png)");
  sub->add_option("--save-dfb", o->save_dfb, "Also write the DFB field (mm) on the scan's grid (.nrrd/.nii.gz/.mha)");
  sub->add_option("--save-dfs", o->save_dfs, "Also write the DFS field (mm; -1 outside) on the scan's grid");
  add_common_options(*sub, o->common);
  sub->callback([o]() { run_skeleton(*o); });
}

}  // namespace skelnav::cli
