// NRRD written slab by slab (see nrrd_slab_writer.hpp). Sections: the header, the gzip member
// of independently deflated slabs, the file.

#include "skelnav/io/nrrd_slab_writer.hpp"

#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/scan_slabs.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- the header

std::string number(double v) {
  if (v == 0) return "0";  // (no "-0")
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string header(const Geometry& g, StoredType type, bool gzip) {
  std::string h = "NRRD0004\n# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n";
  h += type == StoredType::kFloat32 ? "type: float\n" : "type: unsigned char\n";
  h += "dimension: 3\nspace: left-posterior-superior\n";
  h += "sizes: " + std::to_string(g.dims[0]) + " " + std::to_string(g.dims[1]) + " " + std::to_string(g.dims[2]) + "\n";
  h += "space directions:";
  for (int c = 0; c < 3; ++c) {  // column c of the direction, times spacing c
    h += " (";
    for (int r = 0; r < 3; ++r) {
      if (r) h += ",";  // (+= : GCC 12 warns falsely on "," + string, its bug 105329)
      h += number(g.direction[static_cast<size_t>(3 * r + c)] * g.spacing_mm[c]);
    }
    h += ")";
  }
  h += "\nkinds: domain domain domain\n";
  if (type != StoredType::kUint8) h += "endian: little\n";
  h += gzip ? "encoding: gzip\n" : "encoding: raw\n";
  h += "space origin: (" + number(g.origin_mm[0]) + "," + number(g.origin_mm[1]) + "," + number(g.origin_mm[2]) + ")\n\n";
  return h;
}

// ---------------------------------------------------------------- one gzip member of slabs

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

class Output {
 public:
  explicit Output(const fs::path& path) : f_(path, std::ios::binary | std::ios::trunc), path_(path) {
    if (!f_) fail();
  }
  void write(const void* p, size_t n) {
    f_.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
    if (!f_) fail();
  }
  void close() {
    f_.close();
    if (!f_) fail();
  }

 private:
  [[noreturn]] void fail() const {
    throw InputError("cannot write " + path_.string() + ": the file cannot be written; check that the folder exists, "
                     "is writable and has space");
  }
  std::ofstream f_;
  fs::path path_;
};

void put_le32(Output& out, uint32_t v) {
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

void write_payload(Output& out, const Geometry& g, StoredType type, const SlabFiller& fill, bool gzip) {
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

}  // namespace

bool writes_nrrd_slabs(const fs::path& path) {
  std::string ext = full_extension(path);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".nrrd";
}

void write_nrrd_slabs(const fs::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                      const WriteOptions& options) {
  if (type != StoredType::kFloat32 && type != StoredType::kUint8)
    throw std::invalid_argument("write_nrrd_slabs writes float32 or uint8");
  if (g.voxel_count() <= 0) throw InputError("cannot write " + path.string() + ": the volume is empty");
  write_file_atomically(path, [&](const fs::path& temporary) {
    Output out(temporary);
    const std::string h = header(g, type, options.compress);
    out.write(h.data(), h.size());
    write_payload(out, g, type, fill, options.compress);
    out.close();
  });
}

}  // namespace skelnav
