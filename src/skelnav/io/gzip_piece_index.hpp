#pragma once
// The index of a gzip member skelnav writes (io/slab_payload.hpp): its slabs are deflated as
// independent pieces (each from a fresh state, ended by a sync flush on a byte boundary), and the
// member's header lists each piece's compressed and decompressed size in an extra field (RFC 1952
// FEXTRA, subfield "Sk"), which every other gzip reader skips. A reader that finds it inflates
// the pieces in parallel (io/voxel_stream.cpp); one that does not reads an ordinary gzip member.
//
// The field: XLEN (2 bytes), then the subfield 'S' 'k', its LEN (2 bytes), a version (4 bytes,
// 1), the piece count n (4 bytes) and n pairs (compressed, decompressed; 4 bytes each), all
// little endian. At most kMaxPieces pieces (the field's 65535 bytes).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace skelnav::gzip_index {

struct Piece {
  uint32_t compressed_bytes = 0;
  uint32_t decompressed_bytes = 0;
};

inline constexpr size_t kMaxPieces = 8190;

/// The block that ends a stream of pieces (each ended by a sync flush): empty, fixed Huffman
/// codes, BFINAL set (the bits 1, 10 and the 7-bit end code), padded to a byte.
inline constexpr unsigned char kFinalEmptyBlock[2] = {0x03, 0x00};

/// The extra field (XLEN included) listing `pieces`; empty when there are more than kMaxPieces.
std::vector<unsigned char> extra_field(const std::vector<Piece>& pieces);

/// A gzip member's header read from its first bytes: its length (the pieces start there) and
/// its pieces when it carries the index. nullopt: not a gzip header, or one without a valid
/// index (the member is then read as any other).
struct Header {
  size_t bytes = 0;
  std::vector<Piece> pieces;
};
std::optional<Header> parse_indexed_header(const unsigned char* data, size_t available);

/// Reads `n` bytes of the file at `at` into dst; returns how many there were. Called from
/// several threads at once (a pread, not a seek and read).
using ReadAt = std::function<size_t(uint64_t at, unsigned char* dst, size_t n)>;

/// The indexed member at `at` (of a file of file_size bytes) inflated piece by piece, up to
/// `threads` pieces at once, each piece's bytes handed to `put` in order. nullopt, having read
/// nothing, when the member carries no index, or one that does not fit the file or claims more
/// than max_bytes in all (the caller then reads it as any member; so an index is never trusted
/// for more than the data it describes). Otherwise the offset after the member's trailer, its
/// CRC-32 and length checked. A piece that does not inflate to its size, a bad end or checksum:
/// fail(why) (which throws).
std::optional<uint64_t> inflate_indexed_member(uint64_t at, uint64_t file_size, const ReadAt& read, uint64_t max_bytes,
                                               int threads, const std::function<void(const unsigned char*, size_t)>& put,
                                               const std::function<void(const std::string&)>& fail);

}  // namespace skelnav::gzip_index
