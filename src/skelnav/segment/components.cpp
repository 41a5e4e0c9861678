#include "skelnav/segment/components.hpp"

#include <algorithm>

#include "skelnav/segment/components_impl.hpp"

namespace skelnav {

std::vector<ComponentReport> label_components(const Geometry& g, const VoxelPredicate& selected, int connectivity) {
  return detail::label_components(g, selected, connectivity);
}

FloodResult flood_component(const Geometry& g, const VoxelPredicate& selected, int connectivity,
                            const Index3& seed_ijk) {
  return detail::flood_component(g, selected, connectivity, seed_ijk);
}

Region region_from_scan_indices(const Geometry& g, const std::vector<int64_t>& ascending) {
  if (ascending.empty()) return Region::from_box_indices(g, {0, 0, 0}, {1, 1, 1}, {});
  Index3 lo = g.ijk_of(ascending.front());
  Index3 hi = lo;
  for (int64_t l : ascending) {
    const Index3 p = g.ijk_of(l);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  const Index3 box_min{lo[0] - 1, lo[1] - 1, lo[2] - 1};
  const Index3 box_dims{hi[0] - lo[0] + 3, hi[1] - lo[1] + 3, hi[2] - lo[2] + 3};
  std::vector<int64_t> box;
  box.reserve(ascending.size());
  // Scan order and box order agree (both x fastest), so ascending stays ascending.
  for (int64_t l : ascending) {
    const Index3 p = g.ijk_of(l);
    box.push_back((p[0] - box_min[0]) + box_dims[0] * ((p[1] - box_min[1]) + box_dims[1] * (p[2] - box_min[2])));
  }
  return Region::from_box_indices(g, box_min, box_dims, std::move(box));
}

}  // namespace skelnav
