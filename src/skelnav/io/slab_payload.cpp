// A payload written slab by slab, raw or as one gzip member (see slab_payload.hpp).

#include "skelnav/io/slab_payload.hpp"

#include <isa-l/igzip_lib.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/io/gzip_piece_index.hpp"
#include "skelnav/io/scan_slabs.hpp"

namespace skelnav {

namespace fs = std::filesystem;

std::string header_number(double v) {
  if (v == 0) return "0";  // (no "-0")
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

SlabOutput::SlabOutput(const fs::path& path) : f_(path, std::ios::binary | std::ios::trunc), path_(path) {
  if (!f_) fail();
}

void SlabOutput::write(const void* data, size_t bytes) {
  f_.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!f_) fail();
}

void SlabOutput::overwrite(uint64_t offset, const void* data, size_t bytes) {
  f_.seekp(static_cast<std::streamoff>(offset));
  write(data, bytes);
  f_.seekp(0, std::ios::end);
  if (!f_) fail();
}

uint64_t SlabOutput::position() {
  const auto at = f_.tellp();
  if (at < 0) fail();
  return static_cast<uint64_t>(at);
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
// apart join into one stream; the final empty block comes after the last
// (gzip_index::kFinalEmptyBlock).
// Deflated by ISA-L's igzip (Debian's libisal), level 2: on the colon phantom's int16 CT, 189 MB
// in the writer's slabs, 0.65 s to 111.1 MB where zlib's level 1 took 2.51 s to 111.7 MB; on its
// DFB (378 MB of floats, mostly 0) 0.045 s to 6.0 MB against 1.56 s to 7.0 MB. igzip's level 1
// packed the CT 5% larger, its level 3 took 10 times as long on the DFB. (One core each:
// bench/micro/codec_bench.cpp, skelnav-micro-bench --benchmark_filter=Deflate.) `scratch` holds the deflated
// bytes on their way, `level_buf` igzip's tables (both reused: fresh buffers a call, zeroed and
// faulted in, cost about as much as the deflate).
std::vector<unsigned char> deflate_piece(const unsigned char* data, size_t n, std::vector<unsigned char>& scratch,
                                         std::vector<unsigned char>& level_buf) {
  // Zeroed every call: igzip's level 2 reads tables an earlier deflate left in level_buf, and a
  // slab's bytes then depended on the slabs deflated before it on the same buffer, so on the
  // number of cores (the batch's size). Seen on brain_vessels_1's `--save-dfs`: a slab of it
  // deflated after others came out a few bytes longer than alone.
  level_buf.assign(ISAL_DEF_LVL2_DEFAULT, 0);
  // (Incompressible input comes out as stored blocks: 5 bytes of header each 64 KB at most.)
  scratch.resize(std::max(scratch.size(), n + n / 64 + 4096));
  isal_zstream z;
  isal_deflate_init(&z);
  z.level = 2;
  z.level_buf = level_buf.data();
  z.level_buf_size = static_cast<uint32_t>(level_buf.size());
  z.gzip_flag = IGZIP_DEFLATE;
  z.flush = SYNC_FLUSH;
  z.end_of_stream = 0;
  z.next_in = const_cast<unsigned char*>(data);
  z.avail_in = static_cast<uint32_t>(n);
  z.next_out = scratch.data();
  z.avail_out = static_cast<uint32_t>(scratch.size());
  // (All the input was taken and flushed when room is left in the output.)
  if (isal_deflate(&z) != COMP_OK || z.avail_in != 0 || z.avail_out == 0)
    throw std::runtime_error("igzip: isal_deflate failed");
  return {scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(scratch.size() - z.avail_out)};
}

void put_le32(SlabOutput& out, uint32_t v) {
  const unsigned char b[4] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                              static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 24)};
  out.write(b, 4);
}

void put_be32(SlabOutput& out, uint32_t v) {
  const unsigned char b[4] = {static_cast<unsigned char>(v >> 24), static_cast<unsigned char>(v >> 16),
                              static_cast<unsigned char>(v >> 8), static_cast<unsigned char>(v)};
  out.write(b, 4);
}

// The stream's checksum: gzip's CRC-32 or zlib's Adler-32, of pieces and of their joins.
struct Checksum {
  bool adler;
  uLong value = adler ? adler32(0L, Z_NULL, 0) : crc32(0L, Z_NULL, 0);
  uLong of(const unsigned char* data, size_t n) const {
    return adler ? adler32(adler32(0L, Z_NULL, 0), data, static_cast<uInt>(n))
                 : crc32(crc32(0L, Z_NULL, 0), data, static_cast<uInt>(n));
  }
  void join(uLong piece, size_t n) {
    value = adler ? adler32_combine(value, piece, static_cast<z_off_t>(n))
                  : crc32_combine(value, piece, static_cast<z_off_t>(n));
  }
};

