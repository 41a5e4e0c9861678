#pragma once
// The navigable-region options every subcommand that needs a region shares, and
// the one call that reads the scan and builds the region from them:
//   --mask FILE [--label N]            nonzero voxels (or label N) of a mask/label file
//   --threshold LO:HI --seed X,Y,Z     connected component holding the seed (voxel ijk)
//                     --seed-mm X,Y,Z  (the same, physical LPS mm)
//   --connectivity 6|26
//   --auto-lumen [--all-components]    air inside the body (see docs)
//   --series UID                       DICOM series to read

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/core/volume.hpp"

namespace skelnav::cli {

struct RegionOptions {
  std::string mask_path;
  std::optional<int> label;
  std::string threshold;       // "LO:HI" in the scan's units (HU)
  std::string seed_ijk;        // "X,Y,Z"
  std::string seed_mm;         // "X,Y,Z"
  int connectivity = 26;
  bool auto_lumen = false;
  bool all_components = false;
  std::string series_uid;
};

void add_region_options(CLI::App& sub, RegionOptions& options);

struct LoadedScan {
  ScalarVolume scan;        // the intensities (HU)
  Region region;            // the navigable region; never empty (empty is an InputError)
  std::string description;  // how the region was chosen and its size, one line per component
};

/// Reads INPUT and builds the region; throws InputError with an actionable message.
LoadedScan load_scan_and_region(const std::string& input, const RegionOptions& options, const RunContext& ctx);

}  // namespace skelnav::cli
