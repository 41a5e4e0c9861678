#pragma once
// A single-file NIfTI-1 or NIfTI-2 (.nii, .nii.gz) read from its own header fields, either
// byte order: where its voxels lie and how they are stored and scaled, for read_payload
// (ITK 5.2 reads no NIfTI-2, fills a truncated file's end with what it had, and turns NaN
// into 0), and what ITK gets wrong in a header, for the reader to set right. ITK still
// reads the geometry (qform/sform): a NIfTI-2's geometry fields are handed to it as a
// NIfTI-1 header, so both versions follow ITK's one rule.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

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

/// Why ITK cannot take the orientation of a single-file NIfTI whose orientation is its sform
/// alone (qform_code 0, sform_code > 0), for ITK's "orthonormal" refusal to say what to do:
/// its axes are not perpendicular (a sheared grid, with the angle between two of them), or
/// their lengths are not pixdim's. Empty when the file is not such a file or none of these holds.
std::string nifti_sform_problem(const std::filesystem::path& path);

/// Where a single-file NIfTI's voxels lie (gzip told by its magic; vox_offset as the byte
/// skip), every dim (dim[1..dim[0]]), and the scaling to apply (scl_slope 0 or not finite:
/// none, as the standard says). Throws InputError (field, value, what to do) for a file that
/// is not a single-file NIfTI, dim[0] outside 1..7, a size below 1, an unsupported datatype
/// (bits, complex, RGB), or a vox_offset below 348.
struct NiftiLayout {
  int version = 0;             // 1 or 2
  PayloadSource source;
  std::vector<int64_t> dims;   // dim[1..dim[0]]
  int datatype = 0;            // NIfTI's code
  double slope = 1, intercept = 0;
};
NiftiLayout nifti_layout(const std::filesystem::path& path);

/// The header ITK 5.2 should read a file's geometry from, as a 352-byte NIfTI-1 header (its
/// sizes clamped to 32767, which do not shape the geometry), or empty when the file's own
/// header will do. Two cases: a NIfTI-2 (ITK 5.2 reads NIfTI-1 only; its doubles become floats,
/// a relative change below 6e-8), and a file whose sform (sform_code > 0) has perpendicular
/// axes, which then gives the geometry, as nibabel and FSL read it, with pixdim set to its
/// axes' lengths (ITK 5.2 prefers the qform unless sform_code is 1, and refuses an sform whose
/// lengths are not pixdim's). A sheared sform is left to the qform, or refused when there is
/// none (nifti_sform_problem).
std::vector<unsigned char> nifti1_header_for_itk(const std::filesystem::path& path);

}  // namespace skelnav