// Counts what passes to the file.
struct CountedOutput {
  SlabOutput& out;
  uint64_t bytes = 0;
  void write(const void* data, size_t n) {
    out.write(data, n);
    bytes += n;
  }
};

// Whether every value of the slab equals its first (its bytes say so): every value equals the
// next one, one comparison of the slab with itself a value on (a call, not one a voxel).
bool constant(std::span<const unsigned char> slab, size_t width) {
  return slab.size() <= width || std::memcmp(slab.data(), slab.data() + width, slab.size() - width) == 0;
}

using Piece = std::pair<std::vector<unsigned char>, uLong>;  // deflated bytes, checksum

// A batch of slabs on its way to the file: filled by one call of the filler, then deflated one
// slab a thread on threads of its own while the next batch is filled (two batches in flight
// keep both cores busy: the filler's threads and the deflaters' would otherwise take turns).
struct Batch {
  std::vector<unsigned char> values;
  std::vector<std::span<const unsigned char>> slabs;  // into values
  std::vector<std::pair<std::string, int64_t>> keys;  // a constant slab's value bytes and size
  std::vector<bool> same, deflated_before;            // constant; deflated by an earlier batch
  std::vector<Piece> pieces;
  std::vector<std::exception_ptr> errors;
  std::vector<std::vector<unsigned char>> scratch, level_bufs;  // reused from batch to batch
  std::thread worker;
  ~Batch() {
    if (worker.joinable()) worker.join();
  }
  void cut(int64_t slab_values, size_t width) {
    const size_t n = (values.size() / width + static_cast<size_t>(slab_values) - 1) / static_cast<size_t>(slab_values);
    slabs.resize(n);
    for (size_t b = 0; b < n; ++b) {
      const size_t first = b * static_cast<size_t>(slab_values) * width;
      slabs[b] = std::span<const unsigned char>(values).subspan(
          first, std::min(static_cast<size_t>(slab_values) * width, values.size() - first));
    }
    keys.resize(n);
    same.assign(n, false);
    for (size_t b = 0; b < n; ++b) {
      same[b] = constant(slabs[b], width);
      keys[b] = {std::string(reinterpret_cast<const char*>(slabs[b].data()), width),
                 static_cast<int64_t>(slabs[b].size() / width)};
    }
  }
  // Deflates the slabs not deflated before, on a worker and n - 1 helpers.
  void start(const Checksum& sum) {
    const size_t n = slabs.size();
    pieces.assign(n, {});
    errors.assign(n, nullptr);
    scratch.resize(n);
    level_bufs.resize(n);
    worker = std::thread([this, n, &sum] {
      const auto deflate_slab = [&](size_t b) {
        try {
          if (!deflated_before[b])
            pieces[b] = {deflate_piece(slabs[b].data(), slabs[b].size(), scratch[b], level_bufs[b]),
                         sum.of(slabs[b].data(), slabs[b].size())};
        } catch (...) {
          errors[b] = std::current_exception();
        }
      };
      std::vector<std::thread> helpers;
      for (size_t b = 1; b < n; ++b) helpers.emplace_back(deflate_slab, b);
      deflate_slab(0);
      for (std::thread& t : helpers) t.join();
    });
  }
  void finish() {
    worker.join();
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
  }
};

}  // namespace

