#pragma once
// A scan's voxels slab by slab (a slab: consecutive slices along k), so a command that needs
// only what the voxels select (a mask's region) never holds the scan as a whole.
//
// The values are exactly read_scan's (floats, after the file's scaling) or read_labels'
// (int64, exact), slab after slab from k = 0 up. NRRD, NIfTI and MetaImage payloads are
// decoded a slab at a time (voxel_stream.hpp's read_payload_pieces: the stored values of one
// slab, then their conversion); a DICOM series a slab's files at a time, decoded over the
// threads (dicom_series.hpp; a multi-frame file is read whole and handed out in slabs).
//
// Errors: what read_scan / read_labels refuse, with their messages. A compressed payload's
// size is known only at its end, so a refusal may come after slabs were visited: build
// nothing final from them until the call returns.
// Cost: one pass over the payload; memory: one slab in the stored type and one converted
// (slab_slices x nx x ny values each) plus a 1 MB buffer. Progress: ctx.report(stage,
// fraction) after each slab; a cancel throws Cancelled there.

#include <cstdint>
#include <functional>
#include <string>

#include "skelnav/core/run_context.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

/// Receives slices [k0, k0 + slices) of the chosen volume, x fastest then y then k
/// (slices x nx x ny values); the buffer is reused for the next slab.
template <class T>
using SlabVisitor = std::function<void(int64_t k0, int64_t slices, const T* values)>;

struct SlabReadOptions {
  /// Slices per slab (at least 1); 0: enough slices for about 4M voxels a slab.
  int64_t slab_slices = 0;
  std::string stage = "reading";  // the progress stage's name
};

/// read_scan's values of the file `info` describes (read_image_info(path, options)), slab by slab.
void read_scan_slabs(const ImageInfo& info, const ReadOptions& options, const SlabReadOptions& slabs,
                     const SlabVisitor<float>& visit, const RunContext& ctx = {});
/// read_labels' values, slab by slab; InputError as read_labels for a file of floats.
void read_label_slabs(const ImageInfo& info, const ReadOptions& options, const SlabReadOptions& slabs,
                      const SlabVisitor<int64_t>& visit, const RunContext& ctx = {});

/// The stored values themselves (machine byte order), slab by slab, for a file of 8- or 16-bit
/// integers read as they are (no scaling; not DICOM): a mask tested on them skips the
/// conversion of every voxel. Returns false, reading nothing, for any other file (then
/// read_scan_slabs or read_label_slabs give its values).
using StoredSlabVisitor = std::function<void(int64_t k0, int64_t slices, StoredType type, const void* values)>;
bool read_small_integer_slabs(const ImageInfo& info, const ReadOptions& options, const SlabReadOptions& slabs,
                              const StoredSlabVisitor& visit, const RunContext& ctx = {});

/// The slices per slab that SlabReadOptions{slab_slices = 0} gives for a grid.
int64_t default_slab_slices(const Geometry& grid);

}  // namespace skelnav
