#pragma once
// The navigable region in compact form (DESIGN: "work on the bounding box").
//
// The region lives in a box: the bounding box of its voxels grown by `padding`
// (at least one) non-region voxels on every side, so every region voxel has all
// 26 neighbours inside the box. The box may reach past the scan's border; those
// voxels are outside the region, which is what "outside the volume counts as
// outside" needs.
//
// Membership is one bit per box voxel plus a prefix count per 64-bit word, so
// box index -> region index is O(1). Region voxels are numbered 0..size()-1 in
// ascending box linear index; per-voxel data of the region (DFB, DFS, parents)
// is a plain std::vector indexed by region index.
//
// Memory: size() * 8 bytes (box indices) + box voxels / 8 * 2 bytes.

#include <cstdint>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/volume.hpp"

namespace skelnav {

class Region {
 public:
  Region() = default;

  /// Region of the nonzero voxels of `mask` (a scan-sized volume).
  static Region from_mask(const MaskVolume& mask, int padding = 1);
  /// Region from box placement and ascending box linear indices of its voxels.
  static Region from_box_indices(const Geometry& scan, const Index3& box_min_ijk, const Index3& box_dims,
                                 std::vector<int64_t> box_indices);

  int64_t size() const { return static_cast<int64_t>(box_indices_.size()); }
  bool empty() const { return box_indices_.empty(); }

  const Geometry& scan_geometry() const { return scan_; }
  /// Geometry of the box as its own grid (same spacing and direction, shifted origin).
  const Geometry& box_geometry() const { return box_; }
  /// Scan index of box voxel (0, 0, 0); may be negative.
  const Index3& box_min_ijk() const { return box_min_ijk_; }
  const Index3& box_dims() const { return box_.dims; }

  /// Region index of a box linear index, or -1 when that voxel is not in the region.
  int64_t region_index(int64_t box_index) const {
    const uint64_t word = bits_[static_cast<size_t>(box_index >> 6)];
    const uint64_t bit = uint64_t{1} << (box_index & 63);
    if (!(word & bit)) return -1;
    return rank_[static_cast<size_t>(box_index >> 6)] + __builtin_popcountll(word & (bit - 1));
  }
  bool contains_box_index(int64_t box_index) const {
    return (bits_[static_cast<size_t>(box_index >> 6)] >> (box_index & 63)) & 1u;
  }
  /// Membership as bits over the box's linear index (bit b & 63 of word b >> 6), e.g. to copy
  /// into a set of voxels not yet visited.
  const std::vector<uint64_t>& box_bits() const { return bits_; }
  /// Region index of box voxel (i, j, k) given in box coordinates, -1 outside the region or box.
  int64_t region_index_box_ijk(int64_t i, int64_t j, int64_t k) const {
    if (i < 0 || j < 0 || k < 0 || i >= box_.dims[0] || j >= box_.dims[1] || k >= box_.dims[2]) return -1;
    return region_index(box_.linear_index(i, j, k));
  }
  /// Region index of scan voxel ijk, -1 outside the region.
  int64_t region_index_scan_ijk(const Index3& scan_ijk) const {
    return region_index_box_ijk(scan_ijk[0] - box_min_ijk_[0], scan_ijk[1] - box_min_ijk_[1],
                                scan_ijk[2] - box_min_ijk_[2]);
  }

  int64_t box_index_of(int64_t region_index) const { return box_indices_[static_cast<size_t>(region_index)]; }
  Index3 box_ijk_of(int64_t region_index) const { return box_.ijk_of(box_index_of(region_index)); }
  Index3 scan_ijk_of(int64_t region_index) const;
  /// Physical centre (mm, LPS) of a region voxel.
  Vec3 mm_of(int64_t region_index) const { return box_.index_to_mm(to_vec3(box_ijk_of(region_index))); }

  /// Ascending box linear indices of the region voxels.
  const std::vector<int64_t>& box_indices() const { return box_indices_; }

  /// The region as a scan-sized 0/1 mask (for writing and previews).
  MaskVolume to_scan_mask() const;

  /// Bytes held by this object.
  int64_t memory_bytes() const;

 private:
  Geometry scan_;
  Geometry box_;
  Index3 box_min_ijk_{0, 0, 0};
  std::vector<int64_t> box_indices_;
  std::vector<uint64_t> bits_;
  std::vector<int64_t> rank_;
};

/// The region voxel whose centre lies nearest a point (mm, LPS) among the scan voxels within
/// `reach_voxels` index steps of the voxel holding it, or -1 when none is a region voxel (e.g.
/// to put a phantom's analytic source on the region). Ties: the first in k, j, i order.
int64_t region_voxel_near(const Region& region, const Vec3& xyz_mm, int reach_voxels = 3);

}  // namespace skelnav
