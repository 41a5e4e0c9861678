#pragma once
// A NIfTI header's geometry checked before ITK reads it (issue 28). ITK builds the direction
// from the qform or sform with a singular value decomposition that aborts the process on a
// NaN (vnl's assert_finite) and can run for minutes on values near 1e38; a fuzzed header of
// 380 bytes did both. Refused here, with our message:
//   pixdim[1..3]   finite, > 0 and <= 1e5 mm when the dimension is used;
//   qform_code>0   quatern_b, c, d finite with b^2 + c^2 + d^2 <= 1 (a unit quaternion's
//                  vector part); qoffset finite, |x| <= 1e7 mm;
//   sform_code>0   srow_x/y/z finite, |x| <= 1e7 mm, and the 3x3 part not singular (each
//                  column's length in (0, 1e5] mm, |det| >= 1e-6 x the product of lengths).
// NIfTI-1 (348-byte header) and NIfTI-2 (540), either byte order, .nii or .nii.gz; a file too
// short for its header is left to the reader's own refusal. Cost: reads the header only.

#include <filesystem>

namespace skelnav {

void require_possible_nifti_geometry(const std::filesystem::path& path);

}  // namespace skelnav
