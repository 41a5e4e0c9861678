#pragma once
// The navigable-region options every subcommand that needs a region shares, and
// the one call that reads the scan and builds the region from them:
//   --mask FILE [--label N]            nonzero voxels (or label N) of a mask/label file
//   --mask [--label N]                 (no FILE) the same of INPUT itself: a mask as the only input
//   --threshold LO:HI --seed X,Y,Z     connected component holding the seed (voxel ijk)
//                     --seed-mm X,Y,Z  (the same, physical LPS mm)
//   --airway --seed X,Y,Z              the airway tree from a seed in the trachea, its window
//            (or --seed-mm X,Y,Z)      chosen automatically (segment/airway_region.hpp)
//   --connectivity 6|26                (default 26; 6 for --airway)
//   --auto-lumen [--air-max HU]        air inside the body (docs/segmentation.md)
//   --all-components [--min-component-voxels N]
//                                      keep every component (one Region each) instead of the largest
//   --series UID                       DICOM series to read
//   --volume N                         4-D input: the volume to read (default: the first, with a note)
// Exactly one mode (--mask, --threshold, --airway, --auto-lumen) must be given.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/segment/components.hpp"

namespace skelnav::cli {

struct RegionOptions {
  std::string mask_path;
  std::optional<int64_t> label;
  std::string threshold;       // "LO:HI" in the scan's units (HU)
  std::string seed_ijk;        // "X,Y,Z"
  std::string seed_mm;         // "X,Y,Z"
  std::optional<int> connectivity;  // 6 or 26; unset: the mode's default (connectivity_of)
  bool airway = false;         // --airway: the window chosen from the seed (segment/airway_region.hpp)
  bool auto_lumen = false;
  double air_max_hu = -800;    // --auto-lumen: air is <= this
  bool all_components = false;
  bool keep_holes = false;     // --threshold/--airway/--auto-lumen: keep enclosed cavities (noise specks) out of the region
  bool fill_holes = false;     // --mask: add the mask's enclosed cavities to the region
  int64_t min_component_voxels = 1000;  // --all-components: smaller components are only reported
  std::string series_uid;
  int64_t volume = -1;         // --volume: of a 4-D INPUT (ReadOptions::volume); -1: the first
};

void add_region_options(CLI::App& sub, RegionOptions& options);

/// The connectivity the region is built with: --connectivity, else 6 for --airway (it resists
/// leaks through thin walls) and 26 for the other modes.
int connectivity_of(const RegionOptions& options);

/// The options that chose the region, as a JSON object of the options given (e.g.
/// {"threshold": "-1024:-950", "seed": "256,200,40", "connectivity": 26}), for a file to say
/// how its region was made. With --airway, `airway_window` (LoadedScan::airway_window) is
/// recorded too, as "airway_window": "LO:HI".
std::string region_options_json(const RegionOptions& options, const std::string& airway_window = "");

/// What a command needs of INPUT: its intensities (to render), or only its grid and the region
/// (skeleton, region). With grid_only a --mask's INPUT is not read beyond its header, and the
/// region of --mask, --threshold or --auto-lumen is built slab by slab as its file is decoded
/// (--airway still reads the scan whole).
enum class ScanNeed { intensities, grid_only };

struct LoadedScan {
  ScalarVolume scan;        // the intensities (HU); no voxels, the geometry only, for ScanNeed::grid_only (but --airway)
  Region region;            // the navigable region (the largest selected component); never empty
  std::string description;  // how the region was chosen and its size, one line per component

  std::vector<Region> more_regions;          // --all-components: the other selected components, largest first
  std::string mode;                          // "mask", "label", "threshold", "airway", "auto-lumen"
  std::string airway_window;                 // --airway: the window chosen, "LO:HI" (HU); else empty
  std::vector<ComponentReport> components;   // every component found (by label)
  std::vector<ComponentReport> selected;     // region, then more_regions
};

/// For the commands that navigate one region (render, flythrough, coverage, navigate, the
/// viewer): InputError when --all-components was given, rather than ignoring it.
void require_one_component(const RegionOptions& options, const std::string& command);

/// Reads INPUT and builds the region; throws InputError with an actionable message.
LoadedScan load_scan_and_region(const std::string& input, const RegionOptions& options, const RunContext& ctx,
                                ScanNeed need = ScanNeed::intensities);

}  // namespace skelnav::cli
