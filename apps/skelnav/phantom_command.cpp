// skelnav phantom KIND -o VOLUME [--truth TRUTH.json] [--mask LUMEN] [--seed N] [--scale S]
// [--levels N] [--ribs N] [--noise HU] [--ct-type int16|float32]: writes a synthetic CT (HU,
// int16 by default, as a scanner stores it) with its analytic
// ground truth (src/skelnav/phantom/phantom.hpp; docs/phantoms.md). Every output is
// checked before any work and written atomically; the volumes are painted and written slab by
// slab, so a phantom of any scale needs memory for a few slabs, not the scan.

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
#include "skelnav/core/parallel.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/io/volume_slab_writer.hpp"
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

// HU as a scanner stores them: whole numbers in int16, rounded half away from zero (as lround;
// exact in double for any float this small). The phantoms' values lie within -1100..2100 HU,
// far inside int16's range, clamped regardless.
// (The cast truncates toward zero as std::trunc does, in one instruction the loop vectorises.)
void round_to_int16(const float* hu, size_t n, int16_t* out) {
  for (size_t v = 0; v < n; ++v) {
    const double x = std::clamp(hu[v], -32768.f, 32767.f);
    out[v] = static_cast<int16_t>(static_cast<int32_t>(x + std::copysign(0.5, x)));
  }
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
void check_resolution(const PhantomLayout& p, const PhantomCommandOptions& o) {
  double thinnest_mm = std::numeric_limits<double>::infinity(), widest_mm = 0;
  for (const PhantomCurve& c : p.truth.curves)
    for (const double r : c.radius_mm) {
      thinnest_mm = std::min(thinnest_mm, r);
      widest_mm = std::max(widest_mm, r);
    }
  const Vec3& s = p.grid.spacing_mm;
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

// The CT (HU, int16 or float32) written slab by slab as it is painted, so the scan never exists
// whole; returns the lumen's voxel count (painted with it). Formats that cannot be written in
// slabs (none at the phantoms' sizes) get the whole volume.
int64_t write_ct(const PhantomLayout& p, bool as_int16, const std::filesystem::path& path, const RunContext& ctx) {
  const Geometry& g = p.grid;
  const int64_t slice = g.dims[0] * g.dims[1];
  std::vector<float> hu;
  std::vector<uint8_t> lumen;
  int64_t lumen_voxels = 0;
  const auto fill = [&](int64_t k0, int64_t slices, unsigned char* out) {
    const auto n = static_cast<size_t>(slices * slice);
    hu.resize(as_int16 ? n : 0);
    lumen.resize(n);
    float* values = as_int16 ? hu.data() : reinterpret_cast<float*>(out);
    p.paint(k0, slices, values, lumen.data(), ctx);
    // Rounded and counted slice by slice over the threads (a third of the command's time on one).
    std::vector<int64_t> lumen_in_slice(static_cast<size_t>(slices));
    parallel_for(ctx, 0, slices, [&](int64_t s) {
      const auto first = static_cast<size_t>(s * slice);
      if (as_int16)
        round_to_int16(values + first, static_cast<size_t>(slice), reinterpret_cast<int16_t*>(out) + first);
      lumen_in_slice[static_cast<size_t>(s)] =
          std::count(lumen.begin() + static_cast<std::ptrdiff_t>(first),
                     lumen.begin() + static_cast<std::ptrdiff_t>(first + static_cast<size_t>(slice)), uint8_t{1});
    });
    for (const int64_t count : lumen_in_slice) lumen_voxels += count;
    ctx.report("phantom", static_cast<double>(k0 + slices) / static_cast<double>(g.dims[2]));
  };
  if (write_volume_slabs(path, g, as_int16 ? StoredType::kInt16 : StoredType::kFloat32, fill)) return lumen_voxels;
  Phantom whole = paint_phantom(p, ctx);
  if (as_int16) {
    Volume<int16_t> ct;
    ct.geometry = g;
    ct.voxels.resize(whole.ct.voxels.size());
    round_to_int16(whole.ct.voxels.data(), ct.voxels.size(), ct.voxels.data());
    write_volume(ct, path);
  } else {
    write_volume(whole.ct, path);
  }
  return std::count(whole.lumen.voxels.begin(), whole.lumen.voxels.end(), uint8_t{1});
}

// The lumen mask (0/1, uint8), painted again slab by slab (the distances only, no HU).
void write_lumen(const PhantomLayout& p, const std::filesystem::path& path, const RunContext& ctx) {
  const auto fill = [&](int64_t k0, int64_t slices, unsigned char* out) { p.paint(k0, slices, nullptr, out, ctx); };
  if (!write_volume_slabs(path, p.grid, StoredType::kUint8, fill)) write_volume(paint_phantom(p, ctx).lumen, path);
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
  PhantomLayout p;
  if (o.kind == "colon") {
    p = colon_phantom_layout({.seed = o.seed, .scale = o.scale, .noise_hu = o.noise_hu}, ctx);
  } else if (o.kind == "tree") {
    p = tree_phantom_layout({.seed = o.seed, .scale = o.scale, .levels = o.levels, .noise_hu = o.noise_hu}, ctx);
  } else {
    p = ribcage_phantom_layout({.seed = o.seed, .scale = o.scale, .ribs = o.ribs, .noise_hu = o.noise_hu}, ctx);
  }
  check_resolution(p, o);
  OutputStage outputs(o.common.force);  // all or none (io/output_stage.hpp)
  const int64_t lumen = write_ct(p, o.ct_type != "float32", outputs.stage(o.output), ctx);
  if (!o.mask.empty()) write_lumen(p, outputs.stage(o.mask), ctx);
  if (!o.truth.empty()) write_phantom_truth_json(p, lumen, outputs.stage(o.truth));
  outputs.publish();
  const Geometry& g = p.grid;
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
