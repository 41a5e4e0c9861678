#pragma once
// What the ray caster may skip without sampling, precomputed once per scene and transfer
// function and reused for every frame (the viewer and fly-through build it once).
//
// Three grids over the region's box (Region::box_min_ijk(), Region::box_dims()):
//  * leap_quanta, one byte per box voxel: floor(DFB / quantum_mm) of the region voxel (capped
//    at 255), 0 for box voxels outside the region. The ray caster turns it into a jump along
//    the ray (DFB minus its safety margin), the paper's distance field put to work. A leap
//    crosses only cells of region voxels, so it is exact while the transfer function leaves
//    them all transparent (leap_region_max_hu). When some region voxels are not (a mask that
//    takes in partial-volume wall, tagged fluid), the leaps are built from the DFB of the
//    region's transparent part instead: exact again, a little shorter near those voxels.
//  * transparent_cells, one bit per box cell: cell (i, j, k) spans voxels i..i+1, j..j+1,
//    k..k+1, and its bit is set when all 8 corner values lie below the transfer function's
//    first non-transparent HU. A trilinear sample inside such a cell is a convex combination
//    of its corners, so it is transparent. Cells with a corner on the box's last layer or
//    outside the scan are never marked.
//  * transparent_neighbourhoods, one bit per box cell: set when the cell and its 26 neighbours
//    are transparent cells. A ray steps over a position in such a cell without sampling (the
//    frame is exactly the one it would render without the bits), and rays that lie within a
//    cell of each other (a bundle of neighbouring rays, not far from the eye) step over it
//    together. (A transparent cell with other neighbours, in the shell along the wall, is
//    sampled: see ray_caster.cpp.)
//
// Cost: one pass over the box (bits: one compare per voxel, then 64 cells per word
// operation); memory: 1 byte + 2 bits per box voxel (rounded up to whole bricks) (the box is the region's bounding box
// plus padding, so this follows the region's extent, not the scan's). Identical output for
// any ctx.threads.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/render/transfer_function.hpp"

namespace skelnav {

struct EmptySpaceMap {
  // The grids are stored in bricks of 4 x 4 x 4 (one cache line of leap bytes, one 64-bit word
  // of cell or neighbourhood bits), bricks x fastest, so the neighbours a ray or its
  // neighbouring rays touch next are in memory already fetched. brick_dims = ceil(box_dims / 4).
  Index3 box_min_ijk{0, 0, 0};  // scan index of box voxel (0, 0, 0)
  Index3 box_dims{0, 0, 0};
  Index3 brick_dims{0, 0, 0};
  double quantum_mm = 0;                    // leap_quanta unit: a quarter of the smallest spacing
  std::vector<uint8_t> leap_quanta;         // 64 per brick, and the extra brick's; empty: no DFB given (no leaping)
  float first_opaque_hu = 0;                // the transfer function's, for which the bits hold
  std::vector<uint64_t> transparent_cells;  // one word per brick, and the extra brick's (0); empty: none marked
  std::vector<uint64_t> transparent_neighbourhoods;  // one word per brick; empty with transparent_cells
  /// The largest scan value of the voxels whose cells leaps may cross (-inf: no leaps). Leaps
  /// are exact for a transfer function that is transparent up to above it (leaps_exact_for).
  float leap_region_max_hu = -std::numeric_limits<float>::infinity();

  /// Per axis, where a box voxel or cell lies in the brick layout: address(i, j, k) =
  /// brick_address[0][i] + brick_address[1][j] + brick_address[2][k] = 64 brick_of + in_brick
  /// (the parts never carry into each other). Three loads and two additions for a position of
  /// the ray caster, which looks up millions a second, instead of shifts and multiplications.
  std::array<std::vector<int64_t>, 3> brick_address;

  /// For the ray caster, the same per scan index i in [0, scan dims[a]] (the last one past
  /// the scan: a nearest voxel rounded up on its far face): brick_address of box index
  /// i - box_min_ijk[a] inside the box, kOutsideBox outside it. Their sum, capped at
  /// outside_address (scan_address()), is a layout position for any scan voxel or cell: its
  /// own, or for one outside the box, the extra brick after the last, which holds no
  /// transparent cell and no leap. So a ray needs no range test before a lookup.
  std::array<std::vector<int64_t>, 3> scan_brick_address;
  static constexpr int64_t kOutsideBox = int64_t{1} << 40;
  int64_t outside_address = 0;  // 64 x the number of bricks of the box: the extra brick's

