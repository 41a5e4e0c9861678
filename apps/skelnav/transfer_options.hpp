#pragma once
// --preset and --transfer of the programs that render (render, flythrough, skelnav-view): a named preset or a
// transfer-function file (skelnav/render/transfer_function_json.hpp), not both.

#include <CLI/CLI.hpp>
#include <string>

#include "skelnav/render/transfer_function.hpp"

namespace skelnav::cli {

struct TransferOptions {
  std::string preset = "endoluminal";
  std::string file;  // --transfer; empty: the preset
  /// What the frames' summaries call it: the preset's name or the file.
  std::string name() const { return file.empty() ? preset : file; }
};

void add_transfer_options(CLI::App& sub, TransferOptions& options);

/// The file's transfer function when given (InputError naming what is wrong), else the preset's.
TransferFunction chosen_transfer_function(const TransferOptions& options);

}  // namespace skelnav::cli
