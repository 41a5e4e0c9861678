// gzip members that list their pieces (gzip_piece_index.hpp): what skelnav writes carries the
// index, other readers still read it (zlib's own gzip reader), skelnav reads it the same over
// one thread or two (and stops when its reader does), a damaged piece is refused, and an index that does not fit is ignored.

#include "skelnav/io/gzip_piece_index.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/io/scan_slabs.hpp"
#include "skelnav/io/volume_slab_writer.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A float volume of several slabs (default_slab_slices: 4 for 1024 x 1024 slices), as a gzip NRRD.
struct Written {
  ScalarVolume volume;
  fs::path path;
  size_t payload_at = 0;  // the gzip member's first byte
};

Written write_field(const fs::path& dir) {
  Written w;
  Geometry g;
  g.dims = {1024, 1024, 10};
  w.volume = ScalarVolume(g, 0.f);
  for (size_t v = 0; v < w.volume.voxels.size(); ++v) w.volume.voxels[v] = static_cast<float>((v * 2654435761u) % 1000);
  w.path = dir / "field.nrrd";
  const int64_t slice = g.dims[0] * g.dims[1];
  EXPECT_TRUE(write_volume_slabs(w.path, g, StoredType::kFloat32, [&](int64_t k0, int64_t slices, unsigned char* out) {
    std::memcpy(out, w.volume.voxels.data() + k0 * slice, static_cast<size_t>(slices * slice) * sizeof(float));
  }));
  w.payload_at = testing::read_text(w.path).find("\n\n") + 2;
  return w;
}

TEST(GzipPieceIndex, WhatSkelnavWritesListsItsPiecesAndReadsTheSameOnAnyThreads) {
  const fs::path dir = testing::scratch_dir();
  const Written w = write_field(dir);
  const std::string bytes = testing::read_text(w.path);
  const auto* member = reinterpret_cast<const unsigned char*>(bytes.data()) + w.payload_at;
  const auto header = gzip_index::parse_indexed_header(member, bytes.size() - w.payload_at);
  ASSERT_TRUE(header.has_value());
  ASSERT_EQ(header->pieces.size(), 3u);  // slabs of 4, 4 and 2 slices
  EXPECT_EQ(header->pieces[0].decompressed_bytes, 4u * 1024 * 1024 * 4);
  EXPECT_EQ(header->pieces[2].decompressed_bytes, 2u * 1024 * 1024 * 4);
  // zlib's own reader (as ITK's, pynrrd's and Python's gzip) skips the extra field.
  std::vector<unsigned char> plain(w.volume.voxels.size() * sizeof(float));
  z_stream z{};
  ASSERT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  z.next_in = const_cast<unsigned char*>(member);
  z.avail_in = static_cast<uInt>(bytes.size() - w.payload_at);
  z.next_out = plain.data();
  z.avail_out = static_cast<uInt>(plain.size());
  EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END);
  inflateEnd(&z);
  EXPECT_EQ(std::memcmp(plain.data(), w.volume.voxels.data(), plain.size()), 0);
  // skelnav: whole, and slab by slab over one thread and two.
  EXPECT_EQ(read_scan(w.path).voxels, w.volume.voxels);
  const ImageInfo info = read_image_info(w.path);
  for (const int threads : {1, 2}) {
    RunContext ctx;
    ctx.threads = threads;
    std::vector<float> got;
    read_scan_slabs(info, {}, {.slab_slices = 3}, [&](int64_t, int64_t slices, const float* v) {
      got.insert(got.end(), v, v + slices * 1024 * 1024);
    }, ctx);
    EXPECT_EQ(got, w.volume.voxels) << threads << " threads";
    // A reader that stops (a cancel) while later pieces are being inflated: the inflating
    // workers are stopped and joined, and the stop reaches the caller.
    struct Cancelled {};
    int seen = 0;
    EXPECT_THROW(read_scan_slabs(info, {}, {.slab_slices = 1}, [&](int64_t, int64_t, const float*) {
      if (++seen == 2) throw Cancelled();
    }, ctx), Cancelled) << threads << " threads";
    EXPECT_EQ(seen, 2);
  }
}

