// A payload written slab by slab, raw or as one gzip member (see slab_payload.hpp).

#include "skelnav/io/slab_payload.hpp"

#include <zlib.h>

#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/io/scan_slabs.hpp"

namespace skelnav {

namespace fs = std::filesystem;

SlabOutput::SlabOutput(const fs::path& path) : f_(path, std::ios::binary | std::ios::trunc), path_(path) {
  if (!f_) fail();
}

void SlabOutput::write(const void* data, size_t bytes) {
  f_.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!f_) fail();
}

void SlabOutput::close() {
  f_.close();
  if (!f_) fail();
}

void SlabOutput::fail() const {
  throw InputError("cannot write " + path_.string() + ": the file cannot be written; check that the folder exists, "
                   "is writable and has space");
}

namespace {

// Raw deflate of one slab, ended by a sync flush (byte-aligned, not final), so pieces deflated
// apart join into one stream; the final empty block comes after the last.
std::vector<unsigned char> deflate_piece(const unsigned char* data, size_t n, int flush) {
  z_stream z{};
  // Level 1: a field is mostly one value, which it packs about as well as ITK's level does, at
  // twice level 6's speed (on the colon phantom's DFB: 7.0 MB in 0.65 s against 5.0 MB in 1.4 s).
  if (deflateInit2(&z, 1, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("zlib: deflateInit2 failed");
  std::vector<unsigned char> out(deflateBound(&z, static_cast<uLong>(n)) + 16);
  z.next_in = const_cast<unsigned char*>(data);
  z.avail_in = static_cast<uInt>(n);
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  const int r = deflate(&z, flush);
  const size_t used = out.size() - z.avail_out;
  deflateEnd(&z);
  if (r != Z_OK && r != Z_STREAM_END) throw std::runtime_error("zlib: deflate failed");
  out.resize(used);
  return out;
}

void put_le32(SlabOutput& out, uint32_t v) {
  const unsigned char b[4] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                              static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 24)};
  out.write(b, 4);
}

// Whether every value of the slab equals its first (its bytes say so).
bool constant(const std::vector<unsigned char>& slab, size_t width) {
  for (size_t at = width; at < slab.size(); at += width)
    if (std::memcmp(slab.data(), slab.data() + at, width) != 0) return false;
  return true;
}

}  // namespace

void write_slab_payload(SlabOutput& out, const Geometry& g, StoredType type, const SlabFiller& fill, bool gzip,
                        std::span<const unsigned char> gzip_prefix) {
  const size_t width = static_cast<size_t>(stored_type_bytes(type));
  const int64_t slice = g.dims[0] * g.dims[1];
  const int64_t per_slab = default_slab_slices(g);
  std::vector<unsigned char> slab;
  if (gzip) {
    const unsigned char magic[10] = {0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3};  // no name, no time: deterministic
    out.write(magic, sizeof magic);
  }
  uLong crc = crc32(0L, Z_NULL, 0);
  uint64_t total = 0;
  if (gzip && !gzip_prefix.empty()) {
    const std::vector<unsigned char> piece = deflate_piece(gzip_prefix.data(), gzip_prefix.size(), Z_SYNC_FLUSH);
    out.write(piece.data(), piece.size());
    crc = crc32(crc, gzip_prefix.data(), static_cast<uInt>(gzip_prefix.size()));
    total += gzip_prefix.size();
  }
  // Constant slabs, by their value's bytes and size: deflated once.
  std::map<std::pair<std::string, int64_t>, std::pair<std::vector<unsigned char>, uLong>> constant_pieces;
  for (int64_t k0 = 0; k0 < g.dims[2]; k0 += per_slab) {
    const int64_t slices = std::min(per_slab, g.dims[2] - k0);
    slab.resize(static_cast<size_t>(slices * slice) * width);
    fill(k0, slices, slab.data());
    total += slab.size();
    if (!gzip) {
      out.write(slab.data(), slab.size());
      continue;
    }
    const bool same = constant(slab, width);
    const auto key = std::make_pair(std::string(reinterpret_cast<const char*>(slab.data()), width), slices);
    auto it = same ? constant_pieces.find(key) : constant_pieces.end();
    if (it == constant_pieces.end()) {
      std::pair<std::vector<unsigned char>, uLong> piece{
          deflate_piece(slab.data(), slab.size(), Z_SYNC_FLUSH),
          crc32(0L, slab.data(), static_cast<uInt>(slab.size()))};
      if (!same) {
        out.write(piece.first.data(), piece.first.size());
        crc = crc32_combine(crc, piece.second, static_cast<z_off_t>(slab.size()));
        continue;
      }
      it = constant_pieces.emplace(key, std::move(piece)).first;
    }
    out.write(it->second.first.data(), it->second.first.size());
    crc = crc32_combine(crc, it->second.second, static_cast<z_off_t>(slab.size()));
  }
  if (gzip) {
    const std::vector<unsigned char> end = deflate_piece(nullptr, 0, Z_FINISH);  // the final, empty block
    out.write(end.data(), end.size());
    put_le32(out, static_cast<uint32_t>(crc));
    put_le32(out, static_cast<uint32_t>(total));  // ISIZE: the length modulo 2^32
  }
}

}  // namespace skelnav
