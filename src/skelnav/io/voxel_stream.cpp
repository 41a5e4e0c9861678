// Byte-exact payload reading (the stored types and their conversion: stored_values.cpp).
// Sections:
//   1. the file: regular files only, line skip
//   2. the decoded byte stream (a sink that skips, keeps a range and counts)
//   3. decoders: raw, gzip/zlib, bzip2, hex, ascii
//   4. read_payload, read_payload_pieces

#include "skelnav/io/voxel_stream.hpp"

#include <bzlib.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <isa-l/igzip_lib.h>

#include <algorithm>
#include <bit>
#include <condition_variable>
#include <exception>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>

#include "skelnav/core/error.hpp"
#include "skelnav/core/huge_pages.hpp"
#include "skelnav/io/gzip_piece_index.hpp"

namespace skelnav {

namespace fs = std::filesystem;

namespace {

constexpr size_t kChunk = 1 << 20;

// ---------------------------------------------------------------- 1. the file

// An open regular file (a FIFO or a device such as /dev/zero would block or never end).
class File {
 public:
  File(const PayloadSource& s) : what_(s.what) {
    fd_ = ::open(s.file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0)
      throw InputError("cannot read " + s.what + ": cannot open " + s.file.string() + " (" + std::strerror(errno) +
                       "); check that the data file exists and is readable");
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw InputError("cannot read " + s.what + ": " + s.file.string() +
                       " is not a regular file (a pipe, device or folder); give the voxel data as a file");
    }
    size_ = static_cast<uint64_t>(st.st_size);
  }
  ~File() { ::close(fd_); }
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  uint64_t size() const { return size_; }
  // Up to n bytes at `at`; fewer only at the end of the file.
  size_t read_at(uint64_t at, unsigned char* dst, size_t n) const {
    size_t got = 0;
    while (got < n) {
      const ssize_t r = ::pread(fd_, dst + got, n - got, static_cast<off_t>(at + got));
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) throw InputError("cannot read " + what_ + ": " + std::strerror(errno) + "; check the disk and the file");
      if (r == 0) break;
      got += static_cast<size_t>(r);
    }
    return got;
  }

 private:
  int fd_ = -1;
  uint64_t size_ = 0;
  std::string what_;
};

// The position after `lines` newlines from `at` (NRRD's line skip).
uint64_t skip_lines(const File& f, uint64_t at, int64_t lines, const PayloadSource& s) {
  std::vector<unsigned char> buf(kChunk);
  int64_t left = lines;
  while (left > 0) {
    const size_t n = f.read_at(at, buf.data(), buf.size());
    if (n == 0)
      throw InputError("cannot read " + s.what + ": its 'line skip: " + std::to_string(lines) + "' passes the end of " +
                       s.file.filename().string() + " (it has fewer lines); fix the line skip or the data file");
    for (size_t i = 0; i < n; ++i)
      if (buf[i] == '\n' && --left == 0) return at + i + 1;
    at += n;
  }
  return at;
}

// ---------------------------------------------------------------- 2. the decoded stream

// Receives the decoded bytes: drops the first `skip`, keeps [keep_begin, keep_end) of the
// rest, counts them all. With piece_bytes > 0, hands every piece_bytes kept to `full` (which
// empties `kept`), so only one piece is ever held.
struct Sink {
  uint64_t skip = 0, keep_begin = 0, keep_end = 0;
  uint64_t skipped = 0, seen = 0;
  std::vector<unsigned char> kept;
  uint64_t piece_bytes = 0;
  std::function<void(std::vector<unsigned char>&)> full;
  int inflate_threads = 1;  // for a gzip member that lists its pieces

  void put(const unsigned char* p, size_t n) {
    if (skipped < skip) {
      const size_t s = static_cast<size_t>(std::min<uint64_t>(n, skip - skipped));
      skipped += s;
      p += s;
      n -= s;
    }
    const uint64_t b = seen, e = seen + n;
    uint64_t kb = std::max(b, keep_begin);
    const uint64_t ke = std::min(e, keep_end);
    while (kb < ke) {
      uint64_t take = ke - kb;
      if (piece_bytes > 0) take = std::min<uint64_t>(take, piece_bytes - kept.size());
      kept.insert(kept.end(), p + (kb - b), p + (kb - b + take));
      kb += take;
      if (piece_bytes > 0 && kept.size() == piece_bytes) full(kept);
    }
    seen = e;
  }
};

