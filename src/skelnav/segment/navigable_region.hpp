#pragma once
// The navigable region (paper §1: "one continuous navigable region; otherwise one DFB
// field per region") from a scan or a mask, in three modes:
//   region_from_mask   nonzero voxels (or voxels equal to a label) of a mask/label volume
//   region_from_seed   threshold window LO..HI + a seed voxel -> the component holding it
//   auto_lumen         air (<= air_max, default -800 HU) not touching the scan border
//
// Several components are never merged silently: the result lists every component
// found (components, by label = scan order of first voxels) and returns the selected
// ones as separate Regions (one DFB field per region), largest first (ties: lower
// label). By default only the largest is selected; with all_components every component
// of at least min_component_voxels voxels. regions[0] is always the largest.
//
// Cost: region_from_mask and auto_lumen walk the whole scan once (O(scan voxels) time,
// one bit per voxel), then flood each selected component again to collect it.
// region_from_seed floods only the seeded component: its cost follows the component,
// not the scan (see voxels_tested). Serial; output independent of any thread count.
// Inputs are not modified.
//
// Errors (InputError, with what to do): empty mask, label absent, seed outside the
// volume, seed value outside the window, window selecting nothing, no air component
// inside the body, no component large enough.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/segment/components.hpp"

namespace skelnav {

struct Segmentation {
  std::vector<Region> regions;              // selected components, largest first; never empty
  std::vector<ComponentReport> selected;    // parallel to regions
  std::vector<ComponentReport> components;  // every component found, by label (seed mode: the seeded one)
  int64_t voxels_tested = 0;                // predicate evaluations (work counter)
};

struct ComponentChoice {
  int connectivity = 26;  // 6 or 26
  bool all_components = false;
  int64_t min_component_voxels = 1;  // with all_components: smaller components are reported, not kept
};

struct MaskOptions {
  std::optional<int64_t> label;         // none: every nonzero voxel
  ComponentChoice choice;
  std::string name = "the mask";        // used in messages ("mask colon.nii.gz")
};

/// Region of a mask volume: voxels != 0 (NaN counts as 0), or == label.
Segmentation region_from_mask(const ScalarVolume& mask, const MaskOptions& options = {});
/// The same for an integer label image, its labels compared exactly (any int64 value).
Segmentation region_from_mask(const LabelVolume& labels, const MaskOptions& options = {});

struct SeedOptions {
  float lo = -1024, hi = -900;   // inclusive window, scan units (HU for CT)
  Index3 seed_ijk{0, 0, 0};
  int connectivity = 26;
};

/// The connected component of voxels in [lo, hi] that holds the seed.
Segmentation region_from_seed(const ScalarVolume& scan, const SeedOptions& options);

/// The voxel whose centre is nearest a physical point (mm, LPS); InputError when the
/// point lies outside the scan (more than half a voxel beyond its border voxels).
Index3 seed_ijk_from_mm(const Geometry& scan, const Vec3& xyz_mm);

struct AutoLumenOptions {
  /// Air: voxels <= air_max (HU). -800 HU separates air (about -1000) from lung
  /// parenchyma's partial volume and soft tissue with margin, and is the usual
  /// CT-colonography lumen threshold.
  float air_max = -800;
  ComponentChoice choice{26, false, 1000};
};

/// Air inside the body: components of air that touch a face of the scan (air around
/// the patient, and the padding outside the reconstruction circle) are dropped.
Segmentation auto_lumen(const ScalarVolume& scan, const AutoLumenOptions& options = {});

/// "ijk (12,3,4)-(40,50,60)" style one-line description of a component.
std::string describe_component(const ComponentReport& c);

}  // namespace skelnav
