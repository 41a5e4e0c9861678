#include "region_options.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <set>
#include <type_traits>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/scan_slabs.hpp"
#include "skelnav/segment/airway_region.hpp"
#include "skelnav/segment/fill_holes.hpp"
#include "skelnav/segment/navigable_region.hpp"

namespace skelnav::cli {
namespace {

const char* const kInputIsMask = "\x1f<INPUT>";  // --mask given without FILE

const char* kModes =
    "choose exactly one region mode: --mask FILE [--label N], --threshold LO:HI with --seed I,J,K (or "
    "--seed-mm X,Y,Z), --airway with --seed I,J,K (or --seed-mm X,Y,Z), or --auto-lumen";

double parse_number(const std::string& text, const std::string& option, const std::string& whole) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(v)) {
    throw InputError(option + " " + whole + " is not valid: '" + text + "' is not a number");
  }
  return v;
}

std::vector<double> parse_list(const std::string& text, const std::string& option, char separator, size_t count,
                               const std::string& form) {
  std::vector<double> out;
  size_t start = 0;
  while (true) {
    const size_t p = text.find(separator, start);
    out.push_back(parse_number(text.substr(start, p == std::string::npos ? std::string::npos : p - start), option,
                               text));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  if (out.size() != count) throw InputError(option + " " + text + " is not valid: expected " + form);
  return out;
}

Index3 parse_seed_ijk(const std::string& text) {
  const std::vector<double> v = parse_list(text, "--seed", ',', 3, "three voxel indices I,J,K such as 256,200,40");
  Index3 ijk{};
  for (int a = 0; a < 3; ++a) {
    if (v[a] != std::floor(v[a])) {
      throw InputError("--seed " + text + " is not valid: voxel indices are integers (use --seed-mm for mm)");
    }
    ijk[a] = static_cast<int64_t>(v[a]);
  }
  return ijk;
}

std::string name_of(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::string lines_for(const std::vector<ComponentReport>& components, const std::vector<ComponentReport>& selected,
                      const std::string& what, const RegionOptions& o) {
  std::string text;
  const size_t n = components.size();
  const ComponentReport& largest = selected.front();
  const std::string connectivity = std::to_string(connectivity_of(o));
  if (n == 1) {
    text = what + ": 1 component (" + connectivity + "-connected), " +
           describe_component(largest);
    return text;
  }
  text = what + ": " + std::to_string(n) + " components (" + connectivity + "-connected); ";
  if (!o.all_components) {
    text += "using the largest (" + std::to_string(largest.voxels) +
            " voxels); pass --all-components to keep every component of at least --min-component-voxels (" +
            std::to_string(o.min_component_voxels) + ") voxels";
  } else {
    text += "using " + std::to_string(selected.size()) + " of them (at least " +
            std::to_string(o.min_component_voxels) + " voxels each), one region each, largest first";
  }
  // Every component when few; else the 20 largest (auto-lumen finds many small air pockets).
  constexpr size_t kListed = 20;
  std::vector<ComponentReport> listed = components;
  if (listed.size() > kListed) {
    std::stable_sort(listed.begin(), listed.end(),
                     [](const ComponentReport& a, const ComponentReport& b) { return a.voxels > b.voxels; });
    listed.resize(kListed);
  }
  for (const ComponentReport& c : listed) {
    int rank = -1;
    for (size_t i = 0; i < selected.size(); ++i)
      if (selected[i].label == c.label) rank = static_cast<int>(i);
    text += "\n  component " + std::to_string(c.label) + ": " + describe_component(c);
    if (rank >= 0) text += rank == 0 ? "  [used: largest]" : "  [used: region " + std::to_string(rank + 1) + "]";
  }
  if (components.size() > listed.size()) {
    // ("more", not "smaller": they may be as large as the last one listed.)
    text += "\n  ... and " + count_text(static_cast<int64_t>(components.size() - listed.size()), "more component") +
            " (at most " + count_text(listed.back().voxels, "voxel") + " each)";
  }
  return text;
}

}  // namespace

void add_region_options(CLI::App& sub, RegionOptions& o) {
  auto* g = "Navigable region";
  // `--mask` without a value: INPUT is its own mask (a mask as the only input). CLI11 hands an
  // option given without its value its default_str: a sentinel no path is, resolved to the
  // command's positional input once the command line is parsed.
  sub.add_option("--mask", o.mask_path,
                 "Mask or label file on the scan's grid: its nonzero voxels; without FILE, INPUT itself is the mask")
      ->expected(0, 1)
      ->default_str(kInputIsMask)
      ->option_text("[FILE]")
      ->group(g);
  CLI::Option* input = nullptr;  // every command's first positional is its scan (INPUT, SCAN)
  for (CLI::Option* opt : sub.get_options())
    if (opt->get_positional()) {
      input = opt;
      break;
    }
  sub.parse_complete_callback([&o, input] {
    if (o.mask_path != kInputIsMask) return;
    if (!input || input->count() == 0 || input->results().empty())
      throw CLI::ValidationError("--mask", "without FILE it takes INPUT as the mask, but no INPUT was given");
    o.mask_path = input->results().front();
  });
  sub.add_option("--label", o.label, "With --mask: the voxels equal to this label")->group(g);
  sub.add_option("--threshold", o.threshold,
                 "Window LO:HI (HU) of the structure, with --seed; e.g. -1024:-950 for airways")
      ->group(g);
  sub.add_flag("--airway", o.airway,
               "Airway tree from --seed in the trachea, its window's upper end chosen automatically below the "
               "first leak into the lungs (docs/segmentation.md)")
      ->group(g);
  sub.add_option("--seed", o.seed_ijk, "Seed voxel I,J,K (indices) inside the structure, with --threshold or --airway")
      ->group(g);
  sub.add_option("--seed-mm", o.seed_mm, "Seed point X,Y,Z (mm, LPS), with --threshold or --airway")->group(g);
  sub.add_option("--connectivity", o.connectivity, "Voxel connectivity of components: 6 or 26 (default 26; 6 for --airway)")
      ->check(CLI::IsMember({6, 26}))
      ->group(g);
  sub.add_flag("--auto-lumen", o.auto_lumen,
               "Air inside the body: voxels <= --air-max not connected to the scan border")
      ->group(g);
  sub.add_option("--air-max", o.air_max_hu, "With --auto-lumen: air threshold in HU (default -800)")
      ->check(finite_in(-1e6, 1e6))
      ->group(g);
  sub.add_flag("--keep-holes", o.keep_holes,
               "With --threshold/--airway/--auto-lumen: keep enclosed holes (by default they join the region)")
      ->group(g);
  sub.add_flag("--fill-holes", o.fill_holes,
               "With --mask: add the voxels the mask encloses (holes) to the region (by default a mask is taken as it is)")
      ->group(g);
  sub.add_flag("--all-components", o.all_components,
               "Keep every component of at least --min-component-voxels (one region each), not just the largest")
      ->group(g);
  sub.add_option("--min-component-voxels", o.min_component_voxels,
                 "With --all-components: smallest component kept (default 1000)")
      ->check(CLI::PositiveNumber)
      ->group(g);
  sub.add_option("--series", o.series_uid, "DICOM folder: the SeriesInstanceUID to read (default: most slices)")
      ->group(g);
  sub.add_option("--volume", o.volume, "4-D INPUT (e.g. a NIfTI time series): the volume to read, from 0 (default: the first)")
      ->check(CLI::NonNegativeNumber)
      ->group(g);
}

int connectivity_of(const RegionOptions& o) { return o.connectivity.value_or(o.airway ? 6 : 26); }

std::string region_options_json(const RegionOptions& o, const std::string& airway_window) {
  nlohmann::json j = nlohmann::json::object();
  if (!o.mask_path.empty()) j["mask"] = o.mask_path;
  if (o.label) j["label"] = *o.label;
  if (!o.threshold.empty()) j["threshold"] = o.threshold;
  if (!o.seed_ijk.empty()) j["seed"] = o.seed_ijk;
  if (!o.seed_mm.empty()) j["seed_mm"] = o.seed_mm;
  if (o.airway) j["airway"] = true;
  if (!airway_window.empty()) j["airway_window"] = airway_window;
  if (o.auto_lumen) {
    j["auto_lumen"] = true;
    j["air_max"] = o.air_max_hu;
  }
  j["connectivity"] = connectivity_of(o);
  if (o.mask_path.empty()) j["keep_holes"] = o.keep_holes;
  if (o.fill_holes) j["fill_holes"] = true;
  if (o.all_components) {
    j["all_components"] = true;
    j["min_component_voxels"] = o.min_component_voxels;
  }
  if (!o.series_uid.empty()) j["series"] = o.series_uid;
  if (o.volume >= 0) j["volume"] = o.volume;
  return j.dump();
}

namespace {

// NaN or infinite voxels (the padding of a registered volume) would poison trilinear samples
// and the renderer's table lookups: read as the scan's lowest finite value (+inf: its highest).
// Returns a note saying so, or "" when every voxel is finite (or none is).
std::string make_voxels_finite(ScalarVolume& scan) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  int64_t bad = 0;
  for (const float v : scan.voxels) {
    if (!std::isfinite(v)) {
      ++bad;
      continue;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (bad == 0 || !(lo <= hi)) return "";
  for (float& v : scan.voxels)
    if (!std::isfinite(v)) v = v > 0 ? hi : lo;
  return "note: " + count_text(bad, "voxel") + " of the scan " + (bad == 1 ? "is" : "are") +
         " NaN or infinite; read as its lowest value, " +
         number_text(lo) + " (+inf as its highest, " + number_text(hi) + ")";
}

// The distinct nonzero values of a mask (NaN left out), the first kMaxListed of them in order,
// and whether any is not a whole number; gathered slab by slab.
struct MaskValues {
  static constexpr size_t kMaxListed = 8;
  std::set<double> first;
  bool more = false, fractional = false, any = false;
  double lo = 0, hi = 0;  // the nonzero range

  template <class T>
  void add(const T* v, int64_t n) {
    for (int64_t i = 0; i < n; ++i) {
      if constexpr (std::is_integral_v<T>) {  // (a mask is mostly zeros: eight at a time)
        if (i + 8 <= n) {
          T any = 0;
          for (int64_t j = 0; j < 8; ++j) any |= v[i + j];
          if (any == 0) {
            i += 7;
            continue;
          }
        }
      }
      const double x = static_cast<double>(v[i]);
      if (x == 0 || std::isnan(x)) continue;
      lo = any ? std::min(lo, x) : x;
      hi = any ? std::max(hi, x) : x;
      any = true;
      fractional = fractional || x != std::floor(x);
      if (first.size() < kMaxListed || first.count(x)) {
        first.insert(x);
      } else {
        more = true;
      }
    }
  }
};

// A mask taken as "every nonzero voxel" that holds several labels or fractions: those are
// taken as one region, which is rarely what was meant (organs that touch merge; a soft mask
// becomes its whole support).
std::string mask_values_note(const MaskValues& m) {
  if (m.fractional)
    return "\n  note: the mask holds values that are not whole numbers (" + number_text(m.lo) + " to " +
           number_text(m.hi) + "); every nonzero voxel is taken as region: threshold it first (e.g. at 0.5)";
  if (m.first.size() < 2) return "";
  std::string list;
  for (const double x : m.first) list += (list.empty() ? "" : ", ") + number_text(x);
  if (m.more) list += ", ...";
  return "\n  note: the mask holds several labels (" + list +
         "); all of them are taken as one region: pass --label N for one structure";
}

// Auto-lumen drops the air that touches the scan's border (the outside air). A lumen cut by the
// scan's edge touches it too: name any such component larger than the one kept, besides the
// largest (the outside air).
std::string dropped_border_air_note(const Segmentation& s) {
  std::vector<const ComponentReport*> border;
  int64_t kept = 0;
  for (const auto& c : s.components) {
    if (c.touches_border) border.push_back(&c);
  }
  if (!s.regions.empty()) kept = s.regions.front().size();
  std::sort(border.begin(), border.end(), [](const auto* a, const auto* b) { return a->voxels > b->voxels; });
  int larger = 0;
  const ComponentReport* first = nullptr;
  for (size_t i = 1; i < border.size(); ++i) {
    if (border[i]->voxels <= kept) break;
    ++larger;
    if (!first) first = border[i];
  }
  if (larger == 0) return "";
  const Index3& q = first->first_ijk;
  return "\n  note: " + std::to_string(larger) + " dropped air component" + (larger == 1 ? "" : "s") +
         " touching the scan's border, besides the outside air, " + (larger == 1 ? "is" : "are") +
         " larger than the one kept; the largest, " + std::to_string(first->voxels) + " voxels (" +
         number_text(first->volume_ml, 4) + " ml) from voxel (" + std::to_string(q[0]) + "," + std::to_string(q[1]) +
         "," + std::to_string(q[2]) + "), may be a lumen cut by the scan's edge: to use it, give --threshold and " +
         "--seed inside it, or a --mask";
}

// A lumen leaves the scan through one or two faces (the trachea at the top, a colon cut by the
// scan's edge); a region that reaches three or more is rarely one: a window that leaked into
// the air outside the body, or a mask of the whole volume.
std::string border_faces_note(const Region& region) {
  const Geometry& g = region.scan_geometry();
  const Index3 lo = region.box_min_ijk(), dims = region.box_dims();
  // (The box may be padded beyond the scan.) Faces the box does not reach cannot be touched.
  int reachable = 0;
  for (int a = 0; a < 3; ++a) reachable += (lo[a] <= 0) + (lo[a] + dims[a] >= g.dims[a]);
  if (reachable < 3) return "";
  bool faces[6] = {};
  for (int64_t l = 0; l < region.size(); ++l) {
    const Index3 v = region.scan_ijk_of(l);
    for (int a = 0; a < 3; ++a) {
      faces[2 * a] = faces[2 * a] || v[a] == 0;
      faces[2 * a + 1] = faces[2 * a + 1] || v[a] == g.dims[a] - 1;
    }
  }
  const int touched = static_cast<int>(std::count(std::begin(faces), std::end(faces), true));
  if (touched < 3) return "";
  const double percent = 100.0 * static_cast<double>(region.size()) / static_cast<double>(g.voxel_count());
  return "\n  note: the region reaches " + std::string(touched == 6 ? "all six" : std::to_string(touched) + " of the six") +
         " faces of the scan and holds " + number_text(percent, 3) +
         "% of it: a window that leaked into the air outside the body, or a mask of the whole volume? Check it "
         "(skelnav region -o region.nrrd) before its skeleton";
}

// InputError naming what differs when a mask is not on the scan's grid.
void require_scan_grid(const Geometry& mask_grid, const Geometry& scan_grid, const std::string& mask_path,
                       const std::string& input) {
  if (same_grid(mask_grid, scan_grid, 1e-3)) return;
  const Geometry& a = mask_grid;
  const Geometry& b = scan_grid;
  // Say which of them differs: equal dims alone read as a contradiction.
  auto grid_text = [](const Geometry& g) {
    return std::to_string(g.dims[0]) + "x" + std::to_string(g.dims[1]) + "x" + std::to_string(g.dims[2]) +
           " voxels of " + vec_text(g.spacing_mm) + " mm from " + vec_text(g.origin_mm) + " mm";
  };
  const std::string what = grid_difference_text(a, b, 1e-3);
  throw InputError("mask " + mask_path + " (" + grid_text(a) + ") is not on the grid of " + input + " (" +
                   grid_text(b) + "): " + what + "; resample the mask onto the scan");
}

// Adds the region's enclosed holes to it; returns how many voxels were added.
int64_t fill_holes_in_place(Region& region) {
  HoleFillResult filled = fill_region_holes(region);
  region = std::move(filled.region);
  return filled.filled_voxels;
}

// Slices per slab of a streamed read: SKELNAV_SLAB_SLICES when set (a test's knob: 1 slice, 7, or
// the whole scan must give the same region), else the reader's default (about 4M voxels).
int64_t slab_slices_knob() {
  const char* text = std::getenv("SKELNAV_SLAB_SLICES");
  if (!text || !*text) return 0;
  char* end = nullptr;
  const long long n = std::strtoll(text, &end, 10);
  return *end == '\0' && n > 0 ? static_cast<int64_t>(n) : 0;
}

// The region of a --mask, built slab by slab as the mask file is decoded (it never exists as a
// whole scan in memory), or from `scan` when the mask is INPUT and its voxels were read already.
// 32- and 64-bit integer labels are read as integers: through a float, labels above 2^24 would
// merge; narrower ones are exact as floats. A DICOM mask is read whole (GDCM's series reader),
// its values then handed out in slabs as well.
Segmentation mask_region(const std::string& input, const RegionOptions& o, const MaskOptions& mo,
                         const ScalarVolume& scan, bool grid_only, MaskValues& values, const RunContext& ctx) {
  std::error_code ec;
  const bool same_file = std::filesystem::equivalent(o.mask_path, input, ec) && !ec;
  const ReadOptions read_options =
      same_file ? ReadOptions{.series_uid = o.series_uid, .volume = o.volume} : ReadOptions{};
  const ImageInfo info = read_image_info(o.mask_path, read_options);
  MaskRegionSlabs slabs(info.geometry, mo);
  const bool labels = may_exceed_float_integers(info);
  if (same_file && !grid_only && !labels) {
    slabs.add_slab(0, scan.geometry.dims[2], scan.voxels.data());
    values.add(scan.voxels.data(), static_cast<int64_t>(scan.voxels.size()));
    return slabs.finish();
  }
  const SlabReadOptions slab_options{.slab_slices = slab_slices_knob(), .stage = "reading mask"};
  auto visit = [&](int64_t k0, int64_t slices, const auto* v) {
    // (At the first slab: the file's own refusals, a 2-D image say, come first.)
    if (k0 == 0) require_scan_grid(info.geometry, scan.geometry, o.mask_path, input);
    slabs.add_slab(k0, slices, v);
    values.add(v, slices * info.geometry.dims[0] * info.geometry.dims[1]);
  };
  // 8- and 16-bit integers (most masks) are tested as stored, without a conversion per voxel.
  const bool stored = !labels && read_small_integer_slabs(
      info, read_options, slab_options,
      [&](int64_t k0, int64_t n, StoredType type, const void* v) {
        switch (type) {
          case StoredType::kUint8: return visit(k0, n, static_cast<const uint8_t*>(v));
          case StoredType::kInt8: return visit(k0, n, static_cast<const int8_t*>(v));
          case StoredType::kUint16: return visit(k0, n, static_cast<const uint16_t*>(v));
          default: return visit(k0, n, static_cast<const int16_t*>(v));
        }
      },
      ctx);
  if (!stored && labels) {
    read_label_slabs(info, read_options, slab_options,
                     [&](int64_t k0, int64_t n, const int64_t* v) { visit(k0, n, v); }, ctx);
  } else if (!stored) {
    read_scan_slabs(info, read_options, slab_options, [&](int64_t k0, int64_t n, const float* v) { visit(k0, n, v); },
                    ctx);
  }
  return slabs.finish();
}

// --threshold/--seed or --auto-lumen built slab by slab as INPUT is decoded, for a command that
// needs the region only (the scan never exists as a whole float array); nullopt for a scan with
// NaN or infinite voxels, which read as its lowest or highest value: it is segmented whole.
std::optional<Segmentation> streamed_scan_region(const std::string& input, const RegionOptions& o,
                                                 ScanRegionSlabs& slabs, const RunContext& ctx) {
  const ReadOptions read_options{.series_uid = o.series_uid, .volume = o.volume};
  const ImageInfo info = read_image_info(input, read_options);
  read_scan_slabs(info, read_options, {.slab_slices = slab_slices_knob(), .stage = "reading scan"},
                  [&](int64_t k0, int64_t n, const float* v) { slabs.add_slab(k0, n, v); }, ctx);
  return slabs.finish();
}

}  // namespace

void require_one_component(const RegionOptions& o, const std::string& command) {
  if (!o.all_components) return;
  throw InputError(command + " works in one connected region, so --all-components does not apply: drop it to use the " +
                   "largest component, or write every component with `skelnav region INPUT [region options] " +
                   "--all-components -o components.nrrd` (voxel value n = the n-th largest) and choose one with " +
                   "`--mask components.nrrd --label N`");
}

LoadedScan load_scan_and_region(const std::string& input, const RegionOptions& o, const RunContext& ctx,
                                ScanNeed need) {
  const bool mask_mode = !o.mask_path.empty();
  const bool threshold_mode = !o.threshold.empty();
  const bool airway_mode = o.airway;
  const bool seeded_mode = threshold_mode || airway_mode;
  const int modes = int(mask_mode) + int(threshold_mode) + int(airway_mode) + int(o.auto_lumen);
  const bool has_seed = !o.seed_ijk.empty(), has_seed_mm = !o.seed_mm.empty();
  if ((has_seed || has_seed_mm) && !seeded_mode) {
    throw InputError("--seed/--seed-mm need --threshold LO:HI (the window of the structure's values) or --airway "
                     "(the window chosen from the seed)");
  }
  if (modes == 0) throw InputError(std::string("no navigable region given; ") + kModes);
  if (modes > 1) {
    std::string given;
    if (mask_mode) given += " --mask";
    if (threshold_mode) given += " --threshold";
    if (airway_mode) given += " --airway";
    if (o.auto_lumen) given += " --auto-lumen";
    throw InputError("several region modes given (" + given.substr(1) + "); " + kModes);
  }
  if (o.label && !mask_mode) throw InputError("--label needs --mask FILE (the label file)");
  if (seeded_mode && has_seed == has_seed_mm) {
    throw InputError(has_seed ? "give either --seed or --seed-mm, not both"
                     : airway_mode
                         ? "--airway needs a seed in the trachea's air: --seed I,J,K or --seed-mm X,Y,Z"
                         : "--threshold needs a seed inside the structure: --seed I,J,K or --seed-mm X,Y,Z");
  }
  if (!o.auto_lumen && o.air_max_hu != -800) throw InputError("--air-max is for --auto-lumen only");
  if (mask_mode && o.keep_holes)
    throw InputError("--keep-holes is for --threshold and --auto-lumen; a --mask is taken as it is, holes and all");
  if (!mask_mode && o.fill_holes)
    throw InputError("--fill-holes is for --mask; --threshold, --airway and --auto-lumen fill holes already (--keep-holes keeps them)");
  if (!o.all_components && o.min_component_voxels != RegionOptions{}.min_component_voxels)
    throw InputError("--min-component-voxels is for --all-components (without it the largest component is used)");

  // Parse everything before the (slow) read.
  SeedOptions seed;
  std::optional<Vec3> seed_mm;
  if (threshold_mode) {
    const std::vector<double> w =
        parse_list(o.threshold, "--threshold", ':', 2, "LO:HI such as -1024:-900 (write --threshold=-1024:-900)");
    seed.lo = static_cast<float>(w[0]);
    seed.hi = static_cast<float>(w[1]);
    if (!(seed.lo <= seed.hi)) throw InputError("--threshold " + o.threshold + " is empty: LO must be <= HI");
  }
  if (seeded_mode) {
    seed.connectivity = connectivity_of(o);
    if (has_seed) seed.seed_ijk = parse_seed_ijk(o.seed_ijk);
    if (has_seed_mm) {
      const std::vector<double> p =
          parse_list(o.seed_mm, "--seed-mm", ',', 3, "three coordinates X,Y,Z in mm (LPS)");
      seed_mm = Vec3{p[0], p[1], p[2]};
    }
  }

  LoadedScan out;
  std::vector<std::string> read_notes;
  const bool grid_only = mask_mode && need == ScanNeed::grid_only;
  // Without a need for intensities, a window's or the air's region is built as the scan is read.
  const bool streamed = need == ScanNeed::grid_only && (threshold_mode || o.auto_lumen);
  if (grid_only || streamed) {
    GeometryAndNotes header = read_scan_geometry(input, {.series_uid = o.series_uid, .volume = o.volume});
    out.scan.geometry = header.geometry;
    read_notes = std::move(header.notes);
  } else {
    ScanAndNotes read = read_scan_and_notes(input, {.series_uid = o.series_uid, .volume = o.volume}, ctx);
    out.scan = std::move(read.scan);
    read_notes = std::move(read.notes);
  }
  // Which volume of a 4-D INPUT is read is said at once: a later refusal (a seed outside the
  // window, say) may well come from reading the wrong one.
  for (auto it = read_notes.begin(); it != read_notes.end();)
    if (it->find("pass --volume N") != std::string::npos) {
      std::fprintf(stderr, "skelnav: %s\n", it->c_str());
      it = read_notes.erase(it);
    } else {
      ++it;
    }
  const ComponentChoice choice{connectivity_of(o), o.all_components, o.min_component_voxels};
  AutoLumenOptions air;
  air.air_max = static_cast<float>(o.air_max_hu);
  air.choice = choice;
  std::optional<Segmentation> streamed_s;
  if (streamed) {
    if (seed_mm) seed.seed_ijk = seed_ijk_from_mm(out.scan.geometry, *seed_mm);
    ScanRegionSlabs slabs = threshold_mode ? ScanRegionSlabs(out.scan.geometry, seed)
                                           : ScanRegionSlabs(out.scan.geometry, air);
    streamed_s = streamed_scan_region(input, o, slabs, ctx);
    if (!streamed_s)  // (NaN or infinite voxels: the whole scan, made finite below)
      out.scan = read_scan(input, {.series_uid = o.series_uid, .volume = o.volume}, ctx);
  }
  const std::string finite_note = make_voxels_finite(out.scan);
  ctx.report("segmenting", 0.0);

  Segmentation s;
  std::string what, mask_note, airway_note;
  MaskValues mask_values;
  if (mask_mode) {
    const MaskOptions mo{o.label, choice, "mask " + name_of(o.mask_path)};
    s = mask_region(input, o, mo, out.scan, grid_only, mask_values, ctx);
    if (!o.label) mask_note = mask_values_note(mask_values);
    out.mode = o.label ? "label" : "mask";
    what = o.label ? "label " + std::to_string(*o.label) + " of " + mo.name : mo.name;
  } else if (threshold_mode) {
    if (seed_mm) seed.seed_ijk = seed_ijk_from_mm(out.scan.geometry, *seed_mm);
    s = streamed_s ? std::move(*streamed_s) : region_from_seed(out.scan, seed);
    out.mode = "threshold";
    const Index3& q = seed.seed_ijk;
    what = "window " + o.threshold + " from seed (" + std::to_string(q[0]) + "," + std::to_string(q[1]) + "," +
           std::to_string(q[2]) + ")";
  } else if (airway_mode) {
    if (seed_mm) seed.seed_ijk = seed_ijk_from_mm(out.scan.geometry, *seed_mm);
    AirwayOptions ao;
    ao.seed_ijk = seed.seed_ijk;
    ao.connectivity = seed.connectivity;
    ao.fill_holes = !o.keep_holes;
    AirwayResult a = airway_from_seed(out.scan, ao);
    s = std::move(a.segmentation);
    out.mode = "airway";
    out.airway_window = number_text(a.lower_hu) + ":" + number_text(a.upper_hu);
    const Index3& q = seed.seed_ijk;
    what = "airway window " + out.airway_window + " HU from seed (" + std::to_string(q[0]) + "," +
           std::to_string(q[1]) + "," + std::to_string(q[2]) + ")";
    airway_note = "\n  window " + a.reason;
    if (a.holes_filled + a.slice_holes_filled > 0)
      airway_note += "\n  closed " + std::to_string(a.slice_holes_filled) + " voxels in holes of its slices and " +
                     std::to_string(a.holes_filled) +
                     " enclosed non-region voxels (noise inside the lumen); --keep-holes keeps them";
  } else {
    s = streamed_s ? std::move(*streamed_s) : auto_lumen(out.scan, air);
    out.mode = "auto-lumen";
    int64_t border = 0;
    for (const auto& c : s.components) border += c.touches_border;
    what = "air <= " + std::to_string(static_cast<int>(o.air_max_hu)) + " HU inside the body (" +
           std::to_string(border) + " border-touching air components dropped)";
    // Report only the candidates (inside the body) as components.
    std::vector<ComponentReport> inside;
    for (const auto& c : s.components)
      if (!c.touches_border) inside.push_back(c);
    out.description = lines_for(inside, s.selected, what, o);
    out.description += dropped_border_air_note(s);
    out.components = s.components;
  }
  if (out.description.empty()) {
    out.description = lines_for(s.components, s.selected, what, o);
    out.components = s.components;
  }
  out.description += mask_note + airway_note;
  out.selected = s.selected;
  out.region = std::move(s.regions.front());
  for (size_t i = 1; i < s.regions.size(); ++i) out.more_regions.push_back(std::move(s.regions[i]));
  // A window leaves noise specks inside a lumen as enclosed holes, each capping the DFB
  // around it; close them unless asked not to. A given mask is taken as it is.
  if (!mask_mode && !airway_mode && !o.keep_holes) {
    int64_t filled = fill_holes_in_place(out.region);
    for (Region& r : out.more_regions) filled += fill_holes_in_place(r);
    if (filled > 0) {
      out.description += "\n  closed " + std::to_string(filled) +
                         " enclosed non-region voxels (holes: noise inside the lumen); --keep-holes keeps them";
    }
  } else if (mask_mode) {
    // A mask with holes puts wall inside the lumen: each hole caps the DFB around it (spurious
    // branches) and adds wall to coverage. Say so, and fill them when asked.
    if (o.fill_holes) {
      int64_t filled = fill_holes_in_place(out.region);
      for (Region& r : out.more_regions) filled += fill_holes_in_place(r);
      if (filled > 0)
        out.description += "\n  filled " + std::to_string(filled) + " voxels the mask encloses (holes) (--fill-holes)";
    } else if (const int64_t holes = fill_region_holes(out.region).filled_voxels; holes > 0) {
      out.description += "\n  note: the mask encloses " + std::to_string(holes) +
                         " voxels that are not in it (holes); they count as wall inside the lumen: --fill-holes "
                         "adds them to the region";
    }
  }
  out.description += border_faces_note(out.region);
  for (const std::string& note : read_notes) out.description += "\n  " + note;
  if (!finite_note.empty()) out.description += "\n  " + finite_note;
  ctx.report("segmenting", 1.0);
  return out;
}

}  // namespace skelnav::cli
