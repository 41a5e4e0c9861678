#include "transfer_options.hpp"

#include "skelnav/render/transfer_function_json.hpp"

namespace skelnav::cli {

void add_transfer_options(CLI::App& sub, TransferOptions& options) {
  CLI::Option* preset = sub.add_option("--preset", options.preset, "Transfer function (default endoluminal)")
                            ->check(CLI::IsMember({"endoluminal", "biopsy", "bone", "soft"}));
  sub.add_option("--transfer", options.file,
                 "Transfer function file (*.json) instead of a preset; `skelnav transfer PRESET -o F.json` writes one "
                 "to start from (for MR or a wall the presets do not fit)")
      ->excludes(preset);
}

TransferFunction chosen_transfer_function(const TransferOptions& options) {
  if (!options.file.empty()) return read_transfer_function_json(options.file);
  return preset_transfer_function(parse_transfer_preset(options.preset));
}

}  // namespace skelnav::cli
