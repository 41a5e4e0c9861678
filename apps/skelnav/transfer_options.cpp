#include "transfer_options.hpp"

#include <cmath>
#include <cstdio>

#include "skelnav/core/number_text.hpp"
#include "skelnav/render/transfer_function_json.hpp"

namespace skelnav::cli {

void add_transfer_options(CLI::App& sub, TransferOptions& options) {
  CLI::Option* preset = sub.add_option("--preset", options.preset, "Transfer function (default endoluminal)")
                            ->check(CLI::IsMember({"endoluminal", "biopsy", "bone", "soft"}))
                            ->each([&options](const std::string&) { options.chosen = true; });
  sub.add_option("--transfer", options.file,
                 "Transfer function file (*.json) instead of a preset; `skelnav transfer PRESET -o F.json` writes one "
                 "to start from (for MR or a wall the presets do not fit)")
      ->excludes(preset)
      ->each([&options](const std::string&) { options.chosen = true; });
}

TransferFunction chosen_transfer_function(const TransferOptions& options) {
  if (!options.file.empty()) return read_transfer_function_json(options.file);
  return preset_transfer_function(parse_transfer_preset(options.preset));
}

void note_if_camera_in_opaque(const ScalarVolume& scan, const TransferFunction& transfer, const Vec3& position_mm,
                              const TransferOptions& options) {
  const Vec3 ijk = scan.geometry.mm_to_index(position_mm);
  int64_t v[3];
  for (int a = 0; a < 3; ++a) {
    v[a] = std::llround(ijk[a]);
    if (v[a] < 0 || v[a] >= scan.geometry.dims[a]) return;  // validate_pose says what is wrong
  }
  const float value = scan.at(v[0], v[1], v[2]);
  // Half the light gone within one unit distance: the frame shows that material and little else.
  const float opacity = transfer.at(value)[3];
  if (!(opacity >= 0.5f)) return;
  std::fprintf(stderr,
               "skelnav: note: the scan holds %s at the camera, which %s makes nearly opaque (opacity %s per %s mm): "
               "the frame will show little but that. Is the region air? A lumen that is not (a colon CT without "
               "insufflation) needs a translucent preset such as --preset soft, or a --transfer file\n",
               number_text(value, 4).c_str(), options.name().c_str(), number_text(opacity, 2).c_str(),
               number_text(transfer.unit_distance_mm, 3).c_str());
}

}  // namespace skelnav::cli
