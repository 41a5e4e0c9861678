#pragma once
// A dense voxel grid with its physical geometry. x is fastest:
// voxels[i + nx * (j + ny * k)].

#include <cstdint>
#include <vector>

#include "skelnav/core/geometry.hpp"

namespace skelnav {

template <class T>
struct Volume {
  Geometry geometry;
  std::vector<T> voxels;

  Volume() = default;
  explicit Volume(const Geometry& g, T fill = T{})
      : geometry(g), voxels(static_cast<size_t>(g.voxel_count()), fill) {}

  T& at(int64_t i, int64_t j, int64_t k) { return voxels[static_cast<size_t>(geometry.linear_index(i, j, k))]; }
  const T& at(int64_t i, int64_t j, int64_t k) const {
    return voxels[static_cast<size_t>(geometry.linear_index(i, j, k))];
  }
  T& at(const Index3& ijk) { return at(ijk[0], ijk[1], ijk[2]); }
  const T& at(const Index3& ijk) const { return at(ijk[0], ijk[1], ijk[2]); }
};

/// The scan's intensities (HU for CT) as read, one float per voxel.
using ScalarVolume = Volume<float>;
/// A binary or label mask, one byte per voxel.
using MaskVolume = Volume<uint8_t>;
/// An integer label image with its values exact (a float holds integers exactly only up to
/// 2^24, where labels 16777216 and 16777217 would merge), 8 bytes per voxel.
using LabelVolume = Volume<int64_t>;

}  // namespace skelnav
