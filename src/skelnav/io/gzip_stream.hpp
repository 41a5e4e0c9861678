#pragma once
// How many bytes a gzip stream inside a file decompresses to, to tell a cut or corrupt
// compressed payload (NIfTI .nii.gz, NRRD "encoding: gzip") from a whole one before a reader
// fills part of a volume with it, or allocates what a wrong header promises.

#include <cstdint>
#include <filesystem>
#include <string>

namespace skelnav {

struct GzipStreamBytes {
  uint64_t bytes = 0;  // decompressed bytes (== expected when the trailer already says so)
  bool cut = false;    // the stream ends before its trailer
  bool corrupt = false;
  std::string error;   // zlib's message when corrupt
};

/// The decompressed size of the gzip stream (one or several members) starting at byte
/// `offset` of `path`. Cost: when the last trailer's size field equals `expected` modulo 2^32
/// (RFC 1952; a cut stream ends in compressed data, so the chance of a false match is 2^-32),
/// nothing is decompressed; otherwise the stream is read to its end (O(its size), 1 MB buffer).
/// Data that is not gzip at `offset` is reported as corrupt.
GzipStreamBytes gzip_stream_bytes(const std::filesystem::path& path, uint64_t offset, uint64_t expected);

}  // namespace skelnav
