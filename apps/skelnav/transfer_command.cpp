// skelnav transfer PRESET -o FILE.tf.json
// Writes a transfer-function preset as JSON (render/transfer_function_json.hpp), to edit and
// pass to render, flythrough or skelnav-view with --transfer: for scans whose values the
// presets do not fit (MR, an unusual wall), or a look of one's own.

#include "cli_common.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/render/transfer_function_json.hpp"
#include "subcommands.hpp"

namespace skelnav::cli {
namespace {

struct TransferCommandOptions {
  std::string preset;
  std::string output;
  CommonOptions common;
};

void run_transfer(const TransferCommandOptions& o) {
  if (!o.output.ends_with(".json")) throw InputError("-o " + o.output + ": give a name ending in .json, e.g. wall.tf.json");
  check_outputs({o.output}, o.common);
  write_transfer_function_json(preset_transfer_function(parse_transfer_preset(o.preset)), o.output);
  say(o.common, "wrote " + o.output + " (preset " + o.preset + "; edit it and pass it with --transfer)");
}

}  // namespace

void add_transfer_command(CLI::App& app) {
  auto o = std::make_shared<TransferCommandOptions>();
  CLI::App* sub = app.add_subcommand("transfer", "Write a transfer-function preset as JSON, to edit and use with --transfer");
  sub->add_option("preset", o->preset, "endoluminal | biopsy | bone | soft")
      ->required()
      ->check(CLI::IsMember({"endoluminal", "biopsy", "bone", "soft"}));
  sub->add_option("-o,--output", o->output, "Transfer function file (*.json)")->required();
  add_common_options(*sub, o->common);
  sub->callback([o]() { run_transfer(*o); });
}

}  // namespace skelnav::cli
