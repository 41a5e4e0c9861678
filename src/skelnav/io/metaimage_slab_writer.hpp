#pragma once
// A volume written to a MetaImage file with its header attached (.mha) slab by slab, so a field
// known on a region only (the DFB, the DFS, the region's mask) never exists on the scan's grid as
// a whole.
//
// The header has the fields ITK's writer gives, in its order (TransformMatrix: the direction's
// columns; Offset: the origin; AnatomicalOrientation: the nearest axes' letters), numbers with 17
// significant digits. Compressed (the default), the voxels are one zlib stream (slab_payload.hpp)
// whose size, known at its end, is written into the header's CompressedDataSize then (20 digits,
// zero-padded). A detached .mhd stays with write_volume. Atomic as write_volume: no partial file.
//
// Cost: one pass over the scan's voxels to fill and compress; memory: one slab of values and of
// compressed bytes (plus the constant slab's).

#include <filesystem>
#include <string>

#include "skelnav/core/geometry.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/slab_payload.hpp"
#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

/// Whether write_metaimage_slabs writes this file name (.mha).
bool writes_metaimage_slabs(const std::filesystem::path& path);

/// The header up to and including "ElementDataFile = LOCAL\n", for a payload of
/// `compressed_bytes` (ignored unless compressed).
std::string metaimage_header(const Geometry& g, StoredType type, bool compressed, uint64_t compressed_bytes);

/// Writes a volume of grid `g` whose voxels `fill` gives, as uint8, int16 or float32 (`type`),
/// zlib-compressed or raw (options.compress). Throws InputError when the file cannot be written.
void write_metaimage_slabs(const std::filesystem::path& path, const Geometry& g, StoredType type,
                           const SlabFiller& fill, const WriteOptions& options = {});

}  // namespace skelnav
