#pragma once
// Transfer functions as JSON files, for scans whose values the presets do not fit (MR, CT with
// an unusual wall, a look of one's own). `skelnav transfer PRESET -o F.tf.json` writes a preset
// to start from; `--transfer F.tf.json` (render, flythrough, skelnav-view) reads it.
//
//   {"format": "skelnav-transfer-function", "version": 1,
//    "points": [{"value": -1024, "rgb": [0, 0, 0], "opacity": 0}, ...],   // scan units (HU for CT)
//    "material": {"ambient": 0.25, "diffuse": 0.75, "specular": 0.25, "shininess": 24,
//                 "surface_gradient_per_mm": 100},                         // optional
//    "unit_distance_mm": 1}                                                // optional
//
// "opacity" is per unit_distance_mm of tissue (transfer_function.hpp); "material" fields left
// out keep PhongMaterial's defaults.

#include <filesystem>

#include "skelnav/render/transfer_function.hpp"

namespace skelnav {

/// Reads a transfer-function file. Throws InputError naming the file and what is wrong (not
/// JSON, not this format, a point without value/rgb/opacity, values out of range).
TransferFunction read_transfer_function_json(const std::filesystem::path& path);

/// Writes tf's points, material and unit distance (atomically: no partial file on failure).
void write_transfer_function_json(const TransferFunction& tf, const std::filesystem::path& path);

}  // namespace skelnav