  /// Position of box voxel or cell (i, j, k) (box coordinates, in range) in the brick layout.
  int64_t brick_of(int64_t i, int64_t j, int64_t k) const {
    return (i >> 2) + brick_dims[0] * ((j >> 2) + brick_dims[1] * (k >> 2));
  }
  static int in_brick(int64_t i, int64_t j, int64_t k) { return static_cast<int>((i & 3) | (j & 3) << 2 | (k & 3) << 4); }
  /// 64 brick_of(i, j, k) + in_brick(i, j, k), from the tables: the index of a leap byte; its
  /// bits above the sixth, a word of cell bits; its low six, the bit.
  int64_t address(int64_t i, int64_t j, int64_t k) const {
    return brick_address[0][static_cast<size_t>(i)] + brick_address[1][static_cast<size_t>(j)] +
           brick_address[2][static_cast<size_t>(k)];
  }
  /// The layout position of scan voxel or cell (i, j, k) (scan index, within the tables).
  int64_t scan_address(int64_t i, int64_t j, int64_t k) const {
    return std::min(scan_brick_address[0][static_cast<size_t>(i)] + scan_brick_address[1][static_cast<size_t>(j)] +
                        scan_brick_address[2][static_cast<size_t>(k)],
                    outside_address);
  }
  uint8_t leap_at(int64_t i, int64_t j, int64_t k) const { return leap_quanta[static_cast<size_t>(address(i, j, k))]; }
  bool cell_transparent(int64_t i, int64_t j, int64_t k) const {
    const int64_t a = address(i, j, k);
    return (transparent_cells[static_cast<size_t>(a >> 6)] >> (a & 63)) & 1u;
  }

  bool has_leaps() const { return !leap_quanta.empty(); }
  /// The leaps skip nothing `transfer` would show: every voxel they may cross lies below its
  /// first non-transparent value.
  bool leaps_exact_for(const TransferFunction& transfer) const {
    return has_leaps() && leap_region_max_hu < transparent_below(transfer.first_opaque_hu);
  }
  /// Values below this are transparent for a function whose first non-transparent value is
  /// first_opaque_hu, with room for the rounding of a trilinear combination (+inf for a function
  /// transparent everywhere, -inf for one opaque everywhere).
  static float transparent_below(float first_opaque_hu) {
    if (!std::isfinite(first_opaque_hu)) return first_opaque_hu;
    return first_opaque_hu - 1e-3f * (1.0f + std::abs(first_opaque_hu));
  }
  bool neighbourhood_transparent(int64_t i, int64_t j, int64_t k) const {
    const int64_t a = address(i, j, k);
    return (transparent_neighbourhoods[static_cast<size_t>(a >> 6)] >> (a & 63)) & 1u;
  }
  bool has_transparent_cells() const { return !transparent_cells.empty(); }
  /// Bytes held (for memory reports).
  int64_t memory_bytes() const {
    return static_cast<int64_t>(leap_quanta.size() + 8 * (transparent_cells.size() + transparent_neighbourhoods.size()));
  }
};

/// Builds the grids (transparent cells and neighbourhoods only when transfer.first_opaque_hu is finite). dfb_mm: DFB per region voxel (distance/edt_region.hpp), or empty for
/// no leap grid. When `transfer` shows some region voxels, the leaps come from the DFB of the
/// region's transparent part (computed here, an extra pass over the region). Throws InputError when dfb_mm is neither empty nor one value per region voxel.
EmptySpaceMap build_empty_space_map(const ScalarVolume& scan, const Region& region, std::span<const float> dfb_mm,
                                    const TransferFunction& transfer, const RunContext& ctx = {});

/// Re-marks the transparent cells and neighbourhoods for another transfer function (the leap grid is kept).
void update_transparent_cells(EmptySpaceMap& map, const ScalarVolume& scan, const TransferFunction& transfer,
                              const RunContext& ctx = {});

}  // namespace skelnav
