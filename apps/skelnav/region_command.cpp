// skelnav region INPUT [region options] [-o MASK] [--json REPORT]: builds the navigable
// region (region_options.hpp), prints the component report, and optionally writes the
// region as a mask on the scan's grid (uint8; with --all-components, voxel value n
// marks the n-th selected component, largest first) and a JSON report.

#include <algorithm>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "region_options.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/io/region_field_io.hpp"
#include "subcommands.hpp"

namespace skelnav::cli {
namespace {

struct RegionCommandOptions {
  std::string input;
  std::string output_mask;
  std::string json_report;
  RegionOptions region;
  CommonOptions common;
};

nlohmann::json to_json(const ComponentReport& c) {
  return {{"label", c.label},
          {"voxels", c.voxels},
          {"volume_ml", c.volume_ml},
          {"min_ijk", c.min_ijk},
          {"max_ijk", c.max_ijk},
          {"first_ijk", c.first_ijk},
          {"touches_border", c.touches_border}};
}

void run_region(const RegionCommandOptions& o) {
  if (!o.output_mask.empty()) check_writable_volume_path(o.output_mask);
  if (!o.json_report.empty() && full_extension(o.json_report) != ".json") {
    throw InputError("--json " + o.json_report + ": the report is JSON; give a name ending in .json");
  }
  check_outputs({o.output_mask, o.json_report}, o.common, {o.input, o.region.mask_path});
  const RunContext ctx = make_run_context(o.common);
  const LoadedScan loaded = load_scan_and_region(o.input, o.region, ctx, ScanNeed::grid_only);
  say(o.common, loaded.description);
  int64_t total = loaded.region.size();
  for (const Region& r : loaded.more_regions) total += r.size();
  if (!loaded.more_regions.empty()) {
    say(o.common, std::to_string(1 + loaded.more_regions.size()) + " regions, " + std::to_string(total) +
                      " voxels in all");
  }

  OutputStage outputs(o.common.force);  // the mask and the report: all or none (io/output_stage.hpp)
  if (!o.output_mask.empty()) {
    // Voxel value n for the n-th region (at most 255); a .nrrd is written slab by slab.
    std::vector<const Region*> regions{&loaded.region};
    std::vector<uint8_t> labels{1};
    for (size_t n = 0; n < loaded.more_regions.size(); ++n) {
      regions.push_back(&loaded.more_regions[n]);
      labels.push_back(static_cast<uint8_t>(std::min<size_t>(n + 2, 255)));
    }
    write_region_labels(regions, labels, outputs.stage(o.output_mask));
  }
  if (!o.json_report.empty()) {
    const Geometry& g = loaded.scan.geometry;
    nlohmann::json j;
    j["format"] = "skelnav-region-report";
    j["version"] = 1;
    j["input"] = o.input;
    j["mode"] = loaded.mode;
    j["options"] = {{"mask", o.region.mask_path},
                    {"label", o.region.label ? nlohmann::json(*o.region.label) : nlohmann::json(nullptr)},
                    {"threshold", o.region.threshold},
                    {"seed_ijk", o.region.seed_ijk},
                    {"seed_mm", o.region.seed_mm},
                    {"airway", o.region.airway},
                    {"airway_window", loaded.airway_window},
                    {"connectivity", connectivity_of(o.region)},
                    {"auto_lumen", o.region.auto_lumen},
                    {"air_max_hu", o.region.air_max_hu},
                    {"all_components", o.region.all_components},
                    {"min_component_voxels", o.region.min_component_voxels},
                    {"series", o.region.series_uid}};
    j["volume"] = {{"dims", g.dims},
                   {"spacing", {g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z}},
                   {"origin", {g.origin_mm.x, g.origin_mm.y, g.origin_mm.z}},
                   {"direction", g.direction}};
    j["components"] = nlohmann::json::array();
    for (const auto& c : loaded.components) j["components"].push_back(to_json(c));
    j["selected"] = nlohmann::json::array();
    for (const auto& c : loaded.selected) j["selected"].push_back(to_json(c));
    j["region_voxels"] = total;
    j["mask"] = o.output_mask;
    write_file_atomically(outputs.stage(o.json_report), [&](const std::filesystem::path& tmp) {
      std::ofstream f(tmp);
      f << j.dump(2) << "\n";
      f.close();
      if (!f) throw InputError("cannot write " + o.json_report + "; check that the folder is writable");
    });
  }
  outputs.publish();
  if (!o.output_mask.empty()) say(o.common, "wrote " + o.output_mask);
  if (!o.json_report.empty()) say(o.common, "wrote " + o.json_report);
}

}  // namespace

void add_region_command(CLI::App& app) {
  auto options = std::make_shared<RegionCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "region", "Build the navigable region (mask, threshold + seed, airway + seed, or automatic lumen) and report its components");
  sub->add_option("input", options->input, "The scan: a DICOM folder, .nii/.nii.gz, .nrrd/.nhdr or .mha/.mhd")
      ->required();
  sub->add_option("-o,--output", options->output_mask,
                  "Write the region mask (uint8, scan grid): .nrrd, .nhdr, .nii, .nii.gz, .mha or .mhd");
  sub->add_option("--json", options->json_report, "Write the component report as JSON");
  add_region_options(*sub, options->region);
  add_common_options(*sub, options->common);
  sub->callback([options] { run_region(*options); });
}

}  // namespace skelnav::cli
