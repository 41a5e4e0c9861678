#pragma once
// A volume written slab by slab in any format write_volume writes, chosen by the file name
// (nrrd_slab_writer.hpp, nifti_slab_writer.hpp, metaimage_slab_writer.hpp), so a volume that is
// made or known a slab at a time (a phantom, a field on a region) never exists whole.

#include <filesystem>

#include "skelnav/core/geometry.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/slab_payload.hpp"
#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

/// Writes the volume of grid g whose voxels `fill` gives (slab_payload.hpp's contract), as
/// uint8, int16 or float32 (`type`), to .nrrd/.nhdr, .nii/.nii.gz or .mha/.mhd, atomically.
/// Returns false, having written nothing, for what only write_volume writes (a NIfTI-1 whose
/// grid has a dim above 32767): the caller then builds the volume whole. Throws InputError when
/// the file cannot be written.
bool write_volume_slabs(const std::filesystem::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                        const WriteOptions& options = {});

}  // namespace skelnav