std::string bytes_text(uint64_t n) { return std::to_string(n) + (n == 1 ? " byte" : " bytes"); }

[[noreturn]] void refuse_size(const PayloadSource& s, uint64_t holds, uint64_t promised, const char* unit,
                              bool decompressed, bool cut = false) {
  const bool longer = holds > promised && !cut;
  std::string m = "cannot read " + s.what + ": its voxel data" + (decompressed ? " (after decompression)" : "") +
                  " holds " + std::to_string(holds) + " " + unit + " where its header promises " +
                  std::to_string(promised) + " (" + std::to_string(s.values) + " values of " +
                  stored_type_name(s.type) +
                  (s.byte_skip > 0 ? ", after " + s.byte_skip_field + " " + std::to_string(s.byte_skip) : "") + ")";
  m += longer ? ": more data than the header describes, so reading it would shift every voxel"
       : cut  ? ": its compressed stream is cut off before its end (a truncated file?)"
              : ": the data ends early (a truncated file?)";
  m += "; ";
  m += !s.fix.empty() ? s.fix
       : longer       ? "check the header's sizes, type and byte skip (a data file with a header of its own, a NIfTI "
                        "say, needs a byte skip of that header's length), or export the scan again"
                      : "the file is truncated or its header is wrong: copy or export it again";
  throw InputError(m);
}

// ---------------------------------------------------------------- 3. decoders

// What ISA-L's inflate says of a damaged stream, in words.
const char* inflate_error_text(int code) {
  switch (code) {
    case ISAL_INVALID_BLOCK: return "invalid deflate block";
    case ISAL_INVALID_SYMBOL: return "invalid code";
    case ISAL_INVALID_LOOKBACK: return "invalid distance too far back";
    case ISAL_INVALID_WRAPPER: return "incorrect gzip or zlib header";
    case ISAL_UNSUPPORTED_METHOD: return "unknown compression method";
    case ISAL_INCORRECT_CHECKSUM: return "incorrect data check";
    default: return "inflate error";
  }
}

// gzip members (or a zlib stream) from `at` to the end, a chunk at a time. Returns whether the
// stream ended with its end marker (false: cut off). Inflated by ISA-L's igzip (Debian's
// libisal), which checks each member's header, CRC-32 and length (a zlib stream's Adler-32):
// 8x zlib's speed on masks, whose long runs of zeros zlib copies a byte at a time
// (brain_vessels_1.nii.gz, 535 MB inflated: 1.13 s with zlib, 0.14 s), 2x on a CT (one core;
// bench/micro/codec_bench.cpp, skelnav-micro-bench --benchmark_filter=Inflate).
bool inflate_members(const File& f, uint64_t at, Sink& sink, const PayloadSource& s) {
  const auto state = std::make_unique<inflate_state>();  // (85 KB: not on the stack)
  inflate_state& z = *state;
  std::vector<unsigned char> in(kChunk), out(kChunk);
  uint64_t fed = 0;      // compressed bytes handed to the decoder
  bool begun = false;    // a member (or the zlib stream) is being inflated
  bool ended = false;    // the last member ended (nothing may follow but another member)
  auto fail = [&](const std::string& why) {
    throw InputError("cannot read " + s.what + ": its compressed voxel data " + why +
                     "; the file is damaged or cut: copy or export it again");
  };
  unsigned char* next_in = nullptr;
  uint32_t avail_in = 0;
  while (true) {
    if (avail_in == 0) {
      const size_t n = f.read_at(at, in.data(), in.size());
      at += n;
      if (n == 0) break;
      next_in = in.data();
      avail_in = static_cast<uint32_t>(n);
      fed += n;
    }
    if (!begun || ended) {  // the first member, another one, or trailing bytes
      if (ended && next_in[0] != 0x1f)
        fail("is followed by " + bytes_text(avail_in + (f.size() - at)) + " that are not compressed data");
      isal_inflate_init(&z);
      z.crc_flag = next_in[0] == 0x1f ? ISAL_GZIP : ISAL_ZLIB;
      begun = true;
      ended = false;
    }
    z.next_in = next_in;
    z.avail_in = avail_in;
    z.next_out = out.data();
    z.avail_out = static_cast<uint32_t>(out.size());
    const uint32_t given = avail_in;
    const int r = isal_inflate(&z);
    next_in = z.next_in;
    avail_in = z.avail_in;
    const size_t produced = out.size() - z.avail_out;
    sink.put(out.data(), produced);
    // (A member's bad checksum comes with its end. A zlib stream that asks for a preset
    // dictionary is refused, as zlib refused it; no progress at all would otherwise loop.)
    const bool finished = z.block_state == ISAL_BLOCK_FINISH;
    if (r < 0 || r == ISAL_NEED_DICT || (!finished && produced == 0 && avail_in == given && given > 0))
      fail("is corrupt at compressed byte " + std::to_string(fed - avail_in) + " (" +
           (r == ISAL_NEED_DICT ? "a preset dictionary is needed" : inflate_error_text(r)) + ")");
    if (finished) ended = true;
  }
  return ended;
}

