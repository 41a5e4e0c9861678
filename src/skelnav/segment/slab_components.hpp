#pragma once
// Connected components (6- or 26-connectivity) of a selection that arrives slab by slab (a
// slab: consecutive slices along k, e.g. as a file is decoded), without a scan-sized array:
// the selection is kept as runs along x (a run: consecutive selected voxels of one row), and
// runs that touch, in the same slice or across a slice face (a slab face included), are
// joined by union-find.
//
// Same answer as label_components + flood_component (components.hpp) on the whole scan:
// components labelled 1, 2, ... in scan order of their first voxels (the root of a component
// is its first run: unions keep the lower run), with the same reports (voxels, box, first
// voxel, border, ml), and region_of gives region_from_scan_indices' Region (padding 1).
//
// Cost: O(scan voxels) to find the runs of each slab (the caller's selection bytes), then
// O(runs) time and 24 bytes a run (at most one run per two selected voxels; a tube of radius
// r has about one run per 1.6 r voxels). Serial; deterministic.

#include <cstdint>
#include <functional>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/segment/components.hpp"

namespace skelnav {

class SlabComponents {
 public:
  /// connectivity: 6 or 26 (anything else: std::invalid_argument, a programmer error).
  SlabComponents(const Geometry& scan, int connectivity);

  /// The selection (nonzero: selected) of slices [k0, k0 + slices), x fastest, then y, then
  /// the slice; k0 must follow the previous slab (std::invalid_argument otherwise).
  void add_slab(int64_t k0, int64_t slices, const uint8_t* selected);

  /// Every component, ordered by label (label_components' answer). Valid once every slice was
  /// added (std::logic_error otherwise). No selected voxel: empty.
  std::vector<ComponentReport> components() const;

  /// The Region (padding 1) of the component with this label, one of components().
  Region region_of(const ComponentReport& component) const;

  /// The label (as components() numbers them) of the component holding scan voxel ijk, 0 when
  /// the voxel is not selected. Cost: O(runs).
  int64_t label_at(const Index3& ijk) const;

  /// Calls f(start, length, label) for every run in scan order (start: the scan linear index of
  /// its first voxel; label: as components() numbers them).
  void for_each_run(const std::function<void(int64_t start, int64_t length, int64_t label)>& f) const;

  int64_t run_count() const { return static_cast<int64_t>(runs_.size()); }
  int64_t memory_bytes() const;

 private:
  struct Run {
    int64_t start;   // scan linear index of its first voxel
    int32_t i0;      // its first voxel's i
    int32_t length;  // voxels
  };
  int64_t find(int64_t run) const;
  void unite(int64_t a, int64_t b);
  void join_rows(int64_t row_begin, int64_t row_end, int64_t other_begin, int64_t other_end, int64_t reach);
  // Labels of every run (1-based, by root order) and the roots' count.
  std::vector<int64_t> labels(int64_t& count) const;

  Geometry scan_;
  int connectivity_;
  int64_t next_k_ = 0;
  std::vector<Run> runs_;
  mutable std::vector<int64_t> parent_;  // union-find over runs (path halving in find)
  std::vector<int64_t> prev_rows_, rows_;  // run index where each row of the previous / current slice begins (ny + 1)
};

}  // namespace skelnav
