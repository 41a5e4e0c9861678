#pragma once
// What fills a navigable region: air (a lumen the endoluminal transfer function shows as empty
// space with a wall around it) or something else (an organ mask whose inside is stool, fluid or
// tissue: the endoscopic view is then a flat field and a fly-through "sees" no wall at all).
// The test: the median of the scan's values over the region's voxels against air_limit_hu
// (default -500 HU, halfway between air at -1000 and water at 0; the TotalSegmentator colon's
// inside has a median of about -46 HU, an air lumen about -1000).
// Cost: O(region voxels) time (at most max_samples values are gathered, every n-th voxel in
// region order), O(samples) memory. Deterministic. An empty region: voxels 0, air false.

#include <cstdint>
#include <string>

#include "skelnav/core/region.hpp"
#include "skelnav/core/volume.hpp"

namespace skelnav {

struct LumenContents {
  double median_hu = 0;     // median of the sampled values (scan units)
  int64_t sampled = 0;      // values the median was taken over
  bool air = false;         // median_hu <= air_limit_hu
  double air_limit_hu = -500;
};

/// `region` must lie on `scan`'s grid (its scan geometry's dims equal the scan's).
LumenContents lumen_contents(const ScalarVolume& scan, const Region& region, double air_limit_hu = -500,
                             int64_t max_samples = 1'000'000);

/// "" for air; else a sentence for the user saying the inside is not air, what that means for
/// the endoscopic view and coverage, and what to do.
std::string lumen_warning(const LumenContents& contents);

}  // namespace skelnav
