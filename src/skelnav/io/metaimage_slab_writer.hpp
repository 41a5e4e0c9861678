#pragma once
// A volume written to a MetaImage file (.mha, header attached, or .mhd and its data file) slab by slab, so a field
// known on a region only (the DFB, the DFS, the region's mask) never exists on the scan's grid as
// a whole.
//
// The header has the fields ITK's writer gives, in its order (TransformMatrix: the direction's
// columns; Offset: the origin; AnatomicalOrientation: the nearest axes' letters), numbers with 17
// significant digits. Compressed (the default), the voxels are one zlib stream (slab_payload.hpp)
// whose size, known at its end, is written into the header's CompressedDataSize then (20 digits,
// zero-padded); a .mhd's data file is written first, so its header has the size as ITK writes it.
// Atomic as write_volume: no partial file, the data file in place before its header.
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

/// Whether write_metaimage_slabs writes this file name (.mha, or .mhd with its data file
/// NAME.zraw or NAME.raw beside it).
bool writes_metaimage_slabs(const std::filesystem::path& path);

/// The header, ending in "ElementDataFile = <data_file>\n" ("LOCAL": the voxels follow);
/// `compressed_size` is CompressedDataSize's text (ignored unless compressed).
std::string metaimage_header(const Geometry& g, StoredType type, bool compressed, const std::string& compressed_size,
                             const std::string& data_file);

/// Writes a volume of grid `g` whose voxels `fill` gives, as uint8, int16 or float32 (`type`),
/// zlib-compressed or raw (options.compress). Throws InputError when the file cannot be written.
void write_metaimage_slabs(const std::filesystem::path& path, const Geometry& g, StoredType type,
                           const SlabFiller& fill, const WriteOptions& options = {});

}  // namespace skelnav
