#pragma once
// A volume written to a NRRD file (.nrrd, header attached, or .nhdr and its data file) slab by slab, so a field known on a
// region only (the DFB, the DFS, the region's mask) never exists on the scan's grid as a whole.
//
// The header is the one ITK writes for our volumes (NRRD0004, LPS space, space directions and
// origin with 17 significant digits, kinds domain), so readers see no difference; the payload
// raw or gzip as slab_payload.hpp writes it. Atomic as write_volume: no partial file on failure.
//
// Cost: one pass over the scan's voxels to fill and compress; memory: one slab of values and
// of compressed bytes (plus the constant slab's).

#include <cstdint>
#include <filesystem>
#include <functional>

#include "skelnav/core/geometry.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/slab_payload.hpp"
#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

/// Whether write_nrrd_slabs writes this file name (.nrrd, or .nhdr with its data file NAME.raw.gz
/// or NAME.raw beside it); other names go to write_volume.
bool writes_nrrd_slabs(const std::filesystem::path& path);

/// Writes a volume of grid `g` whose voxels `fill` gives, as float32, int16 or uint8 (`type`), raw or
/// gzip (options.compress). Throws InputError when the file cannot be written.
void write_nrrd_slabs(const std::filesystem::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                      const WriteOptions& options = {});

}  // namespace skelnav
