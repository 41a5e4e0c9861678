#pragma once
// --preset and --transfer of the programs that render (render, flythrough, skelnav-view): a named preset or a
// transfer-function file (skelnav/render/transfer_function_json.hpp), not both.

#include <CLI/CLI.hpp>
#include <string>

#include "skelnav/core/volume.hpp"
#include "skelnav/render/transfer_function.hpp"

namespace skelnav::cli {

struct TransferOptions {
  std::string preset = "endoluminal";
  std::string file;  // --transfer; empty: the preset
  bool chosen = false;  // --preset or --transfer was given (the non-air check keeps it: lumen_check.hpp)
  /// What the frames' summaries call it: the preset's name or the file.
  std::string name() const { return file.empty() ? preset : file; }
};

void add_transfer_options(CLI::App& sub, TransferOptions& options);

/// The file's transfer function when given (InputError naming what is wrong), else the preset's.
TransferFunction chosen_transfer_function(const TransferOptions& options);

/// A note on stderr when the scan at the camera is nearly opaque under `transfer` (opacity 0.5
/// or more per unit distance): the frame would be one flat colour (a region that is not air, such as a collapsed colon
/// segmented from a CT without insufflation, under the endoluminal preset).
void note_if_camera_in_opaque(const ScalarVolume& scan, const TransferFunction& transfer, const Vec3& position_mm,
                              const TransferOptions& options);

}  // namespace skelnav::cli
