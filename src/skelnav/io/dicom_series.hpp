#pragma once
// DICOM folders (io/ internal): the series of a folder as GDCM sorts them, the one to read,
// its header, and its voxels decoded file by file over ctx's threads (a compressed series,
// JPEG 2000 say, decodes about twice as fast on two cores). Values after the rescale
// (RescaleSlope/Intercept: HU for CT) and, for an RT dose, DoseGridScaling (Gy).

#include <cstdint>
#include <filesystem>
#include <functional>

#include "skelnav/core/run_context.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/io/image_info.hpp"

namespace skelnav::detail {

/// read_image_info for a DICOM folder, or one DICOM file (its series, in its folder).
ImageInfo read_dicom_info(const std::filesystem::path& path, const ReadOptions& options);

/// The voxels of the series `info` (of read_dicom_info) describes: its series_files, slice k =
/// file k (the folder is not sorted again), checked:
/// every file complete, evenly spaced slice positions, no cine. Throws InputError (which file,
/// what is wrong, what to do). Progress "reading DICOM series" per file; Cancelled on cancel.
/// The same voxels for any ctx.threads.
ScalarVolume read_dicom_voxels(const ImageInfo& info, const RunContext& ctx);
LabelVolume read_dicom_labels(const ImageInfo& info, const RunContext& ctx);

/// The same voxels slab by slab (scan_slabs.hpp's contract): the files of slices [k0, k0 +
/// slices) decoded over ctx's threads into one slab's buffer, then visit(k0, slices, values),
/// the buffer reused, so memory is one slab, not the scan. The slice positions are checked once
/// every file is read: a refusal may come after slabs were visited. A series whose files are not
/// one slice each is read whole and handed out in slabs.
void read_dicom_voxel_slabs(const ImageInfo& info, int64_t slab_slices,
                            const std::function<void(int64_t, int64_t, const float*)>& visit, const RunContext& ctx);
void read_dicom_label_slabs(const ImageInfo& info, int64_t slab_slices,
                            const std::function<void(int64_t, int64_t, const int64_t*)>& visit, const RunContext& ctx);

}  // namespace skelnav::detail
