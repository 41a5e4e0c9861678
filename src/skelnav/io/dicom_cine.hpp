#pragma once
// Whether a multi-frame DICOM file is a cine: frames one after another in time (XA or US
// cine, a fluoroscopy run), not slices in space. GDCM takes the Frame Time (ms) as the
// spacing between slices (mm) of such a file, so it would be read as a volume of made-up
// thickness.

#include <filesystem>
#include <string>

namespace skelnav {

/// What makes `path` a cine, for a message ("its 40 frames are 33.3 ms apart in time
/// (NumberOfFrames 40, FrameTime (0018,1063) 33.3 ms) and have no positions in space");
/// empty when it is not one. A cine here: NumberOfFrames > 1, a Frame Time (0018,1063) or
/// Frame Time Vector (0018,1065), and neither per-frame functional groups (5200,9230, which
/// give enhanced CT/MR frames their positions) nor a Spacing Between Slices (0018,0088).
/// Cost: the file's header up to its pixel data (GDCM); files GDCM cannot parse give "".
std::string dicom_cine_frames(const std::filesystem::path& path);

}  // namespace skelnav
