#include "skelnav/core/region.hpp"

#include <algorithm>
#include <cassert>
#include <limits>

#include "skelnav/core/huge_pages.hpp"

namespace skelnav {

Region Region::from_box_indices(const Geometry& scan, const Index3& box_min_ijk, const Index3& box_dims,
                                std::vector<int64_t> box_indices) {
  Region r;
  r.scan_ = scan;
  r.box_min_ijk_ = box_min_ijk;
  r.box_ = scan;
  r.box_.dims = box_dims;
  r.box_.origin_mm = scan.index_to_mm(to_vec3(box_min_ijk));
  assert(std::is_sorted(box_indices.begin(), box_indices.end()));
  r.box_indices_ = std::move(box_indices);
  const int64_t words = (r.box_.voxel_count() + 63) / 64;
  // (looked up at random over the box for every neighbour: on huge pages, see huge_pages.hpp)
  reserve_on_huge_pages(r.bits_, static_cast<size_t>(words));
  reserve_on_huge_pages(r.rank_, static_cast<size_t>(words));
  r.bits_.assign(static_cast<size_t>(words), 0);
  for (int64_t b : r.box_indices_) r.bits_[static_cast<size_t>(b >> 6)] |= uint64_t{1} << (b & 63);
  r.rank_.resize(static_cast<size_t>(words));
  int64_t count = 0;
  for (size_t w = 0; w < r.bits_.size(); ++w) {
    r.rank_[w] = count;
    count += __builtin_popcountll(r.bits_[w]);
  }
  return r;
}

Region Region::from_mask(const MaskVolume& mask, int padding) {
  assert(padding >= 1);
  const Geometry& g = mask.geometry;
  Index3 lo{std::numeric_limits<int64_t>::max(), std::numeric_limits<int64_t>::max(),
            std::numeric_limits<int64_t>::max()};
  Index3 hi{-1, -1, -1};
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j) {
      const uint8_t* row = &mask.voxels[static_cast<size_t>(g.linear_index(0, j, k))];
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        if (!row[i]) continue;
        lo = {std::min(lo[0], i), std::min(lo[1], j), std::min(lo[2], k)};
        hi = {std::max(hi[0], i), std::max(hi[1], j), std::max(hi[2], k)};
      }
    }
  if (hi[0] < 0) return from_box_indices(g, {0, 0, 0}, {1, 1, 1}, {});
  const Index3 box_min{lo[0] - padding, lo[1] - padding, lo[2] - padding};
  const Index3 box_dims{hi[0] - lo[0] + 1 + 2 * padding, hi[1] - lo[1] + 1 + 2 * padding,
                        hi[2] - lo[2] + 1 + 2 * padding};
  std::vector<int64_t> indices;
  for (int64_t k = lo[2]; k <= hi[2]; ++k)
    for (int64_t j = lo[1]; j <= hi[1]; ++j)
      for (int64_t i = lo[0]; i <= hi[0]; ++i) {
        if (!mask.at(i, j, k)) continue;
        indices.push_back((i - box_min[0]) + box_dims[0] * ((j - box_min[1]) + box_dims[1] * (k - box_min[2])));
      }
  return from_box_indices(g, box_min, box_dims, std::move(indices));
}

Index3 Region::scan_ijk_of(int64_t region_index) const {
  const Index3 b = box_ijk_of(region_index);
  return {b[0] + box_min_ijk_[0], b[1] + box_min_ijk_[1], b[2] + box_min_ijk_[2]};
}

MaskVolume Region::to_scan_mask() const {
  MaskVolume mask(scan_, 0);
  for (int64_t r = 0; r < size(); ++r) mask.at(scan_ijk_of(r)) = 1;
  return mask;
}

int64_t Region::memory_bytes() const {
  return static_cast<int64_t>(box_indices_.capacity() * sizeof(int64_t) + bits_.capacity() * sizeof(uint64_t) +
                              rank_.capacity() * sizeof(int64_t));
}

int64_t region_voxel_near(const Region& region, const Vec3& xyz_mm, int reach_voxels) {
  const Geometry& g = region.scan_geometry();
  const Vec3 c = g.mm_to_index(xyz_mm);
  const Index3 v{std::llround(c.x), std::llround(c.y), std::llround(c.z)};
  int64_t best = -1;
  double best_mm = std::numeric_limits<double>::infinity();
  for (int dk = -reach_voxels; dk <= reach_voxels; ++dk)
    for (int dj = -reach_voxels; dj <= reach_voxels; ++dj)
      for (int di = -reach_voxels; di <= reach_voxels; ++di) {
        const Index3 q{v[0] + di, v[1] + dj, v[2] + dk};
        const int64_t r = region.region_index_scan_ijk(q);
        if (r < 0) continue;
        const double d = distance(g.index_to_mm(to_vec3(q)), xyz_mm);
        if (d < best_mm) best_mm = d, best = r;
      }
  return best;
}

}  // namespace skelnav