// As inflate_members, but a first member skelnav wrote, which lists its pieces
// (gzip_piece_index.hpp), is inflated over sink.inflate_threads threads.
bool decode_gzip(const File& f, uint64_t at, Sink& sink, const PayloadSource& s) {
  const auto fail = [&](const std::string& why) {
    throw InputError("cannot read " + s.what + ": its compressed voxel data " + why +
                     "; the file is damaged or cut: copy or export it again");
  };
  const std::optional<uint64_t> after = gzip_index::inflate_indexed_member(
      at, f.size(), [&](uint64_t o, unsigned char* dst, size_t n) { return f.read_at(o, dst, n); },
      sink.skip + s.values * stored_type_bytes(s.type), sink.inflate_threads,
      [&](const unsigned char* p, size_t n) { sink.put(p, n); }, fail);
  if (!after) return inflate_members(f, at, sink, s);
  if (*after == f.size()) return true;
  unsigned char next = 0;
  if (f.read_at(*after, &next, 1) != 1 || next != 0x1f)  // (another member is read on as any)
    fail("is followed by " + bytes_text(f.size() - *after) + " that are not compressed data");
  return inflate_members(f, *after, sink, s);
}

bool decode_bzip2(const File& f, uint64_t at, Sink& sink, const PayloadSource& s) {
  bz_stream z{};
  if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) throw std::runtime_error("bzip2: init failed");
  struct End {  // (also when the sink's visitor throws)
    bz_stream& z;
    ~End() { BZ2_bzDecompressEnd(&z); }
  } end{z};
  std::vector<char> in(kChunk), out(kChunk);
  bool ended = false;
  auto fail = [&](const std::string& why) {
    throw InputError("cannot read " + s.what + ": its bzip2 voxel data " + why +
                     "; the file is damaged or cut: copy or export it again");
  };
  while (true) {
    if (z.avail_in == 0) {
      const size_t n = f.read_at(at, reinterpret_cast<unsigned char*>(in.data()), in.size());
      at += n;
      if (n == 0) break;
      z.next_in = in.data();
      z.avail_in = static_cast<unsigned>(n);
    }
    if (ended) {
      if (z.avail_in >= 1 && z.next_in[0] == 'B') {
        char* next = z.next_in;
        const unsigned avail = z.avail_in;
        BZ2_bzDecompressEnd(&z);
        z = bz_stream{};
        BZ2_bzDecompressInit(&z, 0, 0);
        z.next_in = next;
        z.avail_in = avail;
        ended = false;
      } else {
        fail("is followed by " + bytes_text(z.avail_in + (f.size() - at)) + " that are not bzip2 data");
      }
    }
    z.next_out = out.data();
    z.avail_out = static_cast<unsigned>(out.size());
    const int r = BZ2_bzDecompress(&z);
    sink.put(reinterpret_cast<unsigned char*>(out.data()), out.size() - z.avail_out);
    if (r == BZ_STREAM_END) {
      ended = true;
      continue;
    }
    if (r != BZ_OK) fail("is corrupt (bzip2 error " + std::to_string(r) + ")");
  }
  return ended;
}

