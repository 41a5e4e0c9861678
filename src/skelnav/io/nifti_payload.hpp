#pragma once
// Whether a NIfTI file (.nii, or .nii.gz) holds all the voxel data its header promises.
// ITK's NIfTI reader does not fail on a truncated file: it fills what it could read and
// returns, so a cut download or copy would be taken for a scan with part of it missing.

#include <filesystem>

namespace skelnav {

/// Throws InputError naming the file when it (or its gzip stream) ends before
/// vox_offset + the voxel bytes of its header, or when the gzip stream is cut off.
/// Files that are not single-file NIfTI-1 or NIfTI-2 are left to ITK.
void check_nifti_payload(const std::filesystem::path& path);

}  // namespace skelnav
