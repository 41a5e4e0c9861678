#pragma once
// A volume written to a NRRD file (.nrrd, header attached) slab by slab, so a field known on a
// region only (the DFB, the DFS, the region's mask) never exists on the scan's grid as a whole.
//
// The header is the one ITK writes for our volumes (NRRD0004, LPS space, space directions and
// origin with 17 significant digits, kinds domain), so readers see no difference. gzip: each
// slab is deflated on its own, and the pieces are joined into one gzip member with their CRCs
// combined (pigz's method: an ordinary single stream to every reader). A slab holding one
// value throughout (beyond the region's box, most of a scan) is deflated once and its bytes
// reused. Deterministic: the bytes depend on the slab size, never on timing.
// Atomic as write_volume: no partial file on failure.
//
// Cost: one pass over the scan's voxels to fill and compress; memory: one slab of values and
// of compressed bytes (plus the constant slab's).

#include <cstdint>
#include <filesystem>
#include <functional>

#include "skelnav/core/geometry.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

/// Fills slices [k0, k0 + slices) of the volume, x fastest (slices x nx x ny values of the
/// file's type, in the machine's byte order) into `out`; slabs are asked for in order.
using SlabFiller = std::function<void(int64_t k0, int64_t slices, unsigned char* out)>;

/// Whether write_nrrd_slabs writes this file name (.nrrd); other names go to write_volume.
bool writes_nrrd_slabs(const std::filesystem::path& path);

/// Writes a volume of grid `g` whose voxels `fill` gives, as float32 or uint8 (`type`), raw or
/// gzip (options.compress). Throws InputError when the file cannot be written.
void write_nrrd_slabs(const std::filesystem::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                      const WriteOptions& options = {});

}  // namespace skelnav