int hex_digit(unsigned char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void decode_hex(const File& f, uint64_t at, Sink& sink, const PayloadSource& s) {
  std::vector<unsigned char> in(kChunk), out;
  int high = -1;
  while (true) {
    const size_t n = f.read_at(at, in.data(), in.size());
    if (n == 0) break;
    out.clear();
    for (size_t i = 0; i < n; ++i) {
      const unsigned char c = in[i];
      if (std::isspace(c)) continue;
      const int d = hex_digit(c);
      if (d < 0)
        throw InputError("cannot read " + s.what + ": its hex voxel data holds '" + std::string(1, static_cast<char>(c)) +
                         "' at byte " + std::to_string(at + i) + ", not a hex digit; fix the data or its encoding");
      if (high < 0) {
        high = d;
      } else {
        out.push_back(static_cast<unsigned char>(high * 16 + d));
        high = -1;
      }
    }
    sink.put(out.data(), out.size());
    at += n;
  }
  if (high >= 0)
    throw InputError("cannot read " + s.what + ": its hex voxel data has an odd number of digits (the last byte is "
                     "half there); the file is cut or damaged: export it again");
}

template <class V>
void put_number(const std::string& token, Sink& sink, const PayloadSource& s, uint64_t index) {
  V v{};
  const char* b = token.c_str();
  char* end = nullptr;
  errno = 0;
  bool ok = true;
  if constexpr (std::is_floating_point_v<V>) {
    const double d = std::strtod(b, &end);
    v = static_cast<V>(d);
    ok = end == b + token.size();
  } else if constexpr (std::is_signed_v<V>) {
    const long long x = std::strtoll(b, &end, 10);
    ok = end == b + token.size() && errno == 0 && x >= std::numeric_limits<V>::min() && x <= std::numeric_limits<V>::max();
    v = static_cast<V>(x);
  } else {
    const unsigned long long x = std::strtoull(b, &end, 10);
    ok = end == b + token.size() && errno == 0 && token[0] != '-' && x <= std::numeric_limits<V>::max();
    v = static_cast<V>(x);
  }
  if (!ok)
    throw InputError("cannot read " + s.what + ": value " + std::to_string(index) + " of its ascii voxel data, \"" +
                     token.substr(0, 40) + "\", is not a " + stored_type_name(s.type) +
                     " number; fix the data or the header's type");
  unsigned char bytes[sizeof(V)];
  std::memcpy(bytes, &v, sizeof(V));
  sink.put(bytes, sizeof(V));
}

// Returns the number of values. Values are written to the sink in the machine's byte order.
uint64_t decode_ascii(const File& f, uint64_t at, Sink& sink, const PayloadSource& s) {
  std::vector<unsigned char> in(kChunk);
  std::string token;
  uint64_t count = 0;
  auto flush = [&] {
    if (token.empty()) return;
    // Past the promise only count (keep nothing: the size check refuses the file).
    if (count < s.values) {
      switch (s.type) {
        case StoredType::kUint8: put_number<uint8_t>(token, sink, s, count); break;
        case StoredType::kInt8: put_number<int8_t>(token, sink, s, count); break;
        case StoredType::kUint16: put_number<uint16_t>(token, sink, s, count); break;
        case StoredType::kInt16: put_number<int16_t>(token, sink, s, count); break;
        case StoredType::kUint32: put_number<uint32_t>(token, sink, s, count); break;
        case StoredType::kInt32: put_number<int32_t>(token, sink, s, count); break;
        case StoredType::kUint64: put_number<uint64_t>(token, sink, s, count); break;
        case StoredType::kInt64: put_number<int64_t>(token, sink, s, count); break;
        case StoredType::kFloat32: put_number<float>(token, sink, s, count); break;
        case StoredType::kFloat64: put_number<double>(token, sink, s, count); break;
      }
    }
    ++count;
    token.clear();
  };
  while (true) {
    const size_t n = f.read_at(at, in.data(), in.size());
    if (n == 0) break;
    for (size_t i = 0; i < n; ++i) {
      const unsigned char c = in[i];
      if (std::isspace(c) || c == ',') {
        flush();
      } else if (token.size() < 64) {
        token += static_cast<char>(c);
      }
    }
    at += n;
  }
  flush();
  return count;
}

// ---------------------------------------------------------------- 4. read_payload

void swap_bytes(std::vector<unsigned char>& bytes, uint64_t width) {
  if (width == 1) return;
  for (size_t at = 0; at + width <= bytes.size(); at += width) std::reverse(bytes.begin() + static_cast<long>(at),
                                                                            bytes.begin() + static_cast<long>(at + width));
}

// Decodes the payload into `sink` (keep range and pieces set by the caller) and checks its
// size. Raw data is read where it lies, into sink.kept a piece at a time (the whole range
// without pieces), each handed to `raw_range` (offset and bytes; byte order as stored).
// Returns whether the kept bytes need swapping.
bool decode_payload(const PayloadSource& s, uint64_t first, uint64_t count, Sink& sink,
                    const std::function<void(uint64_t at, uint64_t bytes)>& raw_range) {
  const uint64_t width = stored_type_bytes(s.type);
  if (first > s.values || count > s.values - first)
    throw InputError("cannot read " + s.what + ": values " + std::to_string(first) + " to " +
                     std::to_string(first + count) + " were asked of a file of " + std::to_string(s.values));
  if (s.values > (uint64_t{1} << 60) / width)
    throw InputError("cannot read " + s.what + ": its header promises " + std::to_string(s.values) +
                     " values, beyond any scan; fix its sizes");
  const uint64_t promised = s.values * width;
  const File f(s);
  uint64_t at = s.offset;
  if (s.line_skip > 0) at = skip_lines(f, at, s.line_skip, s);
  sink.keep_begin = first * width;
  sink.keep_end = (first + count) * width;
  const bool swap = s.big_endian != (std::endian::native == std::endian::big);
  switch (s.encoding) {
    case PayloadEncoding::kRaw: {
      uint64_t start = at + static_cast<uint64_t>(std::max<int64_t>(s.byte_skip, 0));
      const uint64_t holds = f.size() > start ? f.size() - start : 0;
      if (s.byte_skip == -1) {
        if (f.size() < at + promised) refuse_size(s, f.size() > at ? f.size() - at : 0, promised, "bytes", false);
        start = f.size() - promised;
      } else if (holds != promised) {
        refuse_size(s, holds, promised, "bytes", false);
      }
      const uint64_t piece = sink.piece_bytes > 0 ? sink.piece_bytes : count * width;
      for (uint64_t done = 0; done < count * width; done += piece) {
        const uint64_t n = std::min(piece, count * width - done);
        sink.kept.resize(static_cast<size_t>(n));
        if (f.read_at(start + first * width + done, sink.kept.data(), sink.kept.size()) != sink.kept.size())
          refuse_size(s, holds, promised, "bytes", false);  // the file shrank while read
        if (raw_range) raw_range(done, n);
      }
      return swap;
    }
    case PayloadEncoding::kGzip:
    case PayloadEncoding::kBzip2: {
      sink.skip = static_cast<uint64_t>(std::max<int64_t>(s.byte_skip, 0));
      const bool whole =
          s.encoding == PayloadEncoding::kGzip ? decode_gzip(f, at, sink, s) : decode_bzip2(f, at, sink, s);
      if (!whole) refuse_size(s, sink.seen, promised, "bytes", true, true);
      if (sink.skipped < sink.skip)
        throw InputError("cannot read " + s.what + ": its decompressed data (" + bytes_text(sink.skipped) +
                         ") ends before the byte skip of " + std::to_string(sink.skip) +
                         "; the file is truncated or its header is wrong");
      if (sink.seen != promised) refuse_size(s, sink.seen, promised, "bytes", true);
      return swap;
    }
    case PayloadEncoding::kHex:
      decode_hex(f, at + static_cast<uint64_t>(std::max<int64_t>(s.byte_skip, 0)), sink, s);
      if (sink.seen != promised) refuse_size(s, sink.seen, promised, "bytes (decoded from hex)", false);
      return swap;
    case PayloadEncoding::kAscii: {
      const uint64_t n = decode_ascii(f, at + static_cast<uint64_t>(std::max<int64_t>(s.byte_skip, 0)), sink, s);
      if (n != s.values) refuse_size(s, n, s.values, "numbers", false);
      return false;  // parsed into the machine's order already
    }
  }
  return false;
}

}  // namespace

