#pragma once
// The voxel data of a scan file read byte-exact, as the file stores it: the one place where
// skelnav decodes a payload (NRRD's raw, gzip, bzip2, ascii/text and hex encodings; NIfTI's
// .nii and .nii.gz; MetaImage's raw and zlib data), in either byte order, with the header's
// byte and line skips honoured.
//
// The payload must hold exactly the values the header promises (dims x type size, after
// decompression and skips): a stream one byte longer or shorter is refused with both sizes,
// never read shifted or padded (what pynrrd and nibabel refuse, we refuse). Sizes a header
// claims are never trusted for an allocation: a raw payload is checked against the file's size
// first; a compressed one is decompressed in 1 MB chunks, keeping only the values asked for,
// and stops one chunk past the promise (gzip's stored size, modulo 2^32, is not read).
//
// Cost: one pass over the payload (decompression included); memory: the kept values in their
// stored type plus a 1 MB buffer (read_payload_pieces: one piece of them). Thread safety: independent calls may run concurrently.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace skelnav {

/// The voxel types a scan file may store (the closed set every reader dispatches on).
enum class StoredType { kUint8, kInt8, kUint16, kInt16, kUint32, kInt32, kUint64, kInt64, kFloat32, kFloat64 };

/// Bytes per value: 1, 2, 4 or 8.
uint64_t stored_type_bytes(StoredType type);
/// "uint8", "int16", "float32"...: the names `skelnav info` prints.
const char* stored_type_name(StoredType type);
bool stored_type_is_integer(StoredType type);

enum class PayloadEncoding {
  kRaw,    // the bytes as they are
  kGzip,   // gzip or zlib (deflate) streams, one or several members, told apart by their magic
  kBzip2,  // bzip2 streams, one or several
  kAscii,  // decimal numbers separated by white space or commas (NRRD "ascii"/"text"/"txt")
  kHex,    // two hex digits per byte, white space between ignored (NRRD "hex")
};

/// Where a payload lies and what it holds.
struct PayloadSource {
  std::filesystem::path file;  // the file holding the payload (the header's own file, or its data file)
  uint64_t offset = 0;         // bytes of the file before the payload (an attached header)
  PayloadEncoding encoding = PayloadEncoding::kRaw;
  int64_t line_skip = 0;       // lines of the file skipped at `offset` before the payload (NRRD)
  /// Bytes skipped before the values: in the file for raw, ascii and hex data, in the
  /// decompressed stream for gzip and bzip2 (NRRD's rule; a NIfTI's vox_offset in a .nii.gz).
  /// -1 (raw only): the values are the file's last bytes, whatever precedes them.
  int64_t byte_skip = 0;
  std::string byte_skip_field = "byte skip";  // how the header names it: "byte skip", "vox_offset", "HeaderSize"
  StoredType type = StoredType::kUint8;
  bool big_endian = false;     // the byte order of the values (ignored for 1-byte types and ascii)
  uint64_t values = 0;         // every value of the file (all its volumes): the product of its dims
  std::string what;            // how messages name the file, e.g. "scan.nhdr (data file scan.raw.gz)"
  std::string fix;             // what to do when the size is wrong, after "; " (empty: a default)
};

/// Values [first, first + count) of the payload, in the machine's byte order, as stored
/// (count x stored_type_bytes bytes). Throws InputError (naming `what`, the field, both sizes
/// and what to do) when the file cannot be opened, is not a regular file, the compressed data
/// is corrupt or cut, the payload holds more or fewer than `values` values, a number of an
/// ascii payload does not parse or does not fit the type, or first + count > values.
std::vector<unsigned char> read_payload(const PayloadSource& source, uint64_t first, uint64_t count);

/// The same values in pieces, so a scan never has to be in memory as a whole: calls
/// visit(values, first_value, value_count) for consecutive pieces of [first, first + count),
/// each of `piece_values` values (the last may be shorter; piece_values 0: one piece), in
/// the machine's byte order as stored. The buffer handed to visit is reused for the next piece.
/// Refuses what read_payload refuses, with the same messages. A raw payload's size is checked
/// before any piece; a compressed or text payload's only at its end, after its pieces were
/// visited: a caller keeps nothing it built from them unless this returns.
/// threads != 1 (and two cores): the payload is decoded (inflated) on a second thread a piece
/// ahead while visit runs on the caller's; the same pieces in the same order either way.
/// Memory: one piece plus a 1 MB buffer (two pieces more with the second thread).
using PayloadVisitor = std::function<void(const unsigned char* values, uint64_t first_value, uint64_t value_count)>;
/// The most room a reader makes for a piece before its data has arrived (a header may claim a
/// piece of gigabytes that its file does not hold; fuzz-mhd: an 878-byte file whose dims made a
/// 15 GB slab): a larger piece's buffer grows with its data.
inline constexpr uint64_t kMaxRoomBeforeDataBytes = uint64_t{64} << 20;
void read_payload_pieces(const PayloadSource& source, uint64_t first, uint64_t count, uint64_t piece_values,
                         const PayloadVisitor& visit, int threads = 1);

/// Converts n stored values (machine byte order) to float, as value * slope + intercept
/// (slope 1, intercept 0: the plain values).
void convert_stored(StoredType type, const unsigned char* src, float* dst, uint64_t n, double slope = 1,
                    double intercept = 0);
/// Converts n stored integer values to int64, exact. Throws InputError naming `what` for a
/// float type, or a uint64 value beyond 2^63 - 1.
void convert_stored(StoredType type, const unsigned char* src, int64_t* dst, uint64_t n, const std::string& what);

}  // namespace skelnav