uint64_t write_slab_payload(SlabOutput& file, const Geometry& g, StoredType type, const SlabFiller& fill,
                            SlabEncoding encoding, std::span<const unsigned char> prefix) {
  const size_t width = static_cast<size_t>(stored_type_bytes(type));
  const int64_t slice = g.dims[0] * g.dims[1];
  const int64_t per_slab = default_slab_slices(g);
  const bool compressed = encoding != SlabEncoding::kRaw;
  CountedOutput out{file};
  // gzip: the pieces' sizes go in the header's extra field (gzip_piece_index.hpp), so a reader may
  // inflate them in parallel; written as zeros here, filled in at the end.
  std::vector<gzip_index::Piece> listed;  // the pieces written so far, for the index
  uint64_t index_at = 0;
  const uint64_t slab_bytes = static_cast<uint64_t>(per_slab * slice) * width;
  const size_t piece_count = (prefix.empty() ? 0 : 1) + static_cast<size_t>((g.dims[2] + per_slab - 1) / per_slab);
  const bool indexed = encoding == SlabEncoding::kGzip && piece_count <= gzip_index::kMaxPieces &&
                       slab_bytes <= UINT32_MAX && prefix.size() <= UINT32_MAX;
  if (encoding == SlabEncoding::kGzip) {
    // No name, no time: deterministic. FLG FEXTRA when indexed.
    const unsigned char magic[10] = {0x1f, 0x8b, 8, static_cast<unsigned char>(indexed ? 4 : 0), 0, 0, 0, 0, 0, 3};
    out.write(magic, sizeof magic);
    if (indexed) {
      index_at = file.position();
      const std::vector<unsigned char> field = gzip_index::extra_field(std::vector<gzip_index::Piece>(piece_count));
      out.write(field.data(), field.size());
    }
  } else if (encoding == SlabEncoding::kZlib) {
    const unsigned char header[2] = {0x78, 0x01};  // deflate, 32 KB window, fastest level
    out.write(header, sizeof header);
  }
  Checksum sum{encoding == SlabEncoding::kZlib};
  uint64_t total = 0;
  // Slabs are filled in order (a filler keeps a cursor), a batch of them by one call (a filler
  // that paints over the threads gets more slices to share than one slab's: at 4 slices a slab,
  // painting the colon phantom at scale 2 left a thread waiting); a batch is deflated one slab a
  // thread while the next is filled, and written in order: the same bytes for any number of
  // threads.
  const int batch = std::clamp<int>(static_cast<int>(std::thread::hardware_concurrency()), 1, 4);
  Batch batches[2];
  if (!prefix.empty()) {
    if (compressed) {
      std::vector<unsigned char> scratch, level_buf;
      const std::vector<unsigned char> piece = deflate_piece(prefix.data(), prefix.size(), scratch, level_buf);
      out.write(piece.data(), piece.size());
      listed.push_back({static_cast<uint32_t>(piece.size()), static_cast<uint32_t>(prefix.size())});
      sum.join(sum.of(prefix.data(), prefix.size()), prefix.size());
    } else {
      out.write(prefix.data(), prefix.size());
    }
    total += prefix.size();
  }
  // Constant slabs, by their value's bytes and size: deflated once.
  std::map<std::pair<std::string, int64_t>, Piece> constant_pieces;
  const auto write_batch = [&](Batch& b) {
    b.finish();
    for (size_t i = 0; i < b.slabs.size(); ++i) {
      const Piece* piece = &b.pieces[i];
      if (b.same[i]) piece = &constant_pieces.try_emplace(b.keys[i], std::move(b.pieces[i])).first->second;
      out.write(piece->first.data(), piece->first.size());
      sum.join(piece->second, b.slabs[i].size());
      listed.push_back({static_cast<uint32_t>(piece->first.size()), static_cast<uint32_t>(b.slabs[i].size())});
    }
  };
  Batch* pending = nullptr;  // being deflated
  int next = 0;
  for (int64_t k_batch = 0; k_batch < g.dims[2]; k_batch += per_slab * batch) {
    Batch& b = batches[next];
    const int64_t batch_slices = std::min(per_slab * batch, g.dims[2] - k_batch);
    b.values.resize(static_cast<size_t>(batch_slices * slice) * width);
    fill(k_batch, batch_slices, b.values.data());
    total += b.values.size();
    if (!compressed) {
      out.write(b.values.data(), b.values.size());
      continue;
    }
    b.cut(per_slab * slice, width);
    if (pending) write_batch(*pending);
    b.deflated_before.assign(b.slabs.size(), false);
    for (size_t i = 0; i < b.slabs.size(); ++i)
      b.deflated_before[i] = b.same[i] && constant_pieces.count(b.keys[i]) > 0;
    b.start(sum);
    pending = &b;
    next = 1 - next;
  }
  if (pending) write_batch(*pending);
  if (compressed) {
    out.write(gzip_index::kFinalEmptyBlock, sizeof gzip_index::kFinalEmptyBlock);
    if (encoding == SlabEncoding::kGzip) {
      put_le32(file, static_cast<uint32_t>(sum.value));
      put_le32(file, static_cast<uint32_t>(total));  // ISIZE: the length modulo 2^32
    } else {
      put_be32(file, static_cast<uint32_t>(sum.value));
    }
    out.bytes += encoding == SlabEncoding::kGzip ? 8 : 4;
    if (indexed) {
      if (listed.size() != piece_count) throw std::logic_error("write_slab_payload: a piece not counted");
      const std::vector<unsigned char> field = gzip_index::extra_field(listed);
      file.overwrite(index_at, field.data(), field.size());
    }
  }
  return out.bytes;
}

}  // namespace skelnav