std::vector<unsigned char> read_payload(const PayloadSource& s, uint64_t first, uint64_t count) {
  Sink sink;
  if (decode_payload(s, first, count, sink, {})) swap_bytes(sink.kept, stored_type_bytes(s.type));
  return std::move(sink.kept);
}

namespace {

// Where a piece's bytes go: given the sink's vector, it reads them in place or swaps them out
// for a vector of its own (the sink refills whichever vector it is left with).
using PieceTaker = std::function<void(std::vector<unsigned char>& bytes, uint64_t first, uint64_t n)>;

void read_pieces_serially(const PayloadSource& s, uint64_t first, uint64_t count, uint64_t piece_values,
                          const PieceTaker& take, int inflate_threads = 1) {
  const uint64_t width = stored_type_bytes(s.type);
  Sink sink;
  sink.inflate_threads = inflate_threads;
  sink.piece_bytes = (piece_values == 0 || piece_values > count ? count : piece_values) * width;
  if (sink.piece_bytes == 0) {  // nothing asked: the file is still checked
    decode_payload(s, first, count, sink, {});
    return;
  }
  // Whether to swap is known once the encoding is (ascii is parsed in the machine's order).
  const bool native_big = std::endian::native == std::endian::big;
  const bool swap = s.encoding != PayloadEncoding::kAscii && s.big_endian != native_big;
  uint64_t next = first;
  // A piece is as large as its header says only once its data has arrived: the room made before
  // is bounded (kMaxRoomBeforeDataBytes), the rest grows with it. (The buffers go round, sink to
  // reader and back, each filled anew a piece: on huge pages, so a fresh one is faulted in 2 MB
  // at a time, see huge_pages.hpp.)
  const auto room = static_cast<size_t>(std::min(sink.piece_bytes, kMaxRoomBeforeDataBytes));
  auto hand_over = [&](std::vector<unsigned char>& bytes) {
    if (swap) swap_bytes(bytes, width);
    const uint64_t n = bytes.size() / width;
    take(bytes, next, n);
    next += n;
    bytes.clear();
    if (bytes.capacity() < room) reserve_on_huge_pages(bytes, room);
  };
  sink.full = hand_over;
  reserve_on_huge_pages(sink.kept, room);
  decode_payload(s, first, count, sink, [&](uint64_t, uint64_t) { hand_over(sink.kept); });
  if (!sink.kept.empty()) hand_over(sink.kept);  // the last, shorter piece, once the size is checked
}

// The caller stopped (its visitor threw): the decoder thread unwinds with this.
struct Stopped {};

}  // namespace

