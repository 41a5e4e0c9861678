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
#include <memory>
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

/// region_from_mask on a mask that arrives slab by slab (io's read_scan_slabs or
/// read_label_slabs feed it), so the mask never exists as a whole: the same Segmentation
/// (components, labels, selection, Regions) and the same errors, from the selected voxels' runs
/// (segment/slab_components.hpp). Float slabs are tested as region_from_mask(ScalarVolume)
/// tests, int64 ones as region_from_mask(LabelVolume); give one kind only (the small integer
/// kinds count as int64).
/// Cost: O(mask voxels) time; memory: one slab of bytes plus 24 bytes a run of the selection.
class MaskRegionSlabs {
 public:
  MaskRegionSlabs(const Geometry& mask_grid, const MaskOptions& options = {});
  ~MaskRegionSlabs();
  MaskRegionSlabs(const MaskRegionSlabs&) = delete;
  MaskRegionSlabs& operator=(const MaskRegionSlabs&) = delete;
  /// Slices [k0, k0 + slices), x fastest; slabs in order from slice 0.
  void add_slab(int64_t k0, int64_t slices, const float* values);
  void add_slab(int64_t k0, int64_t slices, const int64_t* values);
  /// A file's own 8- and 16-bit integers (no scaling): tested as their float or int64 values
  /// would be, without converting each voxel.
  void add_slab(int64_t k0, int64_t slices, const uint8_t* values);
  void add_slab(int64_t k0, int64_t slices, const int8_t* values);
  void add_slab(int64_t k0, int64_t slices, const uint16_t* values);
  void add_slab(int64_t k0, int64_t slices, const int16_t* values);
  /// Once every slice was added: region_from_mask's answer, or its InputError.
  Segmentation finish();
  int64_t memory_bytes() const;

 private:
  template <class T>
  void add(int64_t k0, int64_t slices, const T* values);
  struct State;
  Geometry grid_;
  MaskOptions options_;
  std::unique_ptr<State> state_;
};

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

/// region_from_seed or auto_lumen on a scan that arrives slab by slab (read_scan_slabs' floats),
/// so the scan never exists as a whole: the same Segmentation and errors, from the runs of the
/// window's (or the air's) voxels (segment/slab_components.hpp). The options' errors (an empty
/// window, a seed outside the volume) are thrown by the constructor, before any slab.
/// NaN or infinite voxels are read by the CLI as the scan's lowest or highest value, which only
/// the whole scan tells: finish() then gives nullopt, and the caller segments the whole scan.
/// Cost: O(scan voxels) time; memory: one slab of bytes plus 24 bytes a run of the selection
/// (air around a patient is a few runs a row).
class ScanRegionSlabs {
 public:
  ScanRegionSlabs(const Geometry& scan, const SeedOptions& seed);
  ScanRegionSlabs(const Geometry& scan, const AutoLumenOptions& options);
  ~ScanRegionSlabs();
  ScanRegionSlabs(const ScanRegionSlabs&) = delete;
  ScanRegionSlabs& operator=(const ScanRegionSlabs&) = delete;
  /// Slices [k0, k0 + slices), x fastest; slabs in order from slice 0.
  void add_slab(int64_t k0, int64_t slices, const float* values);
  /// Once every slice was added: region_from_seed's or auto_lumen's answer (or its InputError).
  std::optional<Segmentation> finish();

 private:
  struct State;
  Geometry grid_;
  std::optional<SeedOptions> seed_;
  std::optional<AutoLumenOptions> air_;
  std::unique_ptr<State> state_;
};

/// "ijk (12,3,4)-(40,50,60)" style one-line description of a component.
std::string describe_component(const ComponentReport& c);

}  // namespace skelnav
