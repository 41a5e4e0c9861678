#pragma once
// Fields and masks known on regions, written on the scan's grid slab by slab, in every format
// write_volume writes (nrrd_slab_writer.hpp, nifti_slab_writer.hpp, metaimage_slab_writer.hpp:
// no scan-sized array); only a grid NIfTI-1 cannot hold goes through write_volume (the
// scan-sized volume built first). Either way the file holds the same voxels.

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/io/image_io.hpp"

namespace skelnav {

/// values[r] at region voxel r, `outside` elsewhere, as float32 (e.g. the DFB, 0 outside).
void write_region_field(const Region& region, std::span<const float> values, float outside,
                        const std::filesystem::path& path, const WriteOptions& options = {});

/// A uint8 mask: `labels[n]` on the voxels of regions[n] (a later region wins where they
/// overlap), 0 elsewhere. The regions share one scan grid; at least one is given.
void write_region_labels(const std::vector<const Region*>& regions, const std::vector<uint8_t>& labels,
                         const std::filesystem::path& path, const WriteOptions& options = {});

}  // namespace skelnav
