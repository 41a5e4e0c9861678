#include "skelnav/io/region_field_io.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "skelnav/io/volume_slab_writer.hpp"

namespace skelnav {
namespace {

// Writes value(r) of each region voxel r whose scan slice lies in [k0, k0 + slices) into `out`
// (that slab, x fastest). Region voxels come in box order, slice by slice, so a cursor per
// region carries over from one slab to the next.
template <class T, class Value>
void put_slab(const Region& region, int64_t& cursor, int64_t k0, int64_t slices, T* out, const Value& value) {
  const Geometry& g = region.scan_geometry();
  const int64_t end_k = k0 + slices;
  const Index3 lo = region.box_min_ijk();
  const Index3& dims = region.box_dims();
  for (; cursor < region.size(); ++cursor) {
    const int64_t b = region.box_index_of(cursor);
    const int64_t k = lo[2] + b / (dims[0] * dims[1]);
    if (k >= end_k) break;
    const int64_t j = lo[1] + (b / dims[0]) % dims[1], i = lo[0] + b % dims[0];
    out[i + g.dims[0] * (j + g.dims[1] * (k - k0))] = value(cursor);
  }
}

}  // namespace

void write_region_field(const Region& region, std::span<const float> values, float outside,
                        const std::filesystem::path& path, const WriteOptions& options) {
  if (static_cast<int64_t>(values.size()) != region.size())
    throw std::invalid_argument("write_region_field: one value per region voxel");
  const Geometry& g = region.scan_geometry();
  int64_t cursor = 0;
  const auto value = [&](int64_t r) { return values[static_cast<size_t>(r)]; };
  const bool written = write_volume_slabs(path, g, StoredType::kFloat32,
                                   [&](int64_t k0, int64_t slices, unsigned char* bytes) {
                                     float* out = reinterpret_cast<float*>(bytes);
                                     std::fill(out, out + slices * g.dims[0] * g.dims[1], outside);
                                     put_slab(region, cursor, k0, slices, out, value);
                                   },
                                   options);
  if (written) return;
  ScalarVolume field(g, outside);
  put_slab(region, cursor, 0, g.dims[2], field.voxels.data(), value);
  write_volume(field, path, options);
}

void write_region_labels(const std::vector<const Region*>& regions, const std::vector<uint8_t>& labels,
                         const std::filesystem::path& path, const WriteOptions& options) {
  if (regions.empty() || regions.size() != labels.size())
    throw std::invalid_argument("write_region_labels: one label per region, at least one region");
  const Geometry& g = regions.front()->scan_geometry();
  std::vector<int64_t> cursors(regions.size(), 0);
  auto put = [&](int64_t k0, int64_t slices, uint8_t* out) {
    std::fill(out, out + slices * g.dims[0] * g.dims[1], uint8_t{0});
    for (size_t n = 0; n < regions.size(); ++n)
      put_slab(*regions[n], cursors[n], k0, slices, out, [&](int64_t) { return labels[n]; });
  };
  if (write_volume_slabs(path, g, StoredType::kUint8,
                  [&](int64_t k0, int64_t slices, unsigned char* bytes) { put(k0, slices, bytes); }, options))
    return;
  MaskVolume mask(g, 0);
  put(0, g.dims[2], mask.voxels.data());
  write_volume(mask, path, options);
}

}  // namespace skelnav
