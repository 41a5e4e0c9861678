#pragma once
// The navigable region chosen in the window (no region options on the command line): a
// click on a slice seeds it, or a button asks for every air pocket inside the body, or for a
// mask file. Works on the scan the window shows already (nothing is read again but a mask).
//
//   seed        the voxel must be air (at most max_upper_hu of the airway search, -500 HU).
//               The airway search (segment/airway_region.hpp airway_from_seed: a water level
//               rising from the seed) runs first: when it finds a leak (the level pours into
//               lung parenchyma through the bronchial walls) the seed is in an airway, and its
//               region (the window below the leak, 6-connected, holes filled) is taken, the
//               source at the highest slice (the trachea leaves the top of a chest CT). Without
//               a leak the seed is in some other air (a colon): the 26-connected component of
//               air (<= -800 HU, auto-lumen's air, or the seed's own value if higher) holding
//               it, enclosed holes filled, the source at the lowest slice (the rectum).
//   auto lumen  segment/navigable_region.hpp auto_lumen (air <= -800 HU not touching the scan's
//               border, the largest component), holes filled; source at the lowest slice.
//   mask file   its nonzero voxels (the largest 26-connected component), on the scan's grid;
//               source at the lowest slice.
// A source side given on the command line (--source-side) overrides the mode's.
//
// Cost: the airway search pops about twice the airway's voxels (never the lungs); the colon
// case floods the seeded component twice (search, then window); auto lumen one pass over
// the scan. Serial; deterministic. InputError with what to do (seed off the scan, not air,
// mask on another grid or empty).

#include <optional>
#include <string>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/skeleton/skeletonize.hpp"  // SourceSide

namespace skelnav::viewer {

enum class RegionChoiceKind { kSeed, kAutoLumen, kMaskFile };

struct RegionChoice {
  RegionChoiceKind kind = RegionChoiceKind::kSeed;
  Index3 seed_ijk{0, 0, 0};   // kSeed
  std::string mask_path;      // kMaskFile
};

struct ChosenRegion {
  Region region;
  std::string mode;           // "airway", "air component", "auto-lumen", "mask"
  SourceSide source_side = SourceSide::kLowestSlice;
  std::string description;    // one line or more: how it was chosen and its size
};

/// The region of a choice on `scan` (see the file comment).
ChosenRegion choose_region(const ScalarVolume& scan, const RegionChoice& choice, const RunContext& ctx = {});

/// "seed (i,j,k)", "all air inside the body", "mask FILE".
std::string describe_choice(const RegionChoice& choice);

}  // namespace skelnav::viewer
