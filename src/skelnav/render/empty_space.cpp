// Leap grid and transparent cells (see empty_space.hpp).

#include "skelnav/render/empty_space.hpp"

#include <algorithm>
#include <cmath>

#include "skelnav/core/error.hpp"
#include "skelnav/core/parallel.hpp"
#include "skelnav/distance/edt_region.hpp"

namespace skelnav {
namespace {

constexpr int64_t kVoxelsPerTask = 1 << 16;

void fill_leap_quanta(EmptySpaceMap& map, const Region& region, std::span<const float> dfb_mm, const RunContext& ctx) {
  const Index3& b = map.brick_dims;
  map.leap_quanta.assign(static_cast<size_t>(64 * (b[0] * b[1] * b[2] + 1)), 0);  // (+1: the extra brick)
  const int64_t n = region.size();
  const double per_quantum = 1.0 / map.quantum_mm;
  parallel_for(ctx, 0, (n + kVoxelsPerTask - 1) / kVoxelsPerTask, [&](int64_t task) {
    const int64_t end = std::min(n, (task + 1) * kVoxelsPerTask);
    for (int64_t r = task * kVoxelsPerTask; r < end; ++r) {
      const double quanta = std::floor(std::max(0.0, static_cast<double>(dfb_mm[static_cast<size_t>(r)])) * per_quantum);
      const Index3 ijk = region.box_ijk_of(r);
      map.leap_quanta[static_cast<size_t>(64 * map.brick_of(ijk[0], ijk[1], ijk[2]) +
                                          EmptySpaceMap::in_brick(ijk[0], ijk[1], ijk[2]))] =
          static_cast<uint8_t>(std::min(255.0, quanta));
    }
  });
}

float scan_value_of(const ScalarVolume& scan, const Region& region, int64_t r) {
  const Index3 b = region.box_ijk_of(r), m = region.box_min_ijk();
  return scan.at(b[0] + m[0], b[1] + m[1], b[2] + m[2]);
}

// The leap grid from the region's DFB when `transfer` leaves every region voxel transparent,
// else from the DFB of the region's transparent part (the voxels below its first opaque value).
void fill_exact_leaps(EmptySpaceMap& map, const ScalarVolume& scan, const Region& region, std::span<const float> dfb_mm,
                      const TransferFunction& transfer, const RunContext& ctx) {
  float region_max = -std::numeric_limits<float>::infinity();
  for (int64_t r = 0; r < region.size(); ++r) region_max = std::max(region_max, scan_value_of(scan, region, r));
  const float below_hu = EmptySpaceMap::transparent_below(transfer.first_opaque_hu);
  if (region_max < below_hu) {
    fill_leap_quanta(map, region, dfb_mm, ctx);
    map.leap_region_max_hu = region_max;
    return;
  }
  std::vector<int64_t> clear_box_indices;
  float clear_max = -std::numeric_limits<float>::infinity();
  for (int64_t r = 0; r < region.size(); ++r) {
    const float v = scan_value_of(scan, region, r);
    if (!(v < below_hu)) continue;
    clear_box_indices.push_back(region.box_index_of(r));
    clear_max = std::max(clear_max, v);
  }
  const Region clear = Region::from_box_indices(scan.geometry, region.box_min_ijk(), region.box_dims(),
                                                std::move(clear_box_indices));
  fill_leap_quanta(map, clear, distance_from_boundary_mm(clear, ctx), ctx);
  map.leap_region_max_hu = clear_max;
}

// Rows of bits along x (one per box cell, (nx + 63) / 64 words per row) into the bricks' words:
// rows of 4 cells (a nibble of a row word) at a time.
std::vector<uint64_t> rows_to_bricks(const std::vector<uint64_t>& rows, const EmptySpaceMap& map, const RunContext& ctx) {
  const Index3& bd = map.brick_dims;
  const int64_t ny = map.box_dims[1], nz = map.box_dims[2], words = (map.box_dims[0] + 63) / 64;
  std::vector<uint64_t> bricks(static_cast<size_t>(bd[0] * bd[1] * bd[2] + 1), 0);  // (+1: the extra brick)
  parallel_for(ctx, 0, bd[2], [&](int64_t bk) {
    for (int64_t k = 4 * bk; k < std::min(nz, 4 * bk + 4); ++k)
      for (int64_t j = 0; j < ny; ++j) {
        const uint64_t* row = &rows[static_cast<size_t>((j + ny * k) * words)];
        uint64_t* out = &bricks[static_cast<size_t>(bd[0] * ((j >> 2) + bd[1] * bk))];
        const int shift = EmptySpaceMap::in_brick(0, j, k);
        for (int64_t bi = 0; bi < bd[0]; ++bi) {
          const uint64_t nibble = (row[(4 * bi) >> 6] >> ((4 * bi) & 63)) & 0xF;
          out[bi] |= nibble << shift;
        }
      }
  });
  return bricks;
}

}  // namespace

void update_transparent_cells(EmptySpaceMap& map, const ScalarVolume& scan, const TransferFunction& transfer,
                              const RunContext& ctx) {
  map.first_opaque_hu = transfer.first_opaque_hu;
  map.transparent_cells.clear();
  map.transparent_neighbourhoods.clear();
  if (!std::isfinite(transfer.first_opaque_hu)) return;
  const Geometry& g = scan.geometry;
  const int64_t nx = map.box_dims[0], ny = map.box_dims[1], nz = map.box_dims[2];
  const int64_t words = (nx + 63) / 64;
  // A value counts as below only with room for the rounding of a trilinear combination.
  const float below_hu = EmptySpaceMap::transparent_below(transfer.first_opaque_hu);
  // Pass 1: bit per box voxel, set when the scan voxel lies below (never for voxels off the scan).
  std::vector<uint64_t> below(static_cast<size_t>(words * ny * nz), 0);
  parallel_for(ctx, 0, nz, [&](int64_t k) {
    const int64_t sk = k + map.box_min_ijk[2];
    if (sk < 0 || sk >= g.dims[2]) return;
    for (int64_t j = 0; j < ny; ++j) {
      const int64_t sj = j + map.box_min_ijk[1];
      if (sj < 0 || sj >= g.dims[1]) continue;
      uint64_t* row = &below[static_cast<size_t>((j + ny * k) * words)];
      const float* voxels = &scan.voxels[static_cast<size_t>(g.linear_index(0, sj, sk))];
      const int64_t i0 = std::max<int64_t>(0, -map.box_min_ijk[0]);
      const int64_t i1 = std::min<int64_t>(nx, g.dims[0] - map.box_min_ijk[0]);
      for (int64_t i = i0; i < i1; ++i)
        if (voxels[i + map.box_min_ijk[0]] < below_hu) row[i >> 6] |= uint64_t{1} << (i & 63);
    }
  });
  // Pass 2: a cell is transparent when its 8 corners are below: AND of 4 rows, then of x and x + 1.
  std::vector<uint64_t> cells(below.size(), 0);
  parallel_for(ctx, 0, nz - 1, [&](int64_t k) {
    for (int64_t j = 0; j + 1 < ny; ++j) {
      const uint64_t* r00 = &below[static_cast<size_t>((j + ny * k) * words)];
      const uint64_t* r10 = r00 + words;
      const uint64_t* r01 = r00 + ny * words;
      const uint64_t* r11 = r01 + words;
      uint64_t* out = &cells[static_cast<size_t>((j + ny * k) * words)];
      for (int64_t w = 0; w < words; ++w) {
        const uint64_t here = r00[w] & r10[w] & r01[w] & r11[w];
        const uint64_t next = w + 1 < words ? r00[w + 1] & r10[w + 1] & r01[w + 1] & r11[w + 1] : 0;
        out[w] = here & ((here >> 1) | (next << 63));
      }
      // The last x layer has no x + 1 corner in the box.
      out[(nx - 1) >> 6] &= ~(uint64_t{1} << ((nx - 1) & 63));
    }
  });
  map.transparent_cells = rows_to_bricks(cells, map, ctx);
  // Pass 3: a neighbourhood is transparent when its cell and the 26 around it are (3 x 3 x 3
  // erosion: along x by shifts, then the AND of the 3 x 3 rows around).
  std::vector<uint64_t> eroded_x(cells.size(), 0);
  parallel_for(ctx, 0, nz, [&](int64_t k) {
    for (int64_t j = 0; j < ny; ++j) {
      const uint64_t* c = &cells[static_cast<size_t>((j + ny * k) * words)];
      uint64_t* out = &eroded_x[static_cast<size_t>((j + ny * k) * words)];
      for (int64_t w = 0; w < words; ++w) {
        const uint64_t before = w > 0 ? c[w - 1] >> 63 : 0, after = w + 1 < words ? c[w + 1] << 63 : 0;
        out[w] = c[w] & ((c[w] << 1) | before) & ((c[w] >> 1) | after);
      }
    }
  });
  std::vector<uint64_t> neighbourhoods(cells.size(), 0);
  parallel_for(ctx, 1, nz - 1, [&](int64_t k) {
    for (int64_t j = 1; j + 1 < ny; ++j) {
      uint64_t* out = &neighbourhoods[static_cast<size_t>((j + ny * k) * words)];
      for (int64_t w = 0; w < words; ++w) {
        uint64_t all = ~uint64_t{0};
        for (int64_t dk = -1; dk <= 1; ++dk)
          for (int64_t dj = -1; dj <= 1; ++dj) all &= eroded_x[static_cast<size_t>((j + dj + ny * (k + dk)) * words + w)];
        out[w] = all;
      }
    }
  });
  map.transparent_neighbourhoods = rows_to_bricks(neighbourhoods, map, ctx);
}

EmptySpaceMap build_empty_space_map(const ScalarVolume& scan, const Region& region, std::span<const float> dfb_mm,
                                    const TransferFunction& transfer, const RunContext& ctx) {
  if (!dfb_mm.empty() && static_cast<int64_t>(dfb_mm.size()) != region.size()) {
    throw InputError("the distance field has " + std::to_string(dfb_mm.size()) + " values but the region has " +
                     std::to_string(region.size()) + " voxels; compute the DFB of this region");
  }
  EmptySpaceMap map;
  map.box_min_ijk = region.box_min_ijk();
  map.box_dims = region.box_dims();
  for (int a = 0; a < 3; ++a) map.brick_dims[a] = (map.box_dims[a] + 3) / 4;
  for (int a = 0; a < 3; ++a) {
    // 64 brick_of + in_brick is a sum of one part per axis; the tables hold each axis's part.
    map.brick_address[static_cast<size_t>(a)].resize(static_cast<size_t>(map.box_dims[a]));
    for (int64_t i = 0; i < map.box_dims[a]; ++i) {
      Index3 v{0, 0, 0};
      v[static_cast<size_t>(a)] = i;
      map.brick_address[static_cast<size_t>(a)][static_cast<size_t>(i)] =
          64 * map.brick_of(v[0], v[1], v[2]) + EmptySpaceMap::in_brick(v[0], v[1], v[2]);
    }
    std::vector<int64_t>& along_scan = map.scan_brick_address[static_cast<size_t>(a)];
    along_scan.resize(static_cast<size_t>(scan.geometry.dims[a] + 1));
    for (int64_t i = 0; i <= scan.geometry.dims[a]; ++i) {
      const int64_t b = i - map.box_min_ijk[a];
      along_scan[static_cast<size_t>(i)] = b >= 0 && b < map.box_dims[a]
                                               ? map.brick_address[static_cast<size_t>(a)][static_cast<size_t>(b)]
                                               : EmptySpaceMap::kOutsideBox;
    }
  }
  map.outside_address = 64 * map.brick_dims[0] * map.brick_dims[1] * map.brick_dims[2];
  if (region.empty()) return map;
  const Vec3& s = scan.geometry.spacing_mm;
  map.quantum_mm = 0.25 * std::min({s.x, s.y, s.z});
  if (!dfb_mm.empty()) fill_exact_leaps(map, scan, region, dfb_mm, transfer, ctx);
  update_transparent_cells(map, scan, transfer, ctx);
  return map;
}

}  // namespace skelnav
