#include "lumen_check.hpp"

#include <cstdio>

#include "skelnav/core/error.hpp"

namespace skelnav::cli {

TransferOptions warn_if_not_air(const ScalarVolume& scan, const Region& region, const TransferOptions& options,
                                bool chosen) {
  const LumenContents contents = lumen_contents(scan, region);
  if (contents.air || contents.sampled == 0) return options;
  TransferOptions out = options;
  std::string what;
  if (chosen) {
    what = "rendering with " + options.name() + " as asked";
  } else {
    out.preset = "soft";
    out.file.clear();
    what = "rendering with --preset soft instead of endoluminal (give --preset or --transfer to choose)";
  }
  std::fprintf(stderr, "skelnav: warning: %s; %s\n", lumen_warning(contents).c_str(), what.c_str());
  return out;
}

LumenContents refuse_coverage_if_not_air(const ScalarVolume& scan, const Region& region, bool allowed) {
  const LumenContents contents = lumen_contents(scan, region);
  if (contents.air || contents.sampled == 0 || allowed) return contents;
  char text[700];
  std::snprintf(text, sizeof text,
                "the region's inside is not air (median %.0f HU of %lld region voxels sampled, above %.0f HU: an organ mask around "
                "stool, fluid or tissue), so an endoluminal view shows no wall there and a percentage of the wall "
                "\"seen\" would mean nothing. Give the region of an air-filled lumen (an insufflated CT colonography: "
                "--auto-lumen, or --threshold -1024:-500 --seed I,J,K), or pass --allow-non-air if the scan's values "
                "are not HU (MR) and its wall is visible",
                contents.median_hu, static_cast<long long>(contents.sampled), contents.air_limit_hu);
  throw InputError(text);
}

}  // namespace skelnav::cli