void read_payload_pieces(const PayloadSource& s, uint64_t first, uint64_t count, uint64_t piece_values,
                         const PayloadVisitor& visit, int threads) {
  if (threads == 1 || std::thread::hardware_concurrency() < 2)
    return read_pieces_serially(s, first, count, piece_values,
                                [&](std::vector<unsigned char>& bytes, uint64_t f, uint64_t n) { visit(bytes.data(), f, n); });
  const int inflate_threads = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  // The decoder runs a piece ahead on its own thread; visit stays on the caller's, in order.
  std::mutex m;
  std::condition_variable cv;
  std::vector<unsigned char> ready, mine;
  uint64_t ready_first = 0, ready_count = 0;
  bool has_ready = false, done = false, stop = false;
  std::exception_ptr error;
  std::thread decoder([&] {
    try {
      // (The bytes change hands by a swap of vectors, not a copy: three buffers go round, the
      // sink's, the one ready and the caller's.)
      read_pieces_serially(s, first, count, piece_values, [&](std::vector<unsigned char>& bytes, uint64_t f, uint64_t n) {
        std::unique_lock lock(m);
        cv.wait(lock, [&] { return !has_ready || stop; });
        if (stop) throw Stopped{};
        ready.swap(bytes);
        ready_first = f;
        ready_count = n;
        has_ready = true;
        cv.notify_all();
      }, inflate_threads);
    } catch (const Stopped&) {
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard lock(m);
    done = true;
    cv.notify_all();
  });
  try {
    while (true) {
      std::unique_lock lock(m);
      cv.wait(lock, [&] { return has_ready || done; });
      if (!has_ready) break;
      mine.swap(ready);
      const uint64_t f = ready_first, n = ready_count;
      has_ready = false;
      lock.unlock();
      cv.notify_all();
      visit(mine.data(), f, n);
    }
  } catch (...) {
    {
      std::lock_guard lock(m);
      stop = true;
    }
    cv.notify_all();
    decoder.join();
    throw;
  }
  decoder.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace skelnav
