#pragma once
// The voxel payload of a file written slab by slab (nrrd_slab_writer.hpp, nifti_slab_writer.hpp,
// metaimage_slab_writer.hpp): raw, or one gzip member or zlib stream of independently deflated
// slabs (pigz's method: the pieces, each ended by a sync flush, join into one stream and their
// checksums are combined, so every reader sees an ordinary stream). A gzip member lists its
// pieces in its header's extra field (gzip_piece_index.hpp), so skelnav reads them in parallel. A slab holding one value throughout (beyond the region's box, most of a
// scan) is deflated once and its bytes reused. Deterministic: the bytes depend on the slab size,
// never on timing.
//
// Cost: one pass over the scan's voxels to fill and compress (ISA-L's igzip), the slabs deflated
// a batch at a time over the cores (at most 4 a batch; the same bytes for any number), a batch
// while the next is filled; memory: two batches of slabs, values and compressed bytes (plus the
// constant slabs').

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <span>
#include <string>

#include "skelnav/core/geometry.hpp"
#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

/// Fills slices [k0, k0 + slices) of the volume, x fastest (slices x nx x ny values of the
/// file's type, in the machine's byte order) into `out`; slabs are asked for in order.
using SlabFiller = std::function<void(int64_t k0, int64_t slices, unsigned char* out)>;

/// A number in a text header (NRRD, MetaImage) as ITK writes it: 17 significant digits, 0 not
/// "-0".
std::string header_number(double v);

/// A file being written: every failure is an InputError naming the file (folder missing, not
/// writable, full).
class SlabOutput {
 public:
  explicit SlabOutput(const std::filesystem::path& path);
  void write(const void* data, size_t bytes);
  /// Replaces bytes already written at `offset` (a size known only at the end), then goes on at
  /// the end.
  void overwrite(uint64_t offset, const void* data, size_t bytes);
  /// Bytes written so far (where the next write goes).
  uint64_t position();
  void close();

 private:
  [[noreturn]] void fail() const;
  std::ofstream f_;
  std::filesystem::path path_;
};

enum class SlabEncoding {
  kRaw,
  kGzip,  // one gzip member (NRRD, NIfTI)
  kZlib,  // one zlib stream (MetaImage's CompressedData)
};

/// Writes the payload of grid g (values of `type`, filled slab by slab) and returns its size in
/// bytes as written. Compressed: one stream holding `prefix` (bytes deflated before the voxels,
/// e.g. a NIfTI header) and the voxels.
uint64_t write_slab_payload(SlabOutput& out, const Geometry& g, StoredType type, const SlabFiller& fill,
                            SlabEncoding encoding, std::span<const unsigned char> prefix = {});

}  // namespace skelnav
