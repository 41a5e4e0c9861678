#pragma once
// Regions of a label volume held in someone else's memory (a NumPy array), without a
// scan-sized copy: one pass finds every label's voxel count and bounding box; a label's
// region is then built from its box alone (a crop), and placed back on the whole volume's
// grid, so it is exactly the Region that region_from_mask (navigable_region.hpp) gives on the
// whole volume with that label: the same voxels, box, components and their order.
// The Python layer's entry point (skelnav.skeletonize, skelnav.skeletonize_labels).
//
// Voxels: x fastest (voxels[i + nx * (j + ny * k)]), one of a closed set of integer types
// (bool is uint8); 64-bit unsigned values above 2^63 - 1 are taken as their int64 bits.
//
// Cost: label_extents, label_voxels and nonzero_extent: one pass over the volume, O(voxels)
// time, one LabelExtent per label present (a map while scanning, one lookup per run of equal
// values); label_voxels also keeps every run of a label (16 bytes a run). label_region from a
// LabelExtent: O(box voxels) time to read the box; from LabelVoxels: O(label voxels) time
// (the box is not read again); then one bit per box voxel (membership), O(runs along x) union-
// find work for the components, and 8 bytes per voxel of the components kept. label_voxels
// runs over ctx.threads, the rest serially; label_region calls on different labels may run
// concurrently (they only read the voxels).
// Inputs are not modified.

#include <array>
#include <cstdint>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/segment/navigable_region.hpp"

namespace skelnav {

enum class LabelType { kUint8, kInt8, kUint16, kInt16, kUint32, kInt32, kUint64, kInt64 };

/// A read-only view of a label volume: voxel (i, j, k) is the value of `type` at
/// voxels + i * strides[0] + j * strides[1] + k * strides[2] (in elements, not bytes; any
/// order, e.g. a C-ordered NumPy array indexed [i, j, k]); strides {0, 0, 0}: x fastest and
/// contiguous. Every pass below walks the memory in its own order (the smallest stride
/// innermost), so no layout needs a copy.
struct LabelVolumeView {
  const void* voxels = nullptr;
  LabelType type = LabelType::kUint8;
  Geometry geometry;
  std::array<int64_t, 3> strides{0, 0, 0};
};

/// One label's voxels (label 0 = "every nonzero voxel" for nonzero_extent).
struct LabelExtent {
  int64_t label = 0;
  int64_t voxels = 0;
  Index3 min_ijk{0, 0, 0};  // inclusive bounding box (scan voxel indices)
  Index3 max_ijk{0, 0, 0};
};

/// Every nonzero label present, ascending, with its count and box: one pass.
std::vector<LabelExtent> label_extents(const LabelVolumeView& volume);

/// `length` voxels of one label from scan voxel `first` (linear index) along LabelVoxels::axis.
struct LabelRun {
  int64_t first = 0;
  int32_t length = 0;
};

/// One label's count, box and runs (along the axis of the view's smallest stride, in the
/// order the pass met them).
struct LabelVoxels {
  LabelExtent extent;
  int axis = 0;
  std::vector<LabelRun> runs;
};

/// label_extents with every label's runs: the same one pass, so that label_region need not
/// read a label's box again (many labels with large, sparse boxes: tubes across a volume).
/// Over ctx.threads (slabs of the volume; the same result for any thread count).
std::vector<LabelVoxels> label_voxels(const LabelVolumeView& volume, const RunContext& ctx = {});

/// The count and box of all nonzero voxels (label 0 in the result); voxels 0 when there are none.
LabelExtent nonzero_extent(const LabelVolumeView& volume);

/// The segmentation region_from_mask(volume, options) would give (the same components, found
/// and chosen as it finds and chooses them: 26- or 6-connected, largest first, ties by scan
/// order), from the box of `extent` only, at one bit per box voxel: with options.label, the voxels equal to it (extent from label_extents); without, every
/// nonzero voxel (extent from nonzero_extent). Regions and component reports are on
/// volume.geometry. Throws InputError as region_from_mask does (no voxel: empty mask or label
/// absent; no component large enough).
/// Every nonzero voxel as one Region (all components together, padding 1), built from their box
/// only; Region::from_mask of the whole volume gives the same. For the DFB of a whole mask.
Region nonzero_region(const LabelVolumeView& volume);

Segmentation label_region(const LabelVolumeView& volume, const LabelExtent& extent, const MaskOptions& options);
/// The same from a label's runs (label_voxels; options.label must be its label); the volume
/// gives only the geometry.
Segmentation label_region(const LabelVolumeView& volume, const LabelVoxels& voxels, const MaskOptions& options);

}  // namespace skelnav
