#include "region_choice.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/segment/airway_region.hpp"
#include "skelnav/segment/fill_holes.hpp"
#include "skelnav/segment/navigable_region.hpp"

namespace skelnav::viewer {

namespace {

std::string ijk_text(const Index3& q) {
  std::string text = "(";  // (appended step by step: GCC 12 warns falsely on "(" + string)
  text += std::to_string(q[0]) + "," + std::to_string(q[1]) + "," + std::to_string(q[2]) + ")";
  return text;
}

std::string size_text(const Region& r) {
  const Vec3 s = r.scan_geometry().spacing_mm;
  const double ml = static_cast<double>(r.size()) * s.x * s.y * s.z / 1000.0;
  char text[96];
  std::snprintf(text, sizeof text, "%lld voxels (%.1f ml)", static_cast<long long>(r.size()), ml);
  return text;
}

ChosenRegion from_seed(const ScalarVolume& scan, const Index3& seed, const RunContext& ctx) {
  const Geometry& g = scan.geometry;
  if (!g.contains(seed))
    throw InputError("seed " + ijk_text(seed) + " lies outside the scan (" + std::to_string(g.dims[0]) + "x" +
                     std::to_string(g.dims[1]) + "x" + std::to_string(g.dims[2]) + " voxels)");
  const float value = scan.at(seed);
  AirwayOptions ao;
  ao.seed_ijk = seed;
  if (!(value <= ao.max_upper_hu))
    throw InputError("the voxel " + ijk_text(seed) + " holds " + number_text(value) + " HU, not air (above " +
                     number_text(ao.max_upper_hu) +
                     " HU): click in the lumen's air (dark on the lung window), or use \"all air inside the body\" or "
                     "\"region from a mask file\"");
  ctx.report("airway search", 0.0);
  AirwayResult airway = airway_from_seed(scan, ao);
  ctx.report("airway search", 1.0);
  ChosenRegion out;
  if (airway.leak.found) {
    out.region = std::move(airway.segmentation.regions.front());
    out.mode = "airway";
    out.source_side = SourceSide::kHighestSlice;
    out.description = "airway from seed " + ijk_text(seed) + ": " + airway.description + "; " + size_text(out.region);
    return out;
  }
  SeedOptions so;
  so.seed_ijk = seed;
  so.lo = std::numeric_limits<float>::lowest();
  so.hi = std::max(-800.0f, value);
  so.connectivity = 26;
  Segmentation s = region_from_seed(scan, so);
  HoleFillResult filled = fill_region_holes(s.regions.front());
  out.region = std::move(filled.region);
  out.mode = "air component";
  out.source_side = SourceSide::kLowestSlice;
  out.description = "air (<= " + number_text(so.hi) + " HU) connected to seed " + ijk_text(seed) +
                    " (no airway: the air does not border lung parenchyma), " + size_text(out.region);
  if (filled.filled_voxels > 0) out.description += ", " + std::to_string(filled.filled_voxels) + " hole voxels closed";
  return out;
}

}  // namespace

std::string describe_choice(const RegionChoice& c) {
  switch (c.kind) {
    case RegionChoiceKind::kSeed: return "seed " + ijk_text(c.seed_ijk);
    case RegionChoiceKind::kAutoLumen: return "all air inside the body";
    case RegionChoiceKind::kMaskFile: return "mask " + c.mask_path;
  }
  return "?";
}

ChosenRegion choose_region(const ScalarVolume& scan, const RegionChoice& c, const RunContext& ctx) {
  if (c.kind == RegionChoiceKind::kSeed) return from_seed(scan, c.seed_ijk, ctx);
  ChosenRegion out;
  out.source_side = SourceSide::kLowestSlice;
  if (c.kind == RegionChoiceKind::kAutoLumen) {
    ctx.report("auto lumen", 0.0);
    Segmentation s = auto_lumen(scan, AutoLumenOptions{});
    HoleFillResult filled = fill_region_holes(s.regions.front());
    out.region = std::move(filled.region);
    out.mode = "auto-lumen";
    out.description = "all air (<= -800 HU) inside the body, the largest of " + std::to_string(s.components.size()) +
                      " components, " + size_text(out.region);
    ctx.report("auto lumen", 1.0);
    return out;
  }
  if (c.mask_path.empty() || !std::filesystem::exists(c.mask_path))
    throw InputError("mask file \"" + c.mask_path + "\" does not exist; type the path of a mask on this scan's grid");
  ctx.report("mask", 0.0);
  const ScalarVolume mask = read_scan(c.mask_path, {}, ctx);
  if (!same_grid(mask.geometry, scan.geometry, 1e-3))
    throw InputError("mask " + c.mask_path + " is not on the scan's grid (dims, spacing, origin or direction differ); "
                     "resample it onto the scan");
  MaskOptions mo;
  mo.name = "mask " + std::filesystem::path(c.mask_path).filename().string();
  Segmentation s = region_from_mask(mask, mo);
  out.region = std::move(s.regions.front());
  out.mode = "mask";
  out.description = mo.name + ", the largest of " + std::to_string(s.components.size()) + " components, " +
                    size_text(out.region);
  ctx.report("mask", 1.0);
  return out;
}

}  // namespace skelnav::viewer
