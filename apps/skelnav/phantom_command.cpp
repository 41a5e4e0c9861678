// skelnav phantom KIND -o VOLUME [--truth TRUTH.json] [--mask LUMEN] [--seed N] [--scale S]
// [--levels N] [--ribs N] [--noise HU] [--ct-type int16|float32]: writes a synthetic CT (HU,
// int16 by default, as a scanner stores it) with its analytic
// ground truth (src/skelnav/phantom/phantom.hpp; docs/phantoms.md). Every output is
// checked before any work and written atomically.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "subcommands.hpp"

namespace skelnav::cli {
namespace {

struct PhantomCommandOptions {
  std::string kind;
  std::string output;
  std::string truth;
  std::string mask;
  uint32_t seed = 0;
  double scale = 1.0;
  int levels = 3;
  int ribs = 24;
  double noise_hu = 20.0;
  std::string ct_type = "int16";  // as a scanner stores HU; "float32" keeps the generator's values
  bool levels_given = false, ribs_given = false;
  CommonOptions common;
};

// The CT as a scanner stores it: whole HU in int16 (rounded half away from zero; the
// phantoms' values lie within -1100..2100 HU, far inside int16's range, clamped regardless).
Volume<int16_t> rounded_hu(const ScalarVolume& ct) {
  Volume<int16_t> out;
  out.geometry = ct.geometry;
  out.voxels.resize(ct.voxels.size());
  for (size_t v = 0; v < ct.voxels.size(); ++v)
    out.voxels[v] = static_cast<int16_t>(std::clamp<long>(std::lround(ct.voxels[v]), -32768, 32767));
  return out;
}

void check_volume_extension(const std::string& path, const char* what) {
  if (path.empty()) return;
  const std::string ext = full_extension(path);
  if (ext != ".nrrd" && ext != ".nhdr" && ext != ".nii" && ext != ".nii.gz" && ext != ".mha" && ext != ".mhd") {
    throw InputError(std::string(what) + " " + path + " has an unsupported extension '" + ext +
                     "'; use .nrrd, .nii.gz, .nii, .mha or .mhd");
  }
}

// The scale must resolve the phantom: a structure narrower than a voxel falls apart on the grid.
// Refused when even the widest is (nothing would be left to navigate); noted for the thinnest.
void check_resolution(const Phantom& p, const PhantomCommandOptions& o) {
  double thinnest_mm = std::numeric_limits<double>::infinity(), widest_mm = 0;
  for (const PhantomCurve& c : p.truth.curves)
    for (const double r : c.radius_mm) {
      thinnest_mm = std::min(thinnest_mm, r);
      widest_mm = std::max(widest_mm, r);
    }
  const Vec3& s = p.ct.geometry.spacing_mm;
  const double voxel_mm = std::max({s.x, s.y, s.z});
  // The scale at which a voxel is as wide as radius r (spacing goes as 1 / scale), up to 0.01.
  auto scale_for = [&](double r) { return std::ceil(100.0 * o.scale * voxel_mm / r) / 100.0; };
  const char* what = p.kind == "ribcage" ? "bone" : "lumen";
  auto mm = [](double v) { return number_text(std::round(10 * v) / 10); };
  if (widest_mm < voxel_mm) {
    throw InputError("at --scale " + number_text(o.scale) + " a voxel is " + mm(voxel_mm) +
                     " mm, wider than the phantom's widest " + what + " (radius " + mm(widest_mm) +
                     " mm): nothing of it would be resolved; use --scale " + number_text(scale_for(widest_mm)) +
                     " or more");
  }
  if (thinnest_mm < voxel_mm) {
    say(o.common, "note: at --scale " + number_text(o.scale) + " a voxel (" + mm(voxel_mm) +
                      " mm) is wider than the thinnest " + what + " (radius " + mm(thinnest_mm) +
                      " mm), which may break up on the grid; --scale " + number_text(scale_for(thinnest_mm)) +
                      " or more resolves it");
  }
}

void run_phantom(const PhantomCommandOptions& o) {
  if (o.levels_given && o.kind != "tree") throw InputError("--levels is for the tree phantom only");
  if (o.ribs_given && o.kind != "ribcage") throw InputError("--ribs is for the ribcage phantom only");
  check_volume_extension(o.output, "volume");
  check_volume_extension(o.mask, "mask");
  if (!o.truth.empty() && full_extension(o.truth) != ".json")
    throw InputError("truth " + o.truth + " must end in .json");
  check_outputs({o.output, o.truth, o.mask}, o.common);
  phantom_grid(o.kind, o.scale);  // validates kind and scale before any work
  const RunContext ctx = make_run_context(o.common);
  Phantom p;
  if (o.kind == "colon") {
    p = make_colon_phantom({.seed = o.seed, .scale = o.scale, .noise_hu = o.noise_hu}, ctx);
  } else if (o.kind == "tree") {
    p = make_tree_phantom({.seed = o.seed, .scale = o.scale, .levels = o.levels, .noise_hu = o.noise_hu}, ctx);
  } else {
    p = make_ribcage_phantom({.seed = o.seed, .scale = o.scale, .ribs = o.ribs, .noise_hu = o.noise_hu}, ctx);
  }
  check_resolution(p, o);
  OutputStage outputs(o.common.force);  // all or none (io/output_stage.hpp)
  if (o.ct_type == "float32") {
    write_volume(p.ct, outputs.stage(o.output));
  } else {
    const Volume<int16_t> ct = rounded_hu(p.ct);
    std::vector<float>().swap(p.ct.voxels);  // (freed: the int16 copy replaces it while writing)
    write_volume(ct, outputs.stage(o.output));
  }
  if (!o.mask.empty()) write_volume(p.lumen, outputs.stage(o.mask));
  if (!o.truth.empty()) write_phantom_truth_json(p, outputs.stage(o.truth));
  outputs.publish();
  int64_t lumen = 0;
  for (const uint8_t v : p.lumen.voxels) lumen += v != 0;
  const Geometry& g = p.ct.geometry;
  char line[256];
  std::snprintf(line, sizeof line, "%s phantom (seed %u, scale %g): %lldx%lldx%lld voxels, %lld %s voxels, %zu curves, "
                "%zu tips, main curve %.1f mm",
                p.kind.c_str(), o.seed, o.scale, static_cast<long long>(g.dims[0]), static_cast<long long>(g.dims[1]),
                static_cast<long long>(g.dims[2]), static_cast<long long>(lumen),
                p.kind == "ribcage" ? "bone" : "lumen", p.truth.curves.size(), p.truth.tips_mm.size(),
                p.truth.curves[0].length_mm());
  say(o.common, line);
}

}  // namespace

void add_phantom_command(CLI::App& app) {
  auto o = std::make_shared<PhantomCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "phantom", "Write a synthetic CT (colon, tree or ribcage) with its analytic centerline as ground truth");
  sub->add_option("kind", o->kind, "colon | tree | ribcage")->required()->check(CLI::IsMember({"colon", "tree", "ribcage"}));
  sub->add_option("-o,--output", o->output, "The CT volume (HU): .nrrd, .nii.gz, .nii, .mha, .mhd")->required();
  sub->add_option("--ct-type", o->ct_type,
                  "How the CT is stored: int16 (whole HU, as a scanner writes it; default) or float32 (the "
                  "generator's values unrounded)")
      ->check(CLI::IsMember({"int16", "float32"}));
  sub->add_option("--truth", o->truth, "Ground truth JSON: curves in mm and ijk with radii, tips (docs/phantoms.md)");
  sub->add_option("--mask", o->mask, "The analytic navigable region (air lumen; bone for the ribcage) as a 0/1 volume");
  sub->add_option("--seed", o->seed, "Another seed gives another phantom (deterministic for a seed)");
  sub->add_option("--scale", o->scale, "Resolution factor in (0, 4]; 1 = paper scale (colon 512x512x361)")
      ->check(finite_in(0, 4.0, true));
  sub->add_option("--levels", o->levels, "tree: bifurcation levels (1..4)")->check(CLI::Range(1, 4));
  sub->add_option("--ribs", o->ribs, "ribcage: number of ribs (even, 2..26)")->check(CLI::Range(2, 26));
  sub->add_option("--noise", o->noise_hu, "Standard deviation of the Gaussian noise (HU)")->check(finite_in(0.0, 500.0));
  add_common_options(*sub, o->common);
  sub->callback([o, sub] {
    o->levels_given = sub->count("--levels") > 0;
    o->ribs_given = sub->count("--ribs") > 0;
    run_phantom(*o);
  });
}

}  // namespace skelnav::cli
