#pragma once
// The "no wall" check of the command-line tools (issue 26): a region whose inside is not air
// (render/lumen_contents.hpp: the median of the scan over the region above -500 HU, e.g. an
// organ mask around stool or fluid such as TotalSegmentator's colon) has no wall an
// endoluminal view shows.
//   - render, flythrough: a warning on stderr, and the translucent soft preset in place of the
//     default endoluminal one unless --preset or --transfer chose the transfer function (as the
//     navigator does);
//   - coverage: refused (InputError, exit status 2) unless --allow-non-air, since its figure
//     would count a wall that the frames never show.
// Cost: lumen_contents' (O(region voxels), at most 10^6 values sorted). The scan must hold
// intensities (ScanNeed::intensities) on the region's grid.

#include <string>

#include "skelnav/core/region.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/render/lumen_contents.hpp"
#include "transfer_options.hpp"

namespace skelnav::cli {

/// render and flythrough: prints "skelnav: warning: ..." when the inside is not air, and returns
/// the transfer options to render with (`options`, or the soft preset when `chosen` is false
/// and the inside is not air).
TransferOptions warn_if_not_air(const ScalarVolume& scan, const Region& region, const TransferOptions& options,
                                bool chosen);

/// coverage: throws InputError naming the median, what it means and what to do when the
/// inside is not air and `allowed` is false. Returns the contents (for the report).
LumenContents refuse_coverage_if_not_air(const ScalarVolume& scan, const Region& region, bool allowed);

}  // namespace skelnav::cli
