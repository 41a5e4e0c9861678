#pragma once
// Every fuzz target (one file each in targets/), in one table for the replay and the seeds.

#include <array>
#include <cstddef>
#include <cstdint>

namespace skelnav::fuzz {

// Our own JSON files.
int skeleton_json(const uint8_t* data, size_t size);      // *.skel.json
int pose(const uint8_t* data, size_t size);               // a pose or a poses file (render --pose)
int camera_script(const uint8_t* data, size_t size);      // navigate --script
int camera_params(const uint8_t* data, size_t size);      // a script's or the viewer's "params"
int transfer_function(const uint8_t* data, size_t size);  // *.tf.json
int viewer_script(const uint8_t* data, size_t size);      // skelnav-view --script
int findings(const uint8_t* data, size_t size);           // skelnav-view --findings
// Scans, through the readers a user's file reaches (header only, as `info`, then the voxels).
int nrrd(const uint8_t* data, size_t size);               // .nrrd (attached data)
int nhdr(const uint8_t* data, size_t size);               // .nhdr + its data file (split_header_and_data)
int nifti(const uint8_t* data, size_t size);              // .nii
int nifti_gz(const uint8_t* data, size_t size);           // .nii.gz
int mha(const uint8_t* data, size_t size);                // .mha (attached data)
int mhd(const uint8_t* data, size_t size);                // .mhd + its data file
int dicom(const uint8_t* data, size_t size);              // one DICOM file, and the folder holding it

struct NamedTarget {
  const char* name;
  int (*run)(const uint8_t* data, size_t size);
};

inline constexpr std::array kTargets = {
    NamedTarget{"skeleton_json", skeleton_json}, NamedTarget{"pose", pose},
    NamedTarget{"camera_script", camera_script}, NamedTarget{"camera_params", camera_params},
    NamedTarget{"transfer_function", transfer_function}, NamedTarget{"viewer_script", viewer_script},
    NamedTarget{"findings", findings}, NamedTarget{"nrrd", nrrd},
    NamedTarget{"nhdr", nhdr}, NamedTarget{"nifti", nifti},
    NamedTarget{"nifti_gz", nifti_gz}, NamedTarget{"mha", mha},
    NamedTarget{"mhd", mhd}, NamedTarget{"dicom", dicom},
};

}  // namespace skelnav::fuzz
