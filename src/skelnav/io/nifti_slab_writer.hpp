#pragma once
// A volume written to a NIfTI-1 file (.nii, .nii.gz) slab by slab, so a field known on a region
// only (the DFB, the DFS, the region's mask) never exists on the scan's grid as a whole.
//
// The header gives the geometry twice, as ITK's writer does: the qform (a rotation quaternion,
// qfac for a left-handed grid, the origin) and the sform (the 3 x 4 voxel-to-world matrix), both
// with code 1 (scanner), in NIfTI's RAS (our LPS with x and y negated); spacing in pixdim, units
// mm. .nii.gz is one gzip member holding the header and the voxels (slab_payload.hpp); .nii is
// raw. Atomic as write_volume: no partial file on failure.
//
// Cost: one pass over the scan's voxels to fill and compress; memory: one slab of values and of
// compressed bytes (plus the constant slab's).

#include <array>
#include <filesystem>

#include "skelnav/core/geometry.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/slab_payload.hpp"
#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

/// Whether write_nifti_slabs writes this file name (.nii, .nii.gz) of this grid (NIfTI-1 holds
/// at most 32767 voxels along an axis; a larger grid is left to write_volume, ITK's writer).
bool writes_nifti_slabs(const std::filesystem::path& path, const Geometry& g);

/// The 348-byte NIfTI-1 header and its 4-byte extension flag (none) of a volume of grid g and
/// values of `type` (uint8, int16 or float32), the voxels following at byte 352.
std::array<unsigned char, 352> nifti_header(const Geometry& g, StoredType type);

/// Writes a volume of grid `g` whose voxels `fill` gives, as uint8, int16 or float32 (`type`);
/// .nii.gz compressed, .nii raw (options.compress is not asked: the extension says). Throws
/// InputError when the file cannot be written.
void write_nifti_slabs(const std::filesystem::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                       const WriteOptions& options = {});

}  // namespace skelnav
