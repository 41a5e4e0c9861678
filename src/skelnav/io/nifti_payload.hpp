#pragma once
// Whether a NIfTI file (.nii, or .nii.gz) holds all the voxel data its header promises.
// ITK's NIfTI reader does not fail on a truncated file: it fills what it could read and
// returns, so a cut download or copy would be taken for a scan with part of it missing.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace skelnav {

/// Throws InputError naming the file when it (or its gzip stream) ends before
/// vox_offset + the voxel bytes of its header, or when the gzip stream is cut off.
/// Files that are not single-file NIfTI-1 or NIfTI-2 are left to ITK.
void check_nifti_payload(const std::filesystem::path& path);

/// What ITK 5.2's NIfTI reader gets wrong in a header, for the reader to set right.
struct NiftiHeaderFixes {
  /// xyzt_units micron (1e-3) or meter (1e3): ITK converts the spacing to mm, not the origin.
  double origin_to_mm = 1;
  /// scl_slope 0 with scl_inter != 0 means "no scaling" (NIfTI-1), but ITK adds scl_inter.
  double intercept_added = 0;
  /// pixdim[1..3] that are 0 or NaN (false when unknown): ITK reads such an axis as 1 mm.
  bool pixdim_missing[3] = {false, false, false};
};

/// The fixes for a single-file NIfTI-1 or NIfTI-2 file (none for anything else).
NiftiHeaderFixes nifti_header_fixes(const std::filesystem::path& path);

/// ITK 5.2's NIfTI reader turns every NaN and infinite float into 0 (its nifti_read_buffer;
/// ITK 6 keeps them), so a non-finite voxel would pass for a real 0. The linear indices (i
/// fastest, as the volume read) of the non-finite voxels of the first 3-D volume of a float32
/// or float64 single-file NIfTI, ascending; empty for any other type or file. Cost: one more
/// pass over (and decompression of) the voxel data of float files only.
std::vector<int64_t> nifti_non_finite_voxels(const std::filesystem::path& path);

/// Why ITK cannot take the orientation of a single-file NIfTI whose orientation is its sform
/// alone (qform_code 0, sform_code > 0), for ITK's "orthonormal" refusal to say what to do:
/// its axes are not perpendicular (a sheared grid, with the angle between two of them), or
/// their lengths are not pixdim's. Empty when the file is not such a file or none of these holds.
std::string nifti_sform_problem(const std::filesystem::path& path);

}  // namespace skelnav