TEST(GzipPieceIndex, AReadThatFailsOnAnInflatingThreadReachesTheCaller) {
  // The pieces are read on the inflating threads: a read that throws there (a disk error) must
  // come out of the call as its error, on one thread and two, not end the program.
  const fs::path dir = testing::scratch_dir();
  const Written w = write_field(dir);
  const std::string bytes = testing::read_text(w.path);
  const auto header = gzip_index::parse_indexed_header(reinterpret_cast<const unsigned char*>(bytes.data()) + w.payload_at,
                                                       bytes.size() - w.payload_at);
  ASSERT_TRUE(header.has_value());
  const size_t second_piece = w.payload_at + header->bytes + header->pieces[0].compressed_bytes;
  for (const int threads : {1, 2}) {
    size_t put_bytes = 0;
    const auto read = [&](uint64_t at, unsigned char* dst, size_t n) -> size_t {
      if (at == second_piece) throw InputError("the disk failed");
      const size_t got = std::min(n, bytes.size() - static_cast<size_t>(at));
      std::memcpy(dst, bytes.data() + at, got);
      return got;
    };
    EXPECT_THROW(gzip_index::inflate_indexed_member(
                     w.payload_at, bytes.size(), read, w.volume.voxels.size() * sizeof(float), threads,
                     [&](const unsigned char*, size_t n) { put_bytes += n; },
                     [](const std::string& why) { throw InputError(why); }),
                 InputError)
        << threads << " threads";
    EXPECT_EQ(put_bytes, size_t{header->pieces[0].decompressed_bytes}) << "the pieces before it, in order";
  }
}

TEST(GzipPieceIndex, ADamagedPieceIsRefusedAndAnIndexThatDoesNotFitIsIgnored) {
  const fs::path dir = testing::scratch_dir();
  const Written w = write_field(dir);
  const std::string bytes = testing::read_text(w.path);
  // A byte in the middle of the second piece flipped: refused, naming the file, exit-2 kind.
  std::string damaged = bytes;
  damaged[damaged.size() / 2] = static_cast<char>(damaged[damaged.size() / 2] ^ 0x5A);
  write_bytes(dir / "damaged.nrrd", damaged);
  try {
    read_scan(dir / "damaged.nrrd");
    ADD_FAILURE() << "read a damaged file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("damaged.nrrd"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("compressed voxel data"), std::string::npos) << e.what();
  }
  // The index's piece boundary moved by a byte (the first piece's sync marker cut short, the
  // second piece given its last byte): the first piece no longer inflates to exactly its
  // size and end, so the file is refused, not read with the pieces misplaced.
  for (const int shift : {-1, 1}) {
    std::string moved = bytes;
    const size_t first = w.payload_at + 24, second = first + 8;  // the pieces' compressed sizes
    const auto put32 = [&](size_t at, uint32_t v) {
      for (int b = 0; b < 4; ++b) moved[at + static_cast<size_t>(b)] = static_cast<char>(v >> (8 * b));
    };
    const auto get32 = [&](size_t at) {
      uint32_t v = 0;
      for (int b = 0; b < 4; ++b) v |= uint32_t{static_cast<unsigned char>(moved[at + static_cast<size_t>(b)])} << (8 * b);
      return v;
    };
    put32(first, get32(first) + static_cast<uint32_t>(shift));
    put32(second, get32(second) - static_cast<uint32_t>(shift));
    write_bytes(dir / "moved.nrrd", moved);
    try {
      read_scan(dir / "moved.nrrd");
      ADD_FAILURE() << "read a file whose pieces are misplaced by " << shift;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("piece 1 of 3"), std::string::npos) << e.what();
    }
  }
  // The index's version changed: not an index skelnav knows, so the member is read as any.
  std::string other = bytes;
  other[w.payload_at + 16] = 9;
  write_bytes(dir / "other.nrrd", other);
  EXPECT_EQ(read_scan(dir / "other.nrrd").voxels, w.volume.voxels);
  // A piece claimed 16 MB larger than it is: more than the header's volume holds, so ignored too.
  std::string claims = bytes;
  claims[w.payload_at + 24 + 4 + 3] = static_cast<char>(claims[w.payload_at + 24 + 4 + 3] + 1);
  write_bytes(dir / "claims.nrrd", claims);
  EXPECT_EQ(read_scan(dir / "claims.nrrd").voxels, w.volume.voxels);
}

}  // namespace
}  // namespace skelnav
